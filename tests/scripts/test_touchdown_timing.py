"""scripts/studies/touchdown_timing.py: where touchdowns fall relative to the rest periods."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import ship_landing_env  # noqa: F401
from scripts.studies.touchdown_timing import Args, main, nearest_rest_offset


def test_the_nearest_rest_shift_is_the_smallest_one_at_rest() -> None:
    env = gym.make("ShipLanding/Landing-v1")
    env.reset(seed=5)
    shifts = {t: nearest_rest_offset(env, t, 8.0) for t in (5.0, 20.0, 41.3, 60.0, 77.7)}
    assert sum(s is not None for s in shifts.values()) >= 2
    for t, s in shifts.items():
        if s is None:  # no rest period within 8 s either way
            near = [t + d / 10 for d in range(-80, 81, 7) if t + d / 10 >= 0]
            assert all(max(env.unwrapped.touchdown_rest_ratios(u)) > 1.0 for u in near)
            continue
        assert max(env.unwrapped.touchdown_rest_ratios(t + s)) <= 1.0
        for d in [k / 10 for k in range(round(abs(s) * 10))]:  # every smaller shift is not
            assert max(env.unwrapped.touchdown_rest_ratios(t - d)) > 1.0
            assert max(env.unwrapped.touchdown_rest_ratios(t + d)) > 1.0
    env.close()


def test_the_rules_landings_are_at_rest_and_the_summary_counts_them(tmp_path: Path) -> None:
    out = tmp_path / "rule.jsonl"
    summary = main(Args(policy="forecast", episodes=2, seed=20000, out=str(out)))
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(rows) == 2 and summary["episodes"] == 2
    assert sum(summary["outcomes"].values()) == 2
    for r in rows:
        if r["outcome"] == "success":  # a success is a touchdown inside a rest period
            assert max(r["ratios"]) <= 1.0 and r["nearest_rest_offset_s"] == 0.0
    assert json.loads(out.with_suffix(".summary.json").read_text()) == summary
    with pytest.raises(ValueError, match="env_id"):
        main(Args(env_id="ShipLanding/Timing-v1", episodes=1))
    with pytest.raises(ValueError, match="episodes"):
        main(Args(episodes=0))
