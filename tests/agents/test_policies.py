"""Scripted policies and the policy registry on both environments."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import ship_landing_env  # noqa: F401
from agents.evaluation.run import EvalSpec, make_eval_env, run_episode
from agents.policies.registry import make_policy, policy_names
from agents.policies.scripted import RULES

ENVS = ("ShipLanding/Timing-v0", "ShipLanding/Landing-v0")
SHORT = {"episode_seconds": 20.0}


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("rule", RULES)
def test_scripted_policies_run_an_episode(env_id: str, rule: str) -> None:
    env = make_eval_env(EvalSpec(rule, env_id, env_kwargs=SHORT))
    policy = make_policy(rule, env)
    res = run_episode(env, policy, 0, 123)
    assert res.outcome in ship_landing_env.envs.OUTCOMES
    assert res.steps >= 1
    obs, _ = env.reset(seed=1)
    single, _ = policy.predict(obs)
    batch, _ = policy.predict(np.stack([obs, obs]))
    assert np.shape(batch) == (2, *np.shape(single))
    assert env.action_space.contains(single if np.ndim(single) else int(single))
    env.close()


def test_sb3_evaluate_policy_accepts_a_scripted_policy() -> None:
    def make() -> gym.Env:
        return Monitor(gym.make("ShipLanding/Timing-v0", episode_seconds=10.0))

    venv = DummyVecEnv([make, make])
    venv.seed(5)
    policy = make_policy("naive", venv.envs[0])
    mean, _ = evaluate_policy(policy, venv, n_eval_episodes=2, warn=False)  # type: ignore[arg-type]
    assert np.isfinite(mean)
    venv.close()


def test_oracle_succeeds_more_often_than_naive_on_fixed_seeds() -> None:
    wins = {}
    for rule in ("oracle", "naive"):
        env = make_eval_env(
            EvalSpec(rule, "ShipLanding/Timing-v0", env_kwargs={"episode_seconds": 90.0})
        )
        policy = make_policy(rule, env)
        wins[rule] = sum(run_episode(env, policy, i, 1000 + i).is_success for i in range(10))
        env.close()
    assert wins["oracle"] >= 8
    assert wins["oracle"] > wins["naive"]


def test_registry_errors() -> None:
    env = gym.make("ShipLanding/Timing-v0", episode_seconds=5.0)
    assert set(RULES) <= set(policy_names())
    with pytest.raises(ValueError, match="unknown name"):
        make_policy("nope", env)
    with pytest.raises(FileNotFoundError):
        make_policy("missing/model.zip", env)
    with pytest.raises(ValueError, match="oracle"):
        make_policy("oracle", env)  # needs forecaster="oracle"
    env.close()


@pytest.mark.parametrize("name", ["ppo_timing", "ppo_landing"])
def test_shipped_policies_load_by_name_and_act(name: str) -> None:
    import json
    from importlib import resources

    meta = json.loads(resources.files("assets.policies").joinpath(name + ".json").read_text())
    assert meta["seed"] is not None and meta["command"].startswith("python ")
    env = gym.make(meta["env_id"], episode_seconds=5.0)
    policy = make_policy(name, env)
    assert policy.vecnorm is not None  # type: ignore[union-attr]
    res = run_episode(env, policy, 0, 7)
    assert res.outcome in ship_landing_env.envs.OUTCOMES
    env.close()


V0_IDS = ("ShipLanding/Timing-v0", "ShipLanding/Landing-v0")
V1_IDS = (
    "ShipLanding/Timing-v1",
    "ShipLanding/Landing-v1",
    "ShipLanding/TimingIrregular-v1",
    "ShipLanding/LandingIrregular-v1",
)


@pytest.mark.parametrize("env_id", V0_IDS + V1_IDS)
def test_each_env_id_picks_the_margins_of_its_version(env_id: str) -> None:
    from agents.policies.rest_forecast import RestMargins
    from agents.policies.scripted import (
        DEFAULT_MARGINS,
        LANDING_MARGINS,
        V1_LANDING_MARGINS,
        V1_TIMING_MARGINS,
        env_version,
    )

    timing = "Timing" in env_id
    if env_version(env_id) == 0:
        table = DEFAULT_MARGINS if timing else {**DEFAULT_MARGINS, **LANDING_MARGINS}
    else:
        table = V1_TIMING_MARGINS if timing else V1_LANDING_MARGINS
    for rule in RULES:
        env = make_eval_env(EvalSpec(rule, env_id, env_kwargs={"episode_seconds": 5.0}))
        policy = make_policy(rule, env)
        assert policy.margins == table.get(rule, RestMargins()), rule  # type: ignore[attr-defined]
        env.close()


def test_v0_margins_are_the_first_release_ones_and_v1_forecast_margins_differ() -> None:
    from agents.policies.rest_forecast import RestMargins
    from agents.policies.scripted import (
        DEFAULT_MARGINS,
        LANDING_MARGINS,
        MARGIN_TABLES,
        V1_LANDING_MARGINS,
        V1_TIMING_MARGINS,
        env_version,
    )

    # the margins the recorded results/eval/*.json were flown with
    assert DEFAULT_MARGINS == {
        "reactive": RestMargins(scale=1.0),
        "forecast": RestMargins(scale=0.9, lead_s=0.25, lag_s=0.25, vz_scale=0.75),
        "oracle": RestMargins(scale=0.98, lead_s=0.15, lag_s=0.15),
    }
    assert LANDING_MARGINS == {"forecast": RestMargins(0.95, 0.15, 0.15, 0.85)}
    assert MARGIN_TABLES[(0, True)] is DEFAULT_MARGINS
    assert V1_TIMING_MARGINS["forecast"] != DEFAULT_MARGINS["forecast"]
    assert V1_LANDING_MARGINS["forecast"] != LANDING_MARGINS["forecast"]
    assert [env_version(i) for i in ("ShipLanding/Landing-v0", "X/Timing-v12", "LandingEnv")] == [
        0,
        12,
        0,
    ]


def test_naive_follows_the_deck_on_v0_and_descends_over_the_sea_on_v1() -> None:
    """On v1 the naive descent is a plain autoland: its vertical command relative to
    the pad is the descent rate minus the pad's measured vertical speed, so the deck
    rising into it adds to the sink rate (and makes hard landings)."""
    from agents.policies.scripted import LandingFlight, landing_command
    from ship_landing_env.deck.rest import pad_vertical_velocity_from_motion
    from ship_landing_env.obs import unpack_observation

    for env_id, plain in [("ShipLanding/Landing-v0", False), ("ShipLanding/Landing-v1", True)]:
        env = gym.make(env_id)
        try:
            assert make_policy("naive", env).flight.follow_deck is not plain
            assert make_policy("reactive", env).flight.follow_deck
        finally:
            env.close()
    env = gym.make("ShipLanding/Landing-v1")
    try:
        facts = make_policy("naive", env).facts
        obs, _ = env.reset(seed=4)
        pad, diff = [], []
        for _ in range(90):
            o = unpack_observation(obs.astype(np.float64), facts.layout)
            follow = landing_command(o, facts, LandingFlight(), True)
            over_sea = landing_command(o, facts, LandingFlight(follow_deck=False), True)
            pad.append(
                pad_vertical_velocity_from_motion(
                    o.deck_measured, o.deck_rates_measured, facts.lever_arm
                )
            )
            diff.append(over_sea[2] - follow[2])
            assert np.array_equal(over_sea[[0, 1, 3]], follow[[0, 1, 3]])
            obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        assert np.ptp(pad) > 0.2  # the pad does move
        scale = facts.velocity_scale[2]
        expected = np.clip((-1.0 - np.array(pad)) / scale, -1.0, 1.0) + 1.0 / scale
        np.testing.assert_allclose(diff, expected, atol=1e-5)  # within the command's range
    finally:
        env.close()


def test_the_spread_aware_margins_need_and_take_the_spread() -> None:
    from agents.envinfo import env_facts
    from agents.policies.rest_forecast import RestMargins
    from agents.policies.scripted import (
        SPREAD_MARGIN_TABLES,
        V1_LANDING_MARGINS,
        V1_TIMING_MARGINS,
        ScriptedPolicy,
    )

    kwargs = {"forecaster": "lstm_sea", "episode_seconds": 5.0}
    spread = make_eval_env(EvalSpec("forecast", "ShipLanding/Timing-v1", env_kwargs=kwargs | {
        "forecast_spread": True}))  # fmt: skip
    plain = make_eval_env(EvalSpec("forecast", "ShipLanding/Timing-v1", env_kwargs=kwargs))
    chosen = SPREAD_MARGIN_TABLES[(1, True)]["forecast"]
    assert chosen.spread_z > 0 and chosen != V1_TIMING_MARGINS["forecast"]
    assert make_policy("forecast", spread).margins == chosen  # type: ignore[attr-defined]
    assert make_policy("forecast", plain).margins == V1_TIMING_MARGINS["forecast"]  # type: ignore[attr-defined]
    # a rule the spread table does not list keeps its margins
    oracle = make_eval_env(EvalSpec("oracle", "ShipLanding/Timing-v1", env_kwargs=kwargs | {
        "forecast_spread": True}))  # fmt: skip
    assert make_policy("oracle", oracle).margins == V1_TIMING_MARGINS["oracle"]  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="margins.spread_z = 0.5 reads the forecast's spread"):
        ScriptedPolicy("forecast", env_facts(plain), margins=RestMargins(spread_z=0.5))
    # the Landing ids have no spread-aware margins: the plain v1 ones
    land = make_eval_env(EvalSpec("forecast", "ShipLanding/Landing-v1", env_kwargs=kwargs | {
        "forecast_spread": True}))  # fmt: skip
    assert make_policy("forecast", land).margins == V1_LANDING_MARGINS["forecast"]  # type: ignore[attr-defined]
    for env in (spread, plain, oracle, land):
        env.close()


def test_a_huge_spread_stops_every_commit_and_a_zero_one_changes_nothing() -> None:
    """The spread-aware rule reads the spread block: the same observation with a
    zero spread commits where the plain rule does, with a huge one never."""
    from agents.envinfo import env_facts
    from agents.policies.rest_forecast import RestMargins
    from agents.policies.scripted import ScriptedPolicy

    env = make_eval_env(EvalSpec("forecast", "ShipLanding/Timing-v1", env_kwargs={
        "forecaster": "lstm_sea", "forecast_spread": True}))  # fmt: skip
    facts = env_facts(env)
    sl = facts.layout.forecast_std
    base = ScriptedPolicy("forecast", facts, margins=RestMargins(0.9, 0.3, 0.3, 0.7))
    aware = ScriptedPolicy("forecast", facts, margins=RestMargins(0.9, 0.3, 0.3, 0.7, 1.0))
    obs, _ = env.reset(seed=4)
    commits = zero_same = 0
    for _ in range(900):
        zero, huge = obs.copy(), obs.copy()
        zero[sl], huge[sl] = 0.0, 10.0
        d = base.decide(obs)
        commits += d
        zero_same += aware.decide(zero) == d
        assert aware.decide(huge) == 0
        obs, *_ = env.step(0)  # keep holding, to see many decisions
    assert commits > 0 and zero_same == 900
    env.close()


def test_a_forecaster_s_own_margins_apply_only_where_they_were_tuned() -> None:
    """``FORECASTER_MARGINS`` holds for its env id built with that forecaster's name:
    not on the other Timing id, not for an instance of the same forecaster, and not
    when the observation carries the spread (the spread-aware margins win there)."""
    from agents.envinfo import env_facts
    from agents.policies.scripted import (
        FORECASTER_MARGINS,
        SPREAD_MARGIN_TABLES,
        V1_TIMING_MARGINS,
        margins_for,
    )
    from predictors import load_forecaster

    own = FORECASTER_MARGINS[("ShipLanding/Timing-v1", "ar_long")]["forecast"]
    assert own != V1_TIMING_MARGINS["forecast"]

    def margins(env_id: str, **kwargs: object) -> object:
        env = gym.make(env_id, episode_seconds=5.0, **kwargs)
        try:
            facts = env_facts(env)
            return margins_for("forecast", facts), margins_for("oracle", facts)
        finally:
            env.close()

    assert margins("ShipLanding/Timing-v1", forecaster="ar_long") == (
        own,
        V1_TIMING_MARGINS["oracle"],
    )
    plain = (V1_TIMING_MARGINS["forecast"], V1_TIMING_MARGINS["oracle"])
    assert margins("ShipLanding/TimingIrregular-v1", forecaster="ar_long") == plain
    assert margins("ShipLanding/Timing-v1", forecaster=load_forecaster("ar_long")) == plain
    assert margins("ShipLanding/Timing-v1") == plain
    blend = FORECASTER_MARGINS[("ShipLanding/Timing-v1", "lstm_ar_blend")]["forecast"]
    assert margins("ShipLanding/Timing-v1", forecaster="lstm_ar_blend")[0] == blend
    assert margins("ShipLanding/TimingIrregular-v1", forecaster="lstm_ar_blend") == plain
    spread = SPREAD_MARGIN_TABLES[(1, True)]["forecast"]
    got = margins("ShipLanding/Timing-v1", forecaster="ar_long", forecast_spread=True)
    assert got == (spread, V1_TIMING_MARGINS["oracle"])


@pytest.mark.parametrize(
    ("env_id", "sea"),
    [("ShipLanding/Landing-v1", "sea_state_5"), ("ShipLanding/LandingIrregular-v1", "irregular")],
)
def test_an_eval_spec_without_a_sea_flies_the_ids_own(env_id: str, sea: str) -> None:
    spec = EvalSpec("forecast", env_id)
    assert spec.sea == sea
    env = make_eval_env(spec)
    assert env.unwrapped.sea == sea  # the default used to be sea_state_5 for every id
    env.close()
