"""scripts/studies/tune_margins.py: the grid, its env kwargs and the seas it flies."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scripts.studies import tune_margins


def test_grid_crosses_spread_z_and_carries_env_kwargs() -> None:
    args = tune_margins.Args(
        envs=("ShipLanding/Timing-v1",), rules=("forecast",), scales=(0.9,), leads_s=(0.3,),
        spread_zs=(0.0, 0.5), env_kwargs='{"forecaster": "ar_long", "forecast_spread": true}',
    )  # fmt: skip
    grid = tune_margins.grid(args)
    assert [s.spread_z for s in grid] == [0.0, 0.5]
    assert grid[1].margins().spread_z == 0.5
    assert json.loads(grid[0].env_kwargs) == {"forecaster": "ar_long", "forecast_spread": True}
    assert "spread_z 0.5" in grid[1].label() and "spread_z" not in grid[0].label()
    plain = tune_margins.grid(tune_margins.Args(envs=("ShipLanding/Timing-v1",), rules=("oracle",)))
    assert {s.spread_z for s in plain} == {0.0} and {s.env_kwargs for s in plain} == {"{}"}


@pytest.mark.parametrize(("text", "match"), [("{", "not valid JSON"), ("[1]", "JSON object")])
def test_env_kwargs_must_be_a_json_object(text: str, match: str) -> None:
    with pytest.raises(ValueError, match=f"env_kwargs: .*{match}"):
        tune_margins.parse_env_kwargs(text)


def test_an_irregular_id_is_tuned_on_its_own_irregular_seas() -> None:
    env = tune_margins.tuning_env(
        "ShipLanding/TimingIrregular-v1", "forecast", {"forecaster": "ar_long"}
    )
    env.reset(seed=0)
    u = env.unwrapped
    assert type(u.model).__name__ == "IrregularSeaDeck"
    assert type(u.forecaster).__name__ == "LongAutoRegressive"
    env.close()
    sine = tune_margins.tuning_env("ShipLanding/Timing-v1", "oracle")
    sine.reset(seed=0)
    assert type(sine.unwrapped.model).__name__ == "CompositeSineDeck"
    assert type(sine.unwrapped.forecaster).__name__ == "OracleForecaster"
    sine.close()


def test_a_tiny_spread_grid_runs_scores_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "grid.json"
    args = tune_margins.Args(
        envs=("ShipLanding/Timing-v1",), rules=("forecast",), scales=(0.9,), leads_s=(0.3,),
        vz_scales=(0.7,), spread_zs=(0.0, 1.0), episodes=2, workers=1, chunk=1, out=out,
        env_kwargs='{"forecaster": "lstm_sea", "forecast_spread": true}',
    )  # fmt: skip
    records = tune_margins.main(args)
    assert [r["spread_z"] for r in records] == [0.0, 1.0]
    assert all(r["episodes"] == 2 and sum(r["outcomes"].values()) == 2 for r in records)
    doc = json.loads(out.read_text())
    (chosen,) = doc["chosen"]
    assert chosen["spread_z"] in (0.0, 1.0) and "lstm_sea" in chosen["env_kwargs"]
    again = tune_margins.main(args)  # every setting reused, nothing flown
    assert [r["worker_s"] for r in again] == [r["worker_s"] for r in records]


def _record(env: str, z: float, successes: int, unsafe: int) -> dict[str, object]:
    return {
        "env": env, "rule": "forecast", "env_kwargs": "{}", "scale": 0.9, "lead_s": 0.3,
        "vz_scale": 0.7, "spread_z": z, "episodes": 100, "seed": 77, "successes": successes,
        "unsafe": unsafe, "median_time_to_land_s": 40.0,
    }  # fmt: skip


def test_the_joint_choice_sums_over_the_envs_and_breaks_ties_on_unsafe() -> None:
    a, b = "ShipLanding/Timing-v1", "ShipLanding/TimingIrregular-v1"
    records = [
        _record(a, 0.0, 90, 5), _record(b, 0.0, 40, 50),  # 130
        _record(a, 0.5, 85, 6), _record(b, 0.5, 50, 45),  # 135, 51 unsafe
        _record(a, 1.0, 80, 2), _record(b, 1.0, 55, 40),  # 135, 42 unsafe: chosen
        _record(b, 2.0, 99, 0),  # flown on one env only: does not compete
    ]  # fmt: skip
    (joint,) = tune_margins.choose_joint(records).values()  # type: ignore[arg-type]
    assert (joint["spread_z"], joint["successes"], joint["unsafe"]) == (1.0, 135, 42)
    assert joint["envs"] == [a, b] and joint["episodes"] == 200
    per_env = tune_margins.choose(records)  # type: ignore[arg-type]
    assert per_env[(b, "forecast", "{}")]["spread_z"] == 2.0
