"""End-to-end agents: the shaped Landing-v1 reward, the EndToEnd wrapper, the
learning-curve callback, training a tiny agent and loading it by path."""

from __future__ import annotations

import json
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env
from agents.envinfo import env_facts
from agents.features.decisions import touchdown_window_features
from agents.features.end_to_end import (
    EndToEnd,
    end_to_end_observation,
    end_to_end_size,
    steps_per_decision,
)
from agents.policies.scripted import descent_touchdown_in_s
from ship_landing_env.deck.rest import rest_ratios
from ship_landing_env.obs import unpack_observation

DOWN = np.array([0.0, 0.0, -0.5, 0.0], dtype=np.float32)


def test_landing_v1_has_the_shaped_reward_and_a_threshold() -> None:
    spec = gym.spec("ShipLanding/Landing-v1")
    assert spec.kwargs["reward"] == "shaped"
    assert spec.reward_threshold == ship_landing_env.LANDING_V1_REWARD_THRESHOLD
    assert gym.spec("ShipLanding/LandingIrregular-v1").kwargs["reward"] == "shaped"
    assert "reward" not in gym.spec("ShipLanding/Landing-v0").kwargs
    assert gym.spec("ShipLanding/Landing-v0").reward_threshold is None
    assert "reward" not in gym.spec("ShipLanding/Timing-v1").kwargs


def test_unknown_reward_is_refused() -> None:
    with pytest.raises(ValueError, match="reward"):
        gym.make("ShipLanding/Landing-v1", reward="sparse")


def test_shaped_terms_add_up_and_telescope_to_the_potential_change() -> None:
    env = gym.make("ShipLanding/Landing-v1", episode_seconds=20.0)
    env.reset(seed=3)
    u = env.unwrapped
    phi0 = sum(u._potential())
    sums = {k: 0.0 for k in ("horizontal", "height", "speed")}
    for _ in range(300):
        _, r, term, trunc, info = env.step(DOWN)
        terms = {k[7:]: v for k, v in info.items() if k.startswith("reward_")}
        assert set(terms) == {"horizontal", "height", "speed", "terminal"}
        assert r == pytest.approx(sum(terms.values()), abs=1e-12)
        for k in sums:
            sums[k] += terms[k]
        if term or trunc:
            break
    assert sum(sums.values()) == pytest.approx(sum(u._potential()) - phi0, abs=1e-9)
    # descending towards the pad: the height term paid more than 1 per 1 m lost
    assert sums["height"] > 1.0


def test_shaped_height_term_is_its_weight_times_the_height_lost() -> None:
    env = gym.make("ShipLanding/Landing-v1", height_weight=3.0, episode_seconds=5.0)
    env.reset(seed=1)
    u = env.unwrapped
    z0 = u.true_relative_state()[0][2]
    _, _, _, _, info = env.step(DOWN)
    z1 = u.true_relative_state()[0][2]
    assert info["reward_height"] == pytest.approx(3.0 * (z0 - z1), rel=1e-9)


def test_the_rest_term_is_off_by_default_and_changes_nothing() -> None:
    runs = []
    for kw in ({}, {"rest_weight": 0.0}):
        env = gym.make("ShipLanding/Landing-v1", episode_seconds=3.0, **kw)
        env.reset(seed=5)
        runs.append([env.step(DOWN)[1:] for _ in range(30)])
        assert "reward_rest" not in runs[-1][-1][3]
    assert [r[0] for r in runs[0]] == [r[0] for r in runs[1]]


def test_deck_rest_ratio_is_the_true_decks_largest_rest_ratio_now() -> None:
    env = gym.make("ShipLanding/Landing-v1", lever_arm=(-20.0, 3.0), episode_seconds=5.0)
    env.reset(seed=2)
    u = env.unwrapped
    for _ in range(20):
        env.step(DOWN)
    t = u.t0 + u.t
    m = np.asarray(u.model.motion(np.array([t])))
    vz = u.model.pad_vertical_velocity(np.array([t]), u.lever_arm)
    expected = max(float(np.max(r)) for r in rest_ratios(m[:, 2], m[:, 1], vz, u.rest))
    assert u.deck_rest_ratio() == pytest.approx(expected, rel=1e-6)


def test_the_rest_term_charges_being_low_over_a_deck_not_at_rest() -> None:
    w, zone = 30.0, 20.0  # a zone above the start, so the term acts from the first step
    env = gym.make("ShipLanding/Landing-v1", rest_weight=w, rest_zone_m=zone, episode_seconds=20.0)
    env.reset(seed=4)
    u = env.unwrapped
    assert u.reward_terms == ("horizontal", "height", "speed", "rest", "terminal")
    phi0 = u._potential()[3]
    total, seen_moving = 0.0, False
    for _ in range(400):
        _, r, term, trunc, info = env.step(DOWN)
        terms = {k[7:]: v for k, v in info.items() if k.startswith("reward_")}
        assert set(terms) == set(u.reward_terms)
        assert r == pytest.approx(sum(terms.values()), abs=1e-12)
        total += terms["rest"]
        height = max(u.true_relative_state()[0][2] - u.params.gear_height_m, 0.0)
        excess = min(max(u.deck_rest_ratio() - 1.0, 0.0), 1.0)
        phi = -w * max(1.0 - height / zone, 0.0) * excess
        assert u._potential()[3] == pytest.approx(phi, abs=1e-12)
        seen_moving |= phi < -1.0
        if term or trunc:
            break
    assert seen_moving  # seed 4's deck leaves rest while the UAV is in the zone
    assert total == pytest.approx(u._potential()[3] - phi0, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"rest_weight": -1.0}, "rest_weight"),
        ({"rest_weight": float("nan")}, "rest_weight"),
        ({"rest_zone_m": 0.0}, "rest_zone_m"),
        ({"rest_weight": 5.0, "reward": "v0"}, "rest_weight"),
    ],
)
def test_bad_rest_term_settings_are_refused_by_name(kwargs: dict, field: str) -> None:
    with pytest.raises((ValueError, TypeError), match=field):
        gym.make("ShipLanding/Landing-v1", **kwargs)


def test_the_wrapper_holds_the_action_and_sums_rewards() -> None:
    raw = gym.make("ShipLanding/Landing-v1", episode_seconds=10.0)
    env = EndToEnd(raw, decision_hz=5.0)
    assert env.steps_per_decision == 6
    obs, _ = env.reset(seed=5)
    assert obs.shape == env.observation_space.shape == (raw.observation_space.shape[0],)
    t0 = raw.unwrapped.t
    _, r, _, _, info = env.step(DOWN)
    assert raw.unwrapped.t - t0 == pytest.approx(0.2)
    terms = sum(v for k, v in info.items() if k.startswith("reward_"))
    assert r == pytest.approx(terms, abs=1e-12)
    # the same six raw steps give the same summed reward
    ref = gym.make("ShipLanding/Landing-v1", episode_seconds=10.0)
    ref.reset(seed=5)
    assert r == pytest.approx(sum(ref.step(DOWN)[1] for _ in range(6)), abs=1e-12)


def test_the_time_cost_is_charged_per_simulated_second_of_the_decision() -> None:
    plain = EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=10.0), decision_hz=5.0)
    costly = EndToEnd(
        gym.make("ShipLanding/Landing-v1", episode_seconds=10.0), decision_hz=5.0, time_cost=0.5
    )
    plain.reset(seed=5)
    costly.reset(seed=5)
    _, r0, _, _, info0 = plain.step(DOWN)
    _, r1, _, _, info1 = costly.step(DOWN)
    assert "reward_time" not in info0
    assert info1["reward_time"] == pytest.approx(-0.5 * 0.2)
    assert r1 == pytest.approx(r0 - 0.1, abs=1e-12)
    assert r1 == pytest.approx(sum(v for k, v in info1.items() if k.startswith("reward_")))
    with pytest.raises(ValueError, match="time_cost"):
        EndToEnd(gym.make("ShipLanding/Landing-v1"), time_cost=-1.0)


def test_the_episode_ends_inside_a_decision() -> None:
    env = EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=1.1), decision_hz=1.0)
    env.reset(seed=0)
    _, _, term, trunc, _ = env.step(np.zeros(4))
    assert not (term or trunc)
    _, _, term, trunc, info = env.step(np.zeros(4))
    assert trunc and info["outcome"] == "timeout"
    assert env.unwrapped.steps == 33


def test_margin_features_follow_the_raw_observation() -> None:
    env = EndToEnd(gym.make("ShipLanding/Landing-v1"), features="obs_row_margins")
    obs, _ = env.reset(seed=2)
    facts = env_facts(env)
    n = facts.layout.size
    assert obs.shape == (end_to_end_size(facts, "obs_row_margins"),) == (n + 3 * 20,)
    np.testing.assert_array_equal(obs[:n], env.unwrapped._obs)
    assert np.all((obs[n:] >= 0) & (obs[n:] <= 5))
    np.testing.assert_array_equal(
        end_to_end_observation(env.unwrapped._obs, facts, "obs_row_margins"), obs
    )


@pytest.mark.parametrize("hz", [0.0, 7.0, 60.0, math.nan])
def test_a_decision_rate_must_divide_the_control_rate(hz: float) -> None:
    with pytest.raises(ValueError, match="decision_hz"):
        steps_per_decision(30.0, hz)


def test_the_wrapper_refuses_timing_and_unknown_features() -> None:
    with pytest.raises(ValueError, match="Landing"):
        EndToEnd(gym.make("ShipLanding/Timing-v1"))
    with pytest.raises(ValueError, match="features"):
        EndToEnd(gym.make("ShipLanding/Landing-v1"), features="touchdown")


def test_train_tiny_agent_write_curve_and_load_it(tiny_e2e_args: Any) -> None:
    from agents.evaluation.run import run_episode
    from agents.policies.registry import make_policy
    from scripts.train_agent import main

    args = tiny_e2e_args(
        features="obs_row_margins", n_envs=2, timesteps=128, curve_episodes=2, curve_freq=64
    )
    out = main(args)
    meta = json.loads((out / "train.json").read_text())
    assert meta["wrapper"] == "end_to_end" and meta["decision_hz"] == 5.0
    rows = [json.loads(line) for line in (out / "curve.jsonl").read_text().splitlines()]
    assert [r["agent_steps"] for r in rows] == [0, 64, 128]
    assert all(r["episodes"] == 2 and r["control_steps"] == 6 * r["agent_steps"] for r in rows)
    env = gym.make("ShipLanding/Landing-v1", episode_seconds=4.0)
    policy = make_policy(str(out), env)
    res = run_episode(env, policy, 0, 7)
    assert res.steps == 120 and res.outcome == "timeout"
    # the command is held for six control steps
    obs, _ = env.reset(seed=1)
    policy.reset()
    acts = []
    for i in range(7):
        a, _ = policy.predict(obs, episode_start=np.array([i == 0]))
        acts.append(a)
        obs = env.step(a)[0]
    assert all(np.array_equal(acts[0], a) for a in acts[:6]) and acts[0].shape == (4,)


def _descend_to_touchdown(env: gym.Env, seed: int, sink: float = 0.5) -> dict:
    env.reset(seed=seed)
    u = env.unwrapped
    while True:
        (x, y, _), _ = u.true_relative_state()
        down = -sink if math.hypot(x, y) < 0.5 else 0.0
        a = np.clip(np.array([-x / 3, -y / 3, down, 0.0], dtype=np.float32), -1, 1)
        _, _, term, trunc, info = env.step(a)
        if term or trunc:
            return info


def test_a_touchdown_outside_rest_costs_by_how_far_the_deck_was_from_rest() -> None:
    env = EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=60.0))
    seen = []
    for seed in (0, 3, 4):
        info = _descend_to_touchdown(env, seed)
        assert info["outcome"] == "outside_rest_period"
        excess = env.unwrapped._rest_excess
        assert excess is not None and excess > 0
        expected = -50.0 * min(max(excess, 0.1), 1.0)
        assert info["reward_terminal"] == pytest.approx(expected)
        seen.append(info["reward_terminal"])
    assert min(seen) == -50.0 and max(seen) > -20.0  # graded, not one flat penalty
    v0 = gym.make("ShipLanding/Landing-v1", reward="v0", episode_seconds=60.0)
    info = _descend_to_touchdown(EndToEnd(v0), 3)
    assert info["outcome"] == "outside_rest_period" and info["reward_terminal"] == -50.0


def test_a_hard_landing_costs_by_its_sink_rate_excess() -> None:
    env = EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=60.0))
    info = _descend_to_touchdown(env, 2, sink=0.9)  # 1.8 m/s commanded
    assert info["outcome"] == "hard_landing"
    sink_excess = info["touchdown"]["sink_rate_mps"] / 1.5 - 1.0
    excess = env.unwrapped._rest_excess
    assert excess >= sink_excess > 0
    assert info["reward_terminal"] == pytest.approx(-50.0 * min(max(excess, 0.1), 1.0))
    assert info["reward_terminal"] > -50.0


@pytest.mark.parametrize(
    ("name", "env_id"),
    [
        ("e2e_landing_v1", "ShipLanding/Landing-v1"),
        ("e2e_bc_ppo_landing_irregular_v1", "ShipLanding/LandingIrregular-v1"),
    ],
)
def test_the_shipped_end_to_end_agent_loads_by_name_and_holds_its_command(
    name: str, env_id: str
) -> None:
    from agents.policies.registry import make_policy, shipped_policy_names

    assert name in shipped_policy_names()
    env = gym.make(env_id, episode_seconds=2.0)
    policy = make_policy(name, env)
    meta = policy.meta  # type: ignore[attr-defined]
    assert meta["wrapper"] == "end_to_end" and meta["env_id"] == env_id
    assert policy.steps_per_decision == round(30 / meta["decision_hz"])  # type: ignore[attr-defined]
    obs, _ = env.reset(seed=0)
    policy.reset()
    acts = []
    for i in range(policy.steps_per_decision + 1):  # type: ignore[attr-defined]
        a, _ = policy.predict(obs, episode_start=np.array([i == 0]))
        assert a.shape == (4,) and np.all(np.abs(a) <= 1)
        acts.append(a)
        obs = env.step(a)[0]
    assert all(np.array_equal(acts[0], a) for a in acts[:-1])
    with pytest.raises(ValueError, match="Landing"):
        make_policy(name, gym.make("ShipLanding/Timing-v1"))


@pytest.mark.parametrize("name", ["e2e_curriculum_landing_v1", "e2e_scratch_landing_v1"])
def test_the_curriculum_agent_lands_where_its_curriculum_started(name: str) -> None:
    """The from-scratch curriculum agents (the second went on from the first),
    started centred 3 m above the pad on seas at 30 % of their height (the
    curriculum's first stage), land."""
    from agents.policies.registry import make_policy, shipped_policy_names

    assert name in shipped_policy_names()
    env = gym.make(
        "ShipLanding/Landing-v1", episode_seconds=60.0, sea_options={"amplitude_scale": 0.3}
    )
    policy = make_policy(name, env)
    outcomes = []
    for seed in range(6):
        policy.reset()
        obs, _ = env.reset(seed=seed, options={"start_scale": 0.0})
        first, done = True, False
        while not done:
            a, _ = policy.predict(obs, episode_start=np.array([first]))
            first = False
            obs, _, term, trunc, info = env.step(a)
            done = term or trunc
        outcomes.append(info["outcome"])
    assert outcomes.count("success") >= 5, outcomes


def test_touchdown_margins_say_whether_a_descent_now_meets_the_rest_limits() -> None:
    env = EndToEnd(gym.make("ShipLanding/Landing-v1"), features="obs_touchdown_margins")
    obs, _ = env.reset(seed=3)
    facts = env_facts(env)
    n, h = facts.layout.size, facts.layout.horizon
    assert env.observation_space.shape == obs.shape == (n + 3 * h + 3,)
    rows = end_to_end_observation(env.unwrapped._obs, facts, "obs_row_margins")
    np.testing.assert_array_equal(obs[: n + 3 * h], rows)
    o = unpack_observation(env.unwrapped._obs, facts.layout)
    np.testing.assert_array_equal(obs[n + 3 * h :], touchdown_window_features(o, facts))
    # the window is where a descent from the observed height touches: from higher up, later
    o.pos_rel_pad_m[2] = 6.0
    high = touchdown_window_features(o, facts)
    later = descent_touchdown_in_s(o, facts)
    o.pos_rel_pad_m[2] = 1.0
    assert later > descent_touchdown_in_s(o, facts) + 4.0
    assert not np.array_equal(high, touchdown_window_features(o, facts))
