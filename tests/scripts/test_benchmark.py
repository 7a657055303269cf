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
    assert "forecast_spread" not in md


def test_benchmark_times_the_spread_path(tmp_path: Path) -> None:
    """With ``forecast_spread`` the timed envs carry the spread and the forecaster's
    cost is that of ``predict_distribution`` (the call the env makes)."""
    env = bench.make("ShipLanding/Timing-v1", "lstm_sea", forecast_spread=True)
    env.reset(seed=0)
    assert bench.base(env).layout.spread
    with_spread = bench.forecaster_cost_us(env, calls=50)["per_call_us"]
    env.close()
    assert with_spread > 0
    args = bench.Args(
        env_id="ShipLanding/Timing-v1", forecaster="lstm_sea", forecast_spread=True, steps=200,
        resets=2, vec_steps=10, vec_envs=(1,), extra_env_ids=(), out_json=tmp_path / "s.json",
        out_md=tmp_path / "s.md",
    )  # fmt: skip
    res = bench.main(args)
    assert res["forecast_spread"] is True
    assert "forecaster `lstm_sea` with forecast_spread=True" in (tmp_path / "s.md").read_text()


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
