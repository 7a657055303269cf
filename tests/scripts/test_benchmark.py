"""scripts/benchmark.py and scripts/landing_gif.py run with tiny budgets."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_benchmark_writes_json_and_markdown(tmp_path: Path) -> None:
    bench = load("benchmark")
    args = bench.Args(
        steps=500,
        resets=5,
        vec_steps=20,
        vec_envs=(1,),
        out_json=tmp_path / "b.json",
        out_md=tmp_path / "b.md",
    )
    res = bench.main(args)
    assert res["steps_per_s"]["median"] > 0 and res["reset_ms"] > 0
    assert json.loads((tmp_path / "b.json").read_text())["env_id"] == "ShipLanding/Landing-v0"
    assert "| Reset |" in (tmp_path / "b.md").read_text()


def test_landing_gif(tmp_path: Path) -> None:
    gif = load("landing_gif")
    out = gif.main(gif.Args(seed=3, fps=5, lead_s=0.5, width=160, out=tmp_path / "l.gif"))
    assert (tmp_path / "l.gif").stat().st_size > 1000
    assert out["outcome"] in ("success", "outside_rest_period")
