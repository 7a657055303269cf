"""scripts/studies/step_floor.py: the engine's replayed calls reproduce the env's
physics, and the floor is the engine's and the sea's time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from scripts.studies import step_floor


def test_the_floor_of_an_irregular_v2_step(tmp_path: Path) -> None:
    res = step_floor.main(
        step_floor.Args(steps=40, repeats=1, peer_steps_per_s=1000.0, json_out=tmp_path / "f.json")
    )
    assert res["env_id"] == "ShipLanding/LandingIrregular-v2" and res["steps"] == 40
    # 8 substeps of force, torque and step; the UAV's pose and velocity; the deck's pose
    assert res["calls_per_step"] >= 26
    assert 0 < res["engine_us"] < res["step_us"] and res["sea_node_us"] > 0
    assert res["floor_steps_per_s"] == pytest.approx(1e6 / (res["engine_us"] + res["sea_node_us"]))
    assert res["floor_over_peer"] == pytest.approx(res["floor_steps_per_s"] / 1000.0)
    assert 0 < res["python_share"] < 1 and (tmp_path / "f.json").exists()


def test_a_sine_sea_has_no_node_and_a_replay_that_drifts_fails(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    res = step_floor.main(step_floor.Args(env_id="ShipLanding/Landing-v2", steps=30, repeats=1))
    assert res["sea_node_us"] == 0.0 and res["floor_over_peer"] is None

    def short_replay(per_step: list[list[Any]]) -> float:  # drops the last step's calls
        return replay(per_step[:-1])

    replay = step_floor._replay
    monkeypatch.setattr(step_floor, "_replay", short_replay)
    with pytest.raises(RuntimeError, match="replay"):
        step_floor.main(step_floor.Args(env_id="ShipLanding/Landing-v2", steps=30, repeats=1))


def test_bad_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="steps"):
        step_floor.main(step_floor.Args(steps=0))
    with pytest.raises(ValueError, match="env_id"):
        step_floor.main(step_floor.Args(env_id="ShipLanding/Nope-v9"))
