"""scripts/benchmark.py and scripts/landing_gif.py run with tiny budgets."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from scripts import benchmark as bench
from scripts import landing_gif as gif


@pytest.mark.slow
def test_benchmark_writes_json_and_markdown(tmp_path: Path) -> None:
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
    md = (tmp_path / "b.md").read_text()
    assert "| Reset |" in md
    assert f"Command: `{bench.HEADLINE_COMMAND}`" in md  # not run from the command line
    other = bench.markdown({**res, "command": "python -m scripts.benchmark --steps 500"})
    assert other.rstrip().endswith("Command: `python -m scripts.benchmark --steps 500`.")


def test_landing_gif(tmp_path: Path) -> None:
    out = gif.main(gif.Args(seed=3, fps=5, lead_s=0.5, width=160, out=tmp_path / "l.gif"))
    assert (tmp_path / "l.gif").stat().st_size > 1000
    assert out["outcome"] in ("success", "outside_rest_period")


def test_reference_runs_in_another_interpreter(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``reference`` runs ``python -m scripts.reference_benchmark --steps N --resets M`` and
    reads its JSON line; a stand-in PyFlyt registers CartPole under the PyFlyt id."""
    fake = tmp_path / "PyFlyt"
    (fake / "gym_envs").mkdir(parents=True)
    (fake / "__init__.py").write_text('__version__ = "0.0-test"\n')
    (fake / "gym_envs" / "__init__.py").write_text(
        "import gymnasium as gym\n"
        'gym.register("PyFlyt/QuadX-Hover-v4", "gymnasium.envs.classic_control:CartPoleEnv")\n'
    )
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    res = bench.reference(sys.executable, steps=2000, resets=2)
    assert res is not None and res["package"] == "PyFlyt 0.0-test"
    assert res["env_id"] == "PyFlyt/QuadX-Hover-v4" and res["steps_per_s"]["median"] > 0
    assert bench.reference("", 10, 1) is None
