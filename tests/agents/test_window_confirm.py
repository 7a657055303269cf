"""The ``window_confirm`` rule: commit at the lower threshold, confirm at the
``window`` rule's own one in the descent's last seconds (the real window
probabilities of ``ar_long``'s paths, on ``Timing-v2``)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401  (registers the ids)
from agents.envinfo import EnvFacts, env_facts
from agents.policies.scripted import (
    WINDOW_COMMIT_THRESHOLD,
    WINDOW_CONFIRM_LEAD_S,
    WINDOW_THRESHOLD,
    ScriptedPolicy,
    descent_touchdown_in_s,
)
from ship_landing_env.obs import Observation

STILL = np.zeros((20, 3))


@pytest.fixture(scope="module")
def facts() -> EnvFacts:
    env = gym.make("ShipLanding/Timing-v2", forecaster="ar_long", forecast_spread=True)
    try:
        return env_facts(env)
    finally:
        env.close()


def _obs(z: float, std: float, committed: bool | None, elapsed: float | None) -> Observation:
    return Observation(
        pos_rel_pad_m=np.array([0.0, 0.0, z]),
        vel_rel_pad_mps=np.zeros(3),
        attitude_rad=np.zeros(3),
        body_rates_radps=np.zeros(3),
        deck_measured=np.zeros(3),
        deck_rates_measured=np.zeros(3),
        forecast_age_s=0.0,
        forecast=STILL,
        committed=committed,
        descent_elapsed_s=elapsed,
        forecast_std=np.full((20, 3), std),
    )


def _middling_spread(rule: ScriptedPolicy, lead: float) -> tuple[float, float]:
    """A spread whose window probability at ``lead`` lies between the two thresholds."""
    for std in np.linspace(0.005, 0.05, 91):
        p = rule._window.probability_from_distribution(STILL, np.full((20, 3), std), lead)
        if WINDOW_COMMIT_THRESHOLD + 0.05 <= p <= WINDOW_THRESHOLD - 0.05:
            return float(std), p
    raise AssertionError("no spread gives a probability between the thresholds")


def test_its_settings_are_its_own_and_checked(facts: EnvFacts) -> None:
    rule = ScriptedPolicy("window_confirm", facts)
    assert (rule.commit_threshold, rule.window_threshold) == (0.5, 0.8)
    assert rule.confirm_lead_s == WINDOW_CONFIRM_LEAD_S == 2.5
    plain = ScriptedPolicy("window", facts)
    assert plain.commit_threshold == plain.window_threshold  # window: one threshold
    with pytest.raises(ValueError, match="^commit_threshold: only the window_confirm rule"):
        ScriptedPolicy("window", facts, commit_threshold=0.5)
    bads: tuple[Any, ...] = (True, "0.5", 0, 1.0, math.nan)
    for bad in bads:
        with pytest.raises(ValueError, match=r"^commit_threshold: a probability in \(0, 1\)"):
            ScriptedPolicy("window_confirm", facts, commit_threshold=bad)
    for lead in (-0.1, 20.000001, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"^confirm_lead_s: seconds in \[0, 20\]"):
            ScriptedPolicy("window_confirm", facts, confirm_lead_s=lead)
    for lead in (0, 0.5, 20):  # the range's ends are allowed
        got = ScriptedPolicy("window_confirm", facts, confirm_lead_s=lead).confirm_lead_s
        assert got == lead and type(got) is float


def test_it_commits_where_window_waits(facts: EnvFacts) -> None:
    confirm, plain = ScriptedPolicy("window_confirm", facts), ScriptedPolicy("window", facts)
    std, p = _middling_spread(confirm, facts.descent_duration_s)
    o = _obs(facts.hold_height_m, std, committed=False, elapsed=None)
    assert confirm._decision(o) == 1 and plain._decision(o) == 0, p
    calm = _obs(facts.hold_height_m, 1e-4, committed=False, elapsed=None)
    assert confirm._decision(calm) == plain._decision(calm) == 1
    wide = _obs(facts.hold_height_m, 0.2, committed=False, elapsed=None)
    assert confirm._decision(wide) == plain._decision(wide) == 0


def test_it_confirms_at_the_higher_threshold_only_late(facts: EnvFacts) -> None:
    """During the descent (above the final-phase height) it continues while the
    probability at the remaining time clears 0.5, and from ``confirm_lead_s`` before the
    touchdown on only while it clears 0.8; ``window`` asks 0.8 throughout."""
    confirm, plain = ScriptedPolicy("window_confirm", facts), ScriptedPolicy("window", facts)
    duration = facts.descent_duration_s
    std, _ = _middling_spread(confirm, duration)
    z = facts.touchdown_height_m + facts.wave_off_height_m + 0.5  # may still wave off
    seen: dict[str, set[int]] = {"early": set(), "late": set()}
    for remaining in np.arange(0.5, duration, 0.25):
        o = _obs(z, std, committed=True, elapsed=duration - float(remaining))
        p = confirm._window.probability_from_distribution(STILL, o.forecast_std, remaining)
        late = remaining <= WINDOW_CONFIRM_LEAD_S
        needed = WINDOW_THRESHOLD if late else WINDOW_COMMIT_THRESHOLD
        assert confirm._decision(o) == (1 if p >= needed else 2), (remaining, p)
        assert plain._decision(o) == (1 if p >= WINDOW_THRESHOLD else 2), (remaining, p)
        if WINDOW_COMMIT_THRESHOLD <= p < WINDOW_THRESHOLD:
            seen["late" if late else "early"].add(confirm._decision(o))
    assert seen == {"early": {1}, "late": {2}}  # the same probability, two answers
    final = _obs(facts.touchdown_height_m + 0.5 * facts.wave_off_height_m, 0.2, True, duration)
    assert confirm._decision(final) == 1  # below the final-phase height: no wave-off


def test_on_a_landing_id_the_thresholds_go_by_the_time_to_touchdown() -> None:
    env: Any = gym.make("ShipLanding/Landing-v2", forecaster="ar_long", forecast_spread=True)
    try:
        landing = env_facts(env)
    finally:
        env.close()
    confirm, plain = ScriptedPolicy("window_confirm", landing), ScriptedPolicy("window", landing)
    far = landing.touchdown_height_m + 3.0  # the touchdown 3.7 s away: the commit's threshold
    std, p = _middling_spread(confirm, descent_touchdown_in_s(_obs(far, 0.0, None, None), landing))
    assert confirm._decision(_obs(far, std, None, None)) == 1, p
    assert plain._decision(_obs(far, std, None, None)) == 0, p
    near = landing.touchdown_height_m + 1.5  # 2.1 s away: the confirmation's
    std, p = _middling_spread(confirm, descent_touchdown_in_s(_obs(near, 0.0, None, None), landing))
    assert confirm._decision(_obs(near, std, None, None)) == 0, p
    at = descent_touchdown_in_s(_obs(near, 0.0, None, None), landing)
    edge = ScriptedPolicy("window_confirm", landing, confirm_lead_s=at)  # the touchdown at it
    assert edge._decision(_obs(near, std, None, None)) == 0  # is late: the confirmation's
