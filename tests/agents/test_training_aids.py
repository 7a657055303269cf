"""The end-to-end training aids: the sea and start curricula and the continuous warm start."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401
from agents.features.end_to_end import EndToEnd
from agents.training.curriculum import SeaCurriculum, StartCurriculum, curriculum_scale
from ship_landing_env.deck import deck_model


def test_amplitude_scale_scales_only_the_amplitudes_of_the_same_draw() -> None:
    a = deck_model("sea_state_5", rng=3)
    b = deck_model("sea_state_5", rng=3, amplitude_scale=0.4)
    t = np.linspace(0.0, 60.0, 31)
    np.testing.assert_allclose(np.asarray(b.motion(t)), 0.4 * np.asarray(a.motion(t)), atol=1e-12)
    np.testing.assert_array_equal(b.pitch[:, 1:], a.pitch[:, 1:])
    for bad in (0.0, -1.0, 2.5, float("nan")):
        with pytest.raises(ValueError, match="amplitude_scale"):
            deck_model("sea_state_5", amplitude_scale=bad)


def test_an_irregular_sea_scales_every_wave_component_of_the_same_draw() -> None:
    a = deck_model("irregular", rng=5, sea_state=6)
    b = deck_model("irregular", rng=5, sea_state=6, amplitude_scale=0.3)
    t = np.linspace(0.0, 120.0, 61)
    np.testing.assert_allclose(np.asarray(b.motion(t)), 0.3 * np.asarray(a.motion(t)), atol=1e-12)
    assert a.sea is not None and b.sea is not None
    assert b.sea.hs_m == pytest.approx(0.3 * a.sea.hs_m)
    np.testing.assert_allclose(b.sea.wave_elevation(t), 0.3 * a.sea.wave_elevation(t), atol=1e-12)
    np.testing.assert_array_equal(b.sea.omega_e, a.sea.omega_e)
    same = deck_model("irregular", rng=5, sea_state=6, amplitude_scale=1.0)
    np.testing.assert_array_equal(same.heave, a.heave)
    assert same.name == a.name
    for bad in (0.0, 3.0, "calm"):
        with pytest.raises(ValueError, match="amplitude_scale"):
            deck_model("irregular", rng=5, amplitude_scale=bad)


def test_the_curriculum_calms_the_irregular_seas_and_not_the_wind() -> None:
    env = SeaCurriculum(gym.make("ShipLanding/LandingIrregular-v1"), 0.2, ramp_steps=10**6)
    obs, info = env.reset(seed=8)
    ref = gym.make("ShipLanding/LandingIrregular-v1")
    ref_obs, _ = ref.reset(seed=8)
    assert info["amplitude_scale"] == 0.2
    calm, full = env.unwrapped.model, ref.unwrapped.model
    t = np.linspace(0.0, 60.0, 31)
    np.testing.assert_allclose(
        np.asarray(calm.motion(t)), 0.2 * np.asarray(full.motion(t)), atol=1e-12
    )
    wind = env.unwrapped.layout.wind_over_deck  # the same wind: the anemometer agrees
    np.testing.assert_array_equal(obs[wind], ref_obs[wind])
    assert np.linalg.norm(ref_obs[wind][:1]) > 1.0


def test_the_schedule_holds_ramps_and_ends_at_one() -> None:
    assert curriculum_scale(0, 0.3, 100, 50) == 0.3
    assert curriculum_scale(49, 0.3, 100, 50) == 0.3
    assert curriculum_scale(100, 0.3, 100, 50) == pytest.approx(0.65)
    assert curriculum_scale(150, 0.3, 100, 50) == 1.0
    assert curriculum_scale(10**9, 0.3, 100, 50) == 1.0
    assert curriculum_scale(0, 0.0, 100) == 0.0
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match="start_scale"):
            curriculum_scale(0, bad, 100)


def test_the_curriculum_calms_the_deck_the_agent_flies() -> None:
    env = SeaCurriculum(gym.make("ShipLanding/Landing-v1"), 0.25, ramp_steps=2)
    _, info = env.reset(seed=4)
    calm = env.unwrapped.model
    ref = gym.make("ShipLanding/Landing-v1")
    ref.reset(seed=4)
    full = ref.unwrapped.model
    assert info["amplitude_scale"] == 0.25
    np.testing.assert_allclose(calm.heave[:, 0], 0.25 * full.heave[:, 0])
    env.step(env.action_space.sample())
    env.step(env.action_space.sample())
    _, info = env.reset(seed=4)  # the ramp is over: the env's own seas again
    assert info["amplitude_scale"] == 1.0
    np.testing.assert_array_equal(env.unwrapped.model.heave, full.heave)
    with pytest.raises(ValueError, match="random sea"):
        SeaCurriculum(gym.make("ShipLanding/Landing-v1", sea="knox"), 0.5, 10)
    with pytest.raises(ValueError, match="start_scale"):
        SeaCurriculum(gym.make("ShipLanding/Landing-v1"), 0.0, 10)


class _Outcomes(gym.Env):
    """A stand-in Landing env whose episodes last one step and succeed as told."""

    def __init__(self, successes: list[bool]) -> None:
        self.successes = list(successes)
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (1,))
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,))

    def reset(self, **kwargs: Any) -> Any:
        return np.zeros(1, np.float32), {}

    def step(self, action: Any) -> Any:
        return np.zeros(1, np.float32), 0.0, True, False, {"is_success": self.successes.pop(0)}


def test_a_gated_schedule_runs_only_while_the_agent_keeps_landing() -> None:
    from agents.training.curriculum import _Scheduled

    # two-episode window, gate 0.5: the clock starts once the window is full and
    # at least half of it succeeded, and stops when it falls below
    flow = [False, False, True, True, False, False, False]
    env = _Scheduled(_Outcomes(flow), 0.0, ramp_steps=10, gate=0.5, gate_window=2)
    clock = []
    for _ in flow:
        env.reset()
        env.step(np.zeros(1))
        clock.append(env.agent_steps)
    # the window before each step: [], [F], [F,F], [F,T], [T,T], [T,F], [F,F]
    assert clock == [0, 0, 0, 1, 2, 3, 3]
    env.reset()
    assert env._next_scale() == pytest.approx(0.3)
    free = _Scheduled(_Outcomes([False] * 3), 0.0, ramp_steps=10)
    for _ in range(3):
        free.step(np.zeros(1))
    assert free.agent_steps == 3  # no gate: every step counts
    for bad in (-0.5, 1.5):
        with pytest.raises(ValueError, match="gate"):
            _Scheduled(_Outcomes([]), 0.0, 10, gate=bad)


def _start_truth(env: gym.Env) -> tuple[np.ndarray, float]:
    """The UAV's true offset from the pad and its yaw right after a reset."""
    u = env.unwrapped
    state = u.world.uav_state()
    offset = np.asarray(state.position) - np.asarray(u.deck.position)
    return offset, float(u.scene.att[2])


def test_start_scale_shrinks_the_same_start_towards_the_station() -> None:
    env = gym.make("ShipLanding/Landing-v1")
    env.reset(seed=11)
    full, yaw = _start_truth(env)
    default_obs, _ = env.reset(seed=11)
    same_obs, _ = env.reset(seed=11, options={"start_scale": 1.0})
    np.testing.assert_array_equal(same_obs, default_obs)  # 1 is the env's own start
    env.reset(seed=11, options={"start_scale": 0.0})
    centred, yaw0 = _start_truth(env)
    np.testing.assert_allclose(centred, [0.0, 0.0, 3.0], atol=1e-6)
    assert abs(yaw0) < 1e-6
    env.reset(seed=11, options={"start_scale": 0.5})
    half, _ = _start_truth(env)
    np.testing.assert_allclose(half[:2], 0.5 * full[:2], atol=1e-6)
    assert half[2] == pytest.approx(3.0 + 0.5 * (full[2] - 3.0), abs=1e-6)
    assert abs(full[2] - 3.0) > 4.0  # the default start really is higher up
    for bad in (-0.1, 1.5, float("nan"), "x"):
        with pytest.raises(ValueError, match=r"start_scale.*\[0\.0, 1\.0\]"):
            env.reset(seed=11, options={"start_scale": bad})


def test_the_start_curriculum_moves_the_start_out_to_the_envs_own() -> None:
    env = StartCurriculum(gym.make("ShipLanding/Landing-v1"), 0.0, ramp_steps=4, hold_steps=2)
    _, info = env.reset(seed=5)
    assert info["start_scale"] == 0.0
    np.testing.assert_allclose(_start_truth(env)[0], [0.0, 0.0, 3.0], atol=1e-6)
    for _ in range(4):
        env.step(np.zeros(4, np.float32))
    _, info = env.reset(seed=5)
    assert info["start_scale"] == pytest.approx(0.5)
    for _ in range(2):
        env.step(np.zeros(4, np.float32))
    _, info = env.reset(seed=5)
    assert info["start_scale"] == 1.0
    ref = gym.make("ShipLanding/Landing-v1")
    ref.reset(seed=5)
    np.testing.assert_allclose(_start_truth(env)[0], _start_truth(ref)[0], atol=1e-9)
    with pytest.raises(ValueError, match="Landing ids"):
        StartCurriculum(gym.make("ShipLanding/Timing-v1"), 0.0, 10)
    with pytest.raises(ValueError, match="start_scale"):
        StartCurriculum(gym.make("ShipLanding/Landing-v1"), 1.5, 10)


def test_the_warm_start_clones_the_rules_velocity_commands() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.policies.scripted import ScriptedPolicy
    from agents.training.behaviour_cloning import behaviour_clone

    def make() -> gym.Env:
        return EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=20.0), 2.0)

    venv = VecNormalize(DummyVecEnv([make]))
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, seed=0, device="cpu")
    facts = venv.envs[0].facts
    res = behaviour_clone(model, venv, facts, "forecast", n_steps=200, epochs=40, progress=False)
    assert res["bc_samples"] == 200 and "bc_accuracy" not in res
    # the fitted mean follows the rule's command on states it has not seen
    env = make()
    obs, _ = env.reset(seed=99)
    rule = ScriptedPolicy("forecast", facts)
    errs, zero = [], []
    for _ in range(20):
        target = rule.predict(env.last_raw_obs)[0]
        got = model.predict(venv.normalize_obs(obs), deterministic=True)[0]
        errs.append(float(np.sum((got - target) ** 2)))
        zero.append(float(np.sum(target**2)))
        obs, *_ = env.step(target)
    assert np.mean(errs) < 0.25 * np.mean(zero)


def test_action_scale_reaches_the_env_as_a_fraction_of_its_range() -> None:
    raw = gym.make("ShipLanding/Landing-v1", episode_seconds=10.0)
    env = EndToEnd(raw, decision_hz=5.0, action_scale=(0.25, 0.5, 0.5, 1.0))
    env.reset(seed=2)
    seen = []
    inner_step = raw.step

    def spy(a: np.ndarray) -> tuple:
        seen.append(np.array(a))
        return inner_step(a)

    raw.step = spy  # type: ignore[method-assign]
    env.step(np.array([1.0, -2.0, 0.4, 0.2]))
    np.testing.assert_allclose(seen[0], [0.25, -0.5, 0.2, 0.2], rtol=1e-6)
    assert len(seen) == 6
    for bad in ((0.0, 1, 1, 1), (1, 1, 1), (1.5, 1, 1, 1)):
        with pytest.raises(ValueError, match="action_scale"):
            EndToEnd(gym.make("ShipLanding/Landing-v1"), action_scale=bad)


def test_a_saved_agent_replays_its_action_scale(tiny_e2e_args: Any) -> None:
    from agents.policies.registry import make_policy
    from scripts.train_agent import main

    out = main(
        tiny_e2e_args(features="obs", action_scale=(0.2, 0.2, 0.5, 0.5), n_envs=1, timesteps=32)
    )
    env = gym.make("ShipLanding/Landing-v1", episode_seconds=4.0)
    policy = make_policy(str(out), env)
    obs, _ = env.reset(seed=1)
    # whatever the network says, full deflection reaches the env scaled
    policy._model_action = lambda rows: np.full((len(rows), 4), 3.0, np.float32)
    act, _ = policy.predict(obs, episode_start=np.array([True]))
    np.testing.assert_allclose(act, [0.2, 0.2, 0.5, 0.5], rtol=1e-6)


def test_dagger_rounds_add_the_clones_own_states_labelled_by_the_rule() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.training.behaviour_cloning import behaviour_clone, collect_expert

    def make() -> gym.Env:
        return EndToEnd(gym.make("ShipLanding/Landing-v1", episode_seconds=20.0), 2.0)

    venv = VecNormalize(DummyVecEnv([make]))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, seed=0, device="cpu")
    facts = venv.envs[0].facts
    res = behaviour_clone(model, venv, facts, n_steps=30, epochs=2, progress=False, dagger_rounds=2)
    assert res["bc_samples"] == 90 and res["bc_dagger_rounds"] == 2
    # in a DAgger round the learner's actions are the ones flown
    up = np.array([[0.0, 0.0, 1.0, 0.0]], dtype=np.float32)
    flown = []
    inner = venv.envs[0].step

    def spy(a: np.ndarray) -> tuple:
        flown.append(np.array(a))
        return inner(a)

    venv.envs[0].step = spy  # type: ignore[method-assign]
    _, labels, _, commits, descends = collect_expert(
        venv, facts, "forecast", 10, 0.99, False, action_noise=0.0, learner=lambda o: up
    )
    assert commits.shape == (10,) and set(commits.tolist()) <= {0, 1}
    assert set(descends.tolist()) <= {0, 1} and np.all(descends >= commits)
    np.testing.assert_array_equal(np.stack(flown), np.repeat(up, 10, axis=0))
    assert np.all(labels[:, 2] < 1.0)  # the rule's labels, not the learner's actions
    with pytest.raises(ValueError, match="dagger_rounds"):
        behaviour_clone(model, venv, facts, n_steps=5, progress=False, dagger_rounds=-1)
    for bad in (0.5, float("nan")):
        with pytest.raises(ValueError, match="commit_weight"):
            behaviour_clone(model, venv, facts, n_steps=5, progress=False, commit_weight=bad)


@pytest.mark.parametrize(("weight", "expected"), [(1.0, 0.1), (9.0, 0.5)])
def test_the_commit_weight_pulls_the_fit_towards_the_rules_commits(
    weight: float, expected: float
) -> None:
    """One state labelled 0 nine times (holds) and 1 once (a commit): the
    least-squares mean is the weighted mean of the labels."""
    import torch as th
    from stable_baselines3 import PPO

    from agents.training.behaviour_cloning import _fit

    model = PPO("MlpPolicy", "Pendulum-v1", seed=0, device="cpu")
    x = th.zeros((10, 3))
    y = th.zeros((10, 1))
    y[9] = 1.0
    commits = th.zeros(10)
    commits[9] = 1.0
    w = th.where(commits == 1, weight, 1.0)
    opt = th.optim.Adam(model.policy.parameters(), lr=1e-2)
    gen = th.Generator().manual_seed(0)
    _fit(model.policy, opt, gen, x, y, th.zeros(10), w, 200, 10, True)
    with th.no_grad():
        mean = model.policy.get_distribution(x[:1]).distribution.mean.item()
    assert mean == pytest.approx(expected, abs=0.02)


def test_a_commit_head_fits_each_branch_on_its_own_samples(tmp_path: Path) -> None:
    """One state, labelled hold (command 0) eight times and descend (command 1)
    twice: fitted by branch, the hold head gives 0, the descent head 1 and the
    gate the descents' share, 0.2 (a least-squares fit of the blend alone would
    leave the two heads anywhere that averages to 0.2)."""
    import torch as th
    from stable_baselines3 import PPO

    from agents.policies.commit_head import CommitHead, CommitHeadPolicy, commit_parts
    from agents.training.behaviour_cloning import _fit

    x = th.zeros((10, 3))
    y = th.zeros((10, 1))
    y[8:] = 1.0
    branch = y[:, 0].clone()
    model = PPO(CommitHeadPolicy, "Pendulum-v1", seed=0, device="cpu")
    assert isinstance(model.policy.action_net, CommitHead)
    opt = th.optim.Adam(model.policy.parameters(), lr=1e-2)
    gen = th.Generator().manual_seed(0)
    _fit(model.policy, opt, gen, x, y, th.zeros(10), th.ones(10), 300, 10, True, branch)
    with th.no_grad():
        hold, descend, logit = commit_parts(model.policy, x[:1])  # type: ignore[misc]
        mean = model.policy.get_distribution(x[:1]).distribution.mean
    assert float(hold[0, 0]) == pytest.approx(0.0, abs=0.02)
    assert float(descend[0, 0]) == pytest.approx(1.0, abs=0.02)
    assert float(th.sigmoid(logit[0])) == pytest.approx(0.2, abs=0.02)
    assert float(mean[0, 0]) == pytest.approx(0.2, abs=0.03)
    # SB3 saves and loads it as an ordinary policy
    model.save(tmp_path / "gated.zip")
    again = PPO.load(tmp_path / "gated.zip", device="cpu")
    assert isinstance(again.policy.action_net, CommitHead)
    with th.no_grad():
        assert float(again.policy.get_distribution(x[:1]).distribution.mean[0, 0]) == (
            pytest.approx(float(mean[0, 0]), abs=1e-6)
        )
    assert commit_parts(PPO("MlpPolicy", "Pendulum-v1", device="cpu").policy, x) is None
    # a commit bias shifts the logit the gate reads: σ(logit − 2) instead of σ(logit)
    assert again.policy.action_net.commit_bias == 0.0  # not saved: a loaded model has none
    again.policy.action_net.commit_bias = 2.0
    with th.no_grad():
        biased = float(again.policy.get_distribution(x[:1]).distribution.mean[0, 0])
        h, d, lg = commit_parts(again.policy, x[:1])  # type: ignore[misc]
    want = float(h[0, 0] + th.sigmoid(lg[0] - 2.0) * (d[0, 0] - h[0, 0]))
    assert biased == pytest.approx(want, abs=1e-6) and biased < 0.05


def test_sb3_policy_commit_bias_needs_a_commit_head() -> None:
    import gymnasium as gym

    from agents.policies.registry import make_policy

    env = gym.make("ShipLanding/Landing-v1")
    policy = make_policy("e2e_bc_landing_v1", env)
    policy.set_commit_bias(0.0)  # type: ignore[attr-defined]
    for bad in (1.0, float("nan"), "1", True):
        with pytest.raises(ValueError, match="commit_bias"):
            policy.set_commit_bias(bad)  # type: ignore[attr-defined]
    env.close()


def test_train_agent_refuses_a_commit_head_outside_end_to_end_ppo(tiny_e2e_args: Any) -> None:
    from scripts.train_agent import main

    with pytest.raises(ValueError, match="commit_head"):
        main(tiny_e2e_args(commit_head=True, algo="sac"))


def test_train_agent_starts_training_episodes_near_the_pad_but_not_the_curves(
    tiny_e2e_args: Any,
) -> None:
    from scripts.train_agent import make_env

    args = tiny_e2e_args(
        features="obs", curriculum_approach_scale=0.0, curriculum_ramp_steps=1000, n_envs=1
    )
    train_env = make_env(args, 0, 3)()
    _, info = train_env.reset(seed=3)
    assert info["start_scale"] == 0.0
    assert _start_truth(train_env)[0][2] == pytest.approx(3.0, abs=1e-6)
    curve_env = make_env(args, 0, 3, full_episodes=True)()
    _, info = curve_env.reset(seed=3)
    assert "start_scale" not in info and _start_truth(curve_env)[0][2] > 7.0


def test_the_learning_curve_records_the_curriculums_scale(tiny_e2e_args: Any) -> None:
    import json

    from scripts.train_agent import main

    args = tiny_e2e_args(
        features="obs",
        n_envs=1,
        timesteps=64,
        curve_episodes=1,
        curve_freq=64,
        curriculum_approach_scale=0.0,
        curriculum_ramp_steps=64,
    )
    out = main(args)
    rows = [json.loads(line) for line in (out / "curve.jsonl").read_text().splitlines()]
    assert [r["agent_steps"] for r in rows] == [0, 64]
    assert rows[0]["curriculum_scale"] == 0.0
    # a 4-s episode is 20 decisions: the scale set at the last reset of the run
    assert 0.0 < rows[-1]["curriculum_scale"] < 1.0
    meta = json.loads((out / "train.json").read_text())
    assert meta["curriculum"]["approach_scale"] == 0.0 and meta["curriculum"]["gate"] == 0.0


def test_target_kl_reaches_ppo_and_a_bad_one_is_refused(tiny_e2e_args: Any) -> None:
    from stable_baselines3 import PPO

    from scripts.train_agent import main

    out = main(tiny_e2e_args(features="obs", n_envs=1, timesteps=32, target_kl=0.02))
    assert PPO.load(out / "model.zip", device="cpu").target_kl == 0.02
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match=r"target_kl"):
            main(tiny_e2e_args(features="obs", n_envs=1, timesteps=32, target_kl=bad))


def test_init_from_goes_on_training_the_saved_model(tiny_e2e_args: Any, tmp_path: Any) -> None:
    import json
    import shutil

    import torch
    from stable_baselines3 import PPO

    from agents.evaluation.provenance import file_sha256
    from scripts.train_agent import main

    first = main(tiny_e2e_args(features="obs", n_envs=1, timesteps=32))
    saved = PPO.load(first / "model.zip", device="cpu")
    with torch.no_grad():  # a mark no new model has
        saved.policy.log_std.fill_(-1.234)
    (tmp_path / "marked").mkdir()
    saved.save(tmp_path / "marked" / "model.zip")
    shutil.copy(first / "vecnormalize.pkl", tmp_path / "marked" / "vecnormalize.pkl")
    args = tiny_e2e_args(
        features="obs",
        n_envs=1,
        timesteps=32,
        init_from=str(tmp_path / "marked" / "model.zip"),
        ent_coef=0.005,
        learning_rate=0.0,  # so the weights after training are the loaded ones
        curve_episodes=1,
        curve_freq=32,
        out=str(tmp_path / "second"),
    )
    second = main(args)
    model = PPO.load(second / "model.zip", device="cpu")
    assert model.num_timesteps == saved.num_timesteps + 32  # the count carries on
    assert model.ent_coef == 0.005  # this run's hyperparameters
    for name, value in saved.policy.state_dict().items():
        torch.testing.assert_close(model.policy.state_dict()[name], value, rtol=0, atol=0)
    rows = [json.loads(line) for line in (second / "curve.jsonl").read_text().splitlines()]
    assert [r["agent_steps"] for r in rows] == [32, 64]
    meta = json.loads((second / "train.json").read_text())
    assert meta["init_from"]["model_sha256"] == file_sha256(tmp_path / "marked" / "model.zip")
    assert meta["init_from"]["vecnormalize_sha256"] == file_sha256(first / "vecnormalize.pkl")
    with pytest.raises(FileNotFoundError, match="init_from"):
        main(tiny_e2e_args(features="obs", init_from=str(tmp_path / "missing.zip")))
    (tmp_path / "alone").mkdir()
    shutil.copy(first / "model.zip", tmp_path / "alone" / "m.zip")
    with pytest.raises(FileNotFoundError, match="VecNormalize"):
        main(tiny_e2e_args(features="obs", init_from=str(tmp_path / "alone" / "m.zip")))
    with pytest.raises(ValueError, match="init_from, bc_steps"):
        main(tiny_e2e_args(features="obs", init_from=str(first / "model.zip"), bc_steps=10))


def test_init_from_takes_a_checkpoint_with_its_statistics_and_keeps_the_curve_grid(
    tiny_e2e_args: Any, tmp_path: Any
) -> None:
    import json

    from stable_baselines3 import PPO

    from scripts.train_agent import main

    first = main(tiny_e2e_args(features="obs", n_envs=1, timesteps=64, checkpoint_freq=32))
    ckpt = first / "checkpoints" / "model_32_steps.zip"
    assert (first / "checkpoints" / "model_vecnormalize_32_steps.pkl").is_file()
    out = str(tmp_path / "resumed")
    second = main(
        tiny_e2e_args(features="obs", n_envs=1, timesteps=32, init_from=str(ckpt), out=out)
    )
    assert PPO.load(second / "model.zip", device="cpu").num_timesteps == 64
    # a curve that goes on from a count off its grid (32, every 64) keeps the grid
    third = main(
        tiny_e2e_args(
            features="obs", n_envs=1, timesteps=64, init_from=str(ckpt), curve_episodes=1,
            curve_freq=64, out=str(tmp_path / "grid"),
        )
    )  # fmt: skip
    rows = (third / "curve.jsonl").read_text().splitlines()
    assert [json.loads(r)["agent_steps"] for r in rows] == [32, 64, 96]


def test_init_from_carries_a_still_air_agent_over_to_the_wind_block(
    tiny_e2e_args: Any, tmp_path: Any
) -> None:
    import json
    import pickle

    import torch
    from stable_baselines3 import PPO

    from scripts.train_agent import main

    first = main(tiny_e2e_args(features="obs_row_margins", n_envs=1, timesteps=32))
    windy = main(
        tiny_e2e_args(
            env_id="ShipLanding/LandingIrregular-v1",
            features="obs_row_margins",
            n_envs=1,
            timesteps=32,
            learning_rate=0.0,  # the saved weights stay the widened ones
            init_from=str(first / "model.zip"),
            out=str(tmp_path / "windy"),
        )
    )
    env = gym.make("ShipLanding/LandingIrregular-v1")
    block = env.unwrapped.layout.wind_over_deck  # inside the raw part, before the margins
    env.close()
    meta = json.loads((windy / "train.json").read_text())
    assert meta["init_from"]["widened_inputs"] == [block.start, block.stop]
    old = PPO.load(first / "model.zip", device="cpu").policy
    new = PPO.load(windy / "model.zip", device="cpu").policy
    n_old = old.observation_space.shape[0]
    assert new.observation_space.shape[0] == n_old + 3
    x = torch.randn(16, n_old + 3)  # any normalised observation
    keep = torch.cat([x[:, : block.start], x[:, block.stop :]], dim=1)
    with torch.no_grad():  # the new entries have no effect yet: same actions and values
        torch.testing.assert_close(
            new.get_distribution(x).distribution.mean, old.get_distribution(keep).distribution.mean
        )
        torch.testing.assert_close(new.predict_values(x), old.predict_values(keep))
    with open(first / "vecnormalize.pkl", "rb") as f:
        rms_old = pickle.load(f).obs_rms
    with open(windy / "init_widened" / "model_vecnormalize.pkl", "rb") as f:
        rms_new = pickle.load(f).obs_rms
    kept = np.r_[0 : block.start, block.stop : n_old + 3]
    np.testing.assert_array_equal(rms_new.mean[kept], rms_old.mean)
    assert rms_new.mean[block.start] > 1.0  # the anemometer's speed (m/s), from the resets
    assert np.all(rms_new.var[block] > 0)


def test_only_the_wind_block_can_be_added_to_a_saved_agent() -> None:
    from agents.training.transfer import inserted_block
    from ship_landing_env.obs import ObservationLayout

    windy = ObservationLayout(horizon=10, wind=True)
    assert inserted_block(windy.size - 3, windy.size, windy) == windy.wind_over_deck
    assert inserted_block(windy.size, windy.size, windy) is None
    with pytest.raises(ValueError, match=r"init_from: .*3 more entries"):
        inserted_block(windy.size - 4, windy.size, windy)
    still = ObservationLayout(horizon=10)
    with pytest.raises(ValueError, match=r"init_from"):
        inserted_block(still.size - 3, still.size, still)
