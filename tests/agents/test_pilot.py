"""The pilot designs of agents.features.pilot: spaces and checkers, what each action
does, the residual at zero being the rule, and a saved agent replayed on the raw env
flying exactly as it flew through its wrapper."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import ship_landing_env  # noqa: F401
from agents.envinfo import env_facts
from agents.features.pilot import STATE_SIZE, PilotDesign, ResidualOnRule, VerticalOnly
from agents.policies.sb3 import SB3Policy
from agents.policies.scripted import ScriptedPolicy, UntunedMarginsWarning

ENV = "ShipLanding/Landing-v2"


def _env(seconds: float = 30.0, **kwargs: Any) -> gym.Env:
    return gym.make(ENV, episode_seconds=seconds, **kwargs)


AR_SPREAD = {"forecaster": "ar_long", "forecast_spread": True}
"""What the landing-window probability reads: ar_long's forecast and its spread."""


@pytest.fixture(autouse=True)
def _quiet() -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UntunedMarginsWarning)
        yield


@pytest.mark.parametrize("cls", [VerticalOnly, ResidualOnRule])
def test_both_checkers_pass(cls: type[gym.Wrapper]) -> None:
    env = cls(_env())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # infinite Box bounds, wrapped env
        check_env(env, skip_render_check=True)
    sb3_check_env(env, warn=False)
    facts = env_facts(env)
    extra = 5 if cls is ResidualOnRule else 0
    base = env.observation_space.shape[0] - 3 * STATE_SIZE - extra
    assert base == facts.layout.size + 3 * facts.layout.horizon + 3
    assert env.action_space.shape == ((1,) if cls is VerticalOnly else (4,))


def test_vertical_holds_station_and_descends_at_the_commanded_rate() -> None:
    env = VerticalOnly(_env(), max_sink_mps=0.6)
    facts = env_facts(env)
    env.reset(seed=11)
    for _ in range(25):  # 5 s of "hold"
        env.step(np.array([1.0], np.float32))
    o = env.last_raw_obs
    height = float(o[2]) - facts.touchdown_height_m
    assert abs(height - 3.0) < 0.5  # LandingFlight's station height
    sinks = []
    for _ in range(10):  # 2 s of "descend at 0.6 m/s relative to the pad"
        _, _, te, tr, _ = env.step(np.array([-1.0], np.float32))
        sinks.append(-float(env.last_raw_obs[5]))
        assert not (te or tr)
    assert 0.4 < float(np.mean(sinks[4:])) < 0.75


def test_frame_stack_holds_the_previous_decisions_states() -> None:
    env = VerticalOnly(_env(), stack=3)
    first, _ = env.reset(seed=2)
    n = env.observation_space.shape[0]
    s0 = np.asarray(env.last_raw_obs[:STATE_SIZE], np.float32)
    np.testing.assert_array_equal(first[n - 2 * STATE_SIZE : n - STATE_SIZE], s0)
    env.step(np.array([1.0], np.float32))
    s1 = np.asarray(env.last_raw_obs[:STATE_SIZE], np.float32)
    obs, *_ = env.step(np.array([1.0], np.float32))
    np.testing.assert_array_equal(obs[n - 2 * STATE_SIZE : n - STATE_SIZE], s0)
    np.testing.assert_array_equal(obs[n - STATE_SIZE :], s1)


def test_the_residual_at_zero_is_the_rule() -> None:
    wrapped = ResidualOnRule(_env(60.0))
    wrapped.reset(seed=7)
    steps = 0
    while True:
        _, _, te, tr, info = wrapped.step(np.zeros(4, np.float32))
        steps += 1
        if te or tr:
            break
    raw = _env(60.0)
    obs, _ = raw.reset(seed=7)
    rule = ScriptedPolicy("forecast", env_facts(raw))
    k = 0
    while True:
        obs, _, te, tr, raw_info = raw.step(rule.predict(obs)[0])
        k += 1
        if te or tr:
            break
    assert raw_info["outcome"] == info["outcome"]
    assert -(-k // wrapped.steps_per_decision) == steps
    np.testing.assert_array_equal(obs, wrapped.last_raw_obs)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"stack": 0}, "stack"),
        ({"max_sink_mps": 3.0}, "max_sink_mps"),
        ({"authority": 0.0, "design": "residual"}, "authority"),
        ({"rule": "nope", "design": "residual"}, "rule"),
        ({"decision_hz": 7.0}, "decision_hz"),
        ({"design": "lateral"}, "design"),
    ],
)
def test_bad_arguments_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    facts = env_facts(_env())
    design = kwargs.pop("design", "vertical")
    with pytest.raises(ValueError, match=field):
        PilotDesign(facts, design, **kwargs)


def test_window_leads_observe_the_window_probability_of_each_touchdown_time() -> None:
    from agents.policies.scripted import window_predictor_for
    from ship_landing_env.obs import unpack_observation

    plain = VerticalOnly(_env(20.0, **AR_SPREAD), stack=2)
    env = VerticalOnly(_env(20.0, **AR_SPREAD), stack=2, window_leads=6)
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 6
    check_env(env, skip_render_check=True)
    wp = window_predictor_for(env.facts)
    obs, _ = env.reset(seed=2)  # a sea that rests within the first decisions
    seen = []
    for _ in range(40):
        obs, _, te, tr, _ = env.step(np.array([1.0], np.float32))  # hold station
        o = unpack_observation(env.last_raw_obs, env.facts.layout)
        want = [
            wp.probability_from_distribution(o.forecast, o.forecast_std, lead + o.forecast_age_s)
            for lead in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
        ]
        got = obs[-6:]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
        assert np.all((got >= 0.0) & (got <= 1.0))
        seen.append(got)
        if te or tr:
            break
    assert np.ptp(np.array(seen)) > 0.0  # the probabilities move with the sea


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({}, "window_leads: .*forecaster='ar_long'"), ({"forecaster": "ar_long"}, "forecast_spread")],
)
def test_window_leads_need_ar_long_and_its_spread(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        VerticalOnly(_env(**kwargs), window_leads=4)
    with pytest.raises(ValueError, match="window_leads"):
        PilotDesign(env_facts(_env(**AR_SPREAD)), "vertical", window_leads=17)


def test_timing_ids_are_refused() -> None:
    with pytest.raises(ValueError, match="Landing ids only"):
        VerticalOnly(gym.make("ShipLanding/Timing-v2"))


@pytest.mark.parametrize(("design", "leads"), [("vertical", 0), ("residual", 0), ("vertical", 4)])
def test_a_saved_agent_flies_the_raw_env_as_through_its_wrapper(
    design: str, leads: int, tmp_path: Path
) -> None:
    from stable_baselines3 import PPO

    cls = VerticalOnly if design == "vertical" else ResidualOnRule
    env_kwargs = AR_SPREAD if leads else {}
    wrapped = cls(_env(12.0, **env_kwargs), stack=2, window_leads=leads)
    model = PPO("MlpPolicy", wrapped, n_steps=64, batch_size=32, seed=3, device="cpu")
    model.policy.log_std.data[:] = -3.0  # deterministic actions are the mean anyway
    model.save(tmp_path / "model.zip")
    meta: dict[str, Any] = {"algo": "ppo", "env_id": ENV, "wrapper": design, "stack": 2}
    meta.update({"decision_hz": 5.0, "window_leads": leads})
    (tmp_path / "train.json").write_text(json.dumps(meta))

    obs, _ = wrapped.reset(seed=21)
    decisions = []
    while True:
        act, _ = model.predict(obs, deterministic=True)
        decisions.append(act)
        obs, _, te, tr, info = wrapped.step(act)
        if te or tr:
            break

    raw = _env(12.0, **env_kwargs)
    policy = SB3Policy(tmp_path / "model.zip", env_facts(raw), trusted=True)
    raw_obs, _ = raw.reset(seed=21)
    start = np.array([True])
    while True:
        act, _ = policy.predict(raw_obs[None], episode_start=start)
        start = np.array([False])
        raw_obs, _, te, tr, raw_info = raw.step(act[0])
        if te or tr:
            break
    assert raw_info["outcome"] == info["outcome"]
    np.testing.assert_array_equal(raw_obs, wrapped.last_raw_obs)
    assert len(decisions) > 10
