"""scripts/train_agent.py and the rl-zoo3 hyperparameters, at tiny budgets."""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import ship_landing_env  # noqa: F401
from agents.envinfo import env_facts
from agents.features.decisions import feature_observation
from agents.policies.registry import SB3Policy, make_policy
from scripts._cli import parse
from scripts.train_agent import Args, _argv_of, main

ROOT = Path(__file__).resolve().parents[2]
TINY = {"episode_seconds": 20.0}


@pytest.mark.slow
def test_tiny_training_saves_and_reloads_with_normalisation(tmp_path: Path) -> None:
    args = Args(
        timesteps=256, n_envs=2, n_steps=64, batch_size=32, n_epochs=1, eval_freq=128,
        eval_episodes=1, checkpoint_freq=128, env_kwargs=TINY, out=str(tmp_path),
        progress=False, seed=3, bc_steps=20, bc_epochs=2, bc_commit_prob=0.5,
    )  # fmt: skip
    out = main(args)
    names = ("model.zip", "vecnormalize.pkl", "train.json", "best/best_model.zip")
    for name in (*names, "bc_model.zip", "bc_model_vecnormalize.pkl"):
        assert (out / name).is_file(), name
    assert list((out / "checkpoints").glob("model_vecnormalize_*_steps.pkl"))
    assert list((out / "tb").iterdir())
    meta = json.loads((out / "train.json").read_text())
    assert meta["seed"] == 3 and meta["wrapper"] == "timing_decisions"
    assert meta["behaviour_cloning"]["bc_samples"] == 40
    assert meta["command"].startswith("python -m scripts.train_agent ")
    assert parse(Args, shlex.split(meta["command"])[3:]) == args  # the command reproduces args

    env = gym.make("ShipLanding/Timing-v0", **TINY)
    policy = make_policy(str(out / "model.zip"), env)
    assert isinstance(policy, SB3Policy) and policy.vecnorm is not None
    assert policy.vecnorm.obs_rms.count > 100  # statistics were learned and saved
    obs, _ = env.reset(seed=0)
    x = policy.vecnorm.normalize_obs(feature_observation(obs, env_facts(env), "touchdown")[None])
    want, _ = policy.model.predict(x, deterministic=True)
    got, _ = policy.predict(obs, episode_start=np.array([True]))
    assert int(got) == int(want[0])
    env.close()


def test_parse_args_round_trip() -> None:
    args = parse(Args, ["--env-id", "ShipLanding/Landing-v0", "--timesteps", "10",
                       "--env-kwargs", '{"episode_seconds": 5}', "--net-arch", "32", "32",
                       "--no-tensorboard"])  # fmt: skip
    assert args.env_id == "ShipLanding/Landing-v0" and args.timesteps == 10
    assert args.env_kwargs == {"episode_seconds": 5} and args.net_arch == (32, 32)
    assert args.tensorboard is False
    assert parse(Args, _argv_of(args)) == args
    with pytest.raises(SystemExit):
        parse(Args, ["--env-kwargs", "[5]"])  # not a JSON object
    with pytest.raises(ValueError, match="algo"):
        main(Args(algo="dqn", out="/nonexistent/never"))
    with pytest.raises(ValueError, match="critic_warmup_steps"):
        main(Args(algo="sac", critic_warmup_steps=10, out="/nonexistent/never"))
    with pytest.raises(ValueError, match="critic_warmup_steps"):
        main(Args(critic_warmup_steps=-1, out="/nonexistent/never"))
    with pytest.raises(ValueError, match="bc_commit_weight"):
        main(Args(bc_commit_weight=0.5, out="/nonexistent/never"))
    assert not Path("/nonexistent/never").exists()  # refused before anything is written


@pytest.mark.slow
def test_rl_zoo3_trains_with_the_repo_hyperparameters(tmp_path: Path) -> None:
    """The README's rl-zoo3 command at a tiny budget; its run folder then loads
    and evaluates as it is (rl-zoo3's config.yml, args.yml, vecnormalize.pkl)."""
    import pickle

    from agents.cli import main as cli_main
    from agents.features.decisions import TimingDecisions

    cmd = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "ShipLanding/Timing-v0",
        "--gym-packages", "ship_landing_env", "-conf", str(ROOT / "scripts/hyperparams/ppo.yml"),
        "-n", "256", "--seed", "0", "-f", str(tmp_path), "--eval-freq", "-1",
        "--vec-env", "dummy", "--env-kwargs", "episode_seconds:20.0", "-params", "n_steps:64",
    ]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run(cmd, check=True, cwd=tmp_path, env=env, capture_output=True, timeout=300)
    run_dir = tmp_path / "ppo/ShipLanding-Timing-v0_1"
    zipped = run_dir / "ShipLanding-Timing-v0.zip"
    assert zipped.stat().st_size > 0
    assert (run_dir / "ShipLanding-Timing-v0/vecnormalize.pkl").is_file()
    assert not list(run_dir.rglob("*.json"))  # no sidecar: rl-zoo3's own files only

    # the run folder loads as the agent rl-zoo3 trained: its wrapper, its statistics
    raw = gym.make("ShipLanding/Timing-v0", **TINY)
    policy = make_policy(str(run_dir), raw)
    assert isinstance(policy, SB3Policy) and policy.path == zipped
    assert policy.decisions and policy.features == "touchdown_margins"
    assert policy.meta["env_id"] == "ShipLanding/Timing-v0" and policy.meta["source"] == "rl-zoo3"
    with open(run_dir / "ShipLanding-Timing-v0/vecnormalize.pkl", "rb") as fh:
        vecnorm = pickle.load(fh)
    wrapped = TimingDecisions(
        gym.make("ShipLanding/Timing-v0", **TINY), decision_interval_s=0.5, features="touchdown"
    )
    for seed in range(3):
        x, _ = wrapped.reset(seed=seed)
        want, _ = policy.model.predict(vecnorm.normalize_obs(x[None]), deterministic=True)
        obs, _ = raw.reset(seed=seed)
        got, _ = policy.predict(obs, episode_start=np.array([True]))
        assert int(got) == int(want[0])
    raw.close()
    wrapped.close()

    # ... and `ship-landing evaluate` takes the folder or its .zip
    for target in (run_dir, zipped):
        out = tmp_path / f"{target.name}.json"
        argv = ["evaluate", "--policy", str(target), "--env", "ShipLanding/Timing-v0"]
        argv += ["--episodes", "2", "--workers", "1"]
        assert cli_main([*argv, "--episode-seconds", "20", "--quiet", "--json", str(out)]) == 0
        doc = json.loads(out.read_text())
        (entry,) = doc["results"]
        assert doc["complete"] and entry["episodes"] == 2
        assert entry["policy"] == str(target) and entry["env"] == "ShipLanding/Timing-v0"


_ZOO_ONLY = ("env_wrapper", "normalize", "n_envs", "n_timesteps", "env_kwargs", "policy")


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_every_rl_zoo3_entry_builds_its_env_and_its_agent(algo: str) -> None:
    """Each entry of the repo's rl-zoo3 YAML: its env id and wrappers build, and its
    hyperparameters are ones the SB3 algorithm takes (a typo raises here)."""
    import stable_baselines3
    import yaml
    from rl_zoo3.utils import get_wrapper_class
    from stable_baselines3.common.vec_env import DummyVecEnv

    entries = yaml.safe_load((ROOT / f"scripts/hyperparams/{algo}.yml").read_text())
    want = {"ShipLanding/Landing-v1", "ShipLanding/LandingIrregular-v1"}
    want |= {"ShipLanding/Landing-v2", "ShipLanding/LandingIrregular-v2"}
    if algo == "ppo":
        want |= {"ShipLanding/Timing-v0", "ShipLanding/Timing-v1", "ShipLanding/TimingIrregular-v1"}
    assert want <= set(entries)
    cls = getattr(stable_baselines3, algo.upper())
    for env_id, entry in entries.items():
        wrap = get_wrapper_class(entry)
        kwargs = {**entry.get("env_kwargs", {}), "episode_seconds": 5.0}
        raw = gym.make(env_id, **kwargs)
        one = wrap(raw) if wrap else raw
        env = DummyVecEnv([lambda one=one: one])
        params = {k: v for k, v in entry.items() if k not in _ZOO_ONLY}
        if "policy_kwargs" in params:
            params["policy_kwargs"] = eval(
                params["policy_kwargs"], {"__builtins__": {}, "dict": dict}
            )
        model = cls(entry["policy"], env, device="cpu", **params)
        obs = env.reset()
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(action[0]), env_id
        env.close()


def test_init_from_a_file_not_shipped_warns_before_unpickling(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``--init-from`` unpickles the zip and its statistics: a copy outside the
    package's assets gets the one-line warning first; the shipped file does not."""
    import shutil
    import warnings

    from agents.policies.trust import TRUST_ENV, WARNED_ENV, UntrustedFileWarning, load_pickle

    monkeypatch.delenv(TRUST_ENV, raising=False)
    monkeypatch.delenv(WARNED_ENV, raising=False)
    from assets import asset_path
    from scripts._train_model import init_files

    shipped = asset_path("policies", "e2e_bc_landing_v1.zip")
    stats = asset_path("policies", "e2e_bc_landing_v1_vecnormalize.pkl")

    class Raw:
        observation_space = load_pickle(stats).observation_space

    def never() -> None:
        raise AssertionError("the shapes match: no probe env is needed")

    for src, stats_src, warned in ((shipped, stats, False), (tmp_path / "m.zip", None, True)):
        if warned:
            shutil.copy(shipped, src)
            shutil.copy(stats, tmp_path / "m_vecnormalize.pkl")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            zip_path, stats_path, block = init_files(
                Args(init_from=str(src)), Raw(), tmp_path, never
            )
        got = [w for w in caught if issubclass(w.category, UntrustedFileWarning)]
        assert (zip_path, block) == (Path(src), None)
        assert stats_path == (stats_src or tmp_path / "m_vecnormalize.pkl")
        assert len(got) == (1 if warned else 0), [str(w.message) for w in caught]
        if warned:
            assert str(got[0].message).startswith(f"loading {Path(src).resolve()} and ")


def test_init_from_a_damaged_statistics_file_is_one_line_naming_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import shutil

    from agents.policies.trust import TRUST_ENV
    from assets import asset_path
    from scripts._train_model import init_files

    monkeypatch.setenv(TRUST_ENV, "1")  # the warning is the test above's

    shutil.copy(asset_path("policies", "e2e_bc_landing_v1.zip"), tmp_path / "m.zip")
    (tmp_path / "m_vecnormalize.pkl").write_bytes(b"not a pickle")
    with pytest.raises(ValueError, match=r"m_vecnormalize.pkl is not readable VecNormalize"):
        init_files(Args(init_from=str(tmp_path / "m.zip")), object(), tmp_path, lambda: None)


@pytest.mark.slow
def test_subprocess_envs_train_the_same_agent(tmp_path: Path) -> None:
    """``--vec-env subproc`` trains the agent ``dummy`` trains from the same seed, bit for
    bit: SB3's SubprocVecEnv hands float64 rewards to VecNormalize where DummyVecEnv hands
    float32 ones, so ``_vec_env`` casts them (before, the two digests differed)."""
    from scripts.studies.train_speed import policy_digest

    digests = {}
    for backend in ("dummy", "subproc"):
        args = Args(
            env_id="ShipLanding/Landing-v2", wrapper="vertical", timesteps=128, n_envs=2,
            n_steps=64, batch_size=32, n_epochs=1, eval_freq=0, curve_episodes=0,
            checkpoint_freq=0, env_kwargs=TINY, out=str(tmp_path / backend), progress=False,
            tensorboard=False, seed=4, vec_env=backend,
        )  # fmt: skip
        digests[backend] = policy_digest(main(args) / "model.zip")
    assert digests["dummy"] == digests["subproc"]


def test_float32_rewards_casts_only_the_rewards() -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.training.vec_rewards import Float32Rewards

    class Float64Rewards(DummyVecEnv):  # what SubprocVecEnv's step_wait returns
        def step_wait(self):  # type: ignore[no-untyped-def]
            obs, rew, done, info = super().step_wait()
            return obs, rew.astype(np.float64) + 0.1, done, info

    venv = Float32Rewards(Float64Rewards([lambda: gym.make("CartPole-v1")]))
    venv.seed(0)
    obs = venv.reset()
    obs2, rew, done, _ = venv.step(np.array([1]))
    assert rew.dtype == np.float32 and rew[0] == np.float32(1.1)
    assert obs.shape == obs2.shape == (1, 4) and done.dtype == bool
