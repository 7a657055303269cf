"""Saved SB3 agents: the train.json sidecar, rl-zoo3 run folders, and their errors."""

from __future__ import annotations

import json
import shutil
from importlib import resources
from pathlib import Path

import gymnasium as gym
import pytest

import ship_landing_env  # noqa: F401
from agents.policies.registry import SB3Policy, make_policy, resolve_policy_path
from agents.policies.sb3 import policy_metadata, saved_agent_zip

SHIPPED = Path(str(resources.files("assets.policies")))

# What rl-zoo3 2.x writes: yaml.dump of an OrderedDict
CONFIG = """!!python/object/apply:collections.OrderedDict
- - - batch_size
    - 64
  - - env_wrapper
    - {wrapper}
  - - normalize
    - dict(norm_obs=True, norm_reward=True, gamma=0.999)
  - - policy_kwargs
    - dict(net_arch=[64, 64])
"""
ARGS = """!!python/object/apply:collections.OrderedDict
- - - algo
    - ppo
  - - env
    - ShipLanding/Timing-v0
  - - env_kwargs
    - episode_seconds: 20.0
  - - seed
    - 3
"""
TIMING = "agents.features.decisions.TimingDecisions"
TOUCHDOWN = f"[{{{TIMING}: {{decision_interval_s: 0.5, features: touchdown}}}}]"


def _zoo_run(root: Path, wrapper: str = TOUCHDOWN, model: bool = True) -> Path:
    """An rl-zoo3 run folder around the shipped ppo_timing agent (trained through
    TimingDecisions(features="touchdown"), as the repo's ppo.yml names it)."""
    run = root / "ppo" / "ShipLanding-Timing-v0_1"
    params = run / "ShipLanding-Timing-v0"
    params.mkdir(parents=True)
    (params / "config.yml").write_text(CONFIG.format(wrapper=wrapper))
    (params / "args.yml").write_text(ARGS)
    shutil.copy(SHIPPED / "ppo_timing_vecnormalize.pkl", params / "vecnormalize.pkl")
    if model:
        shutil.copy(SHIPPED / "ppo_timing.zip", run / "ShipLanding-Timing-v0.zip")
    return run


def test_rl_zoo3_metadata_maps_onto_the_sidecar_keys(tmp_path: Path) -> None:
    run = _zoo_run(tmp_path)
    meta = policy_metadata(run / "ShipLanding-Timing-v0.zip")
    assert meta["source"] == "rl-zoo3" and meta["algo"] == "ppo" and meta["seed"] == 3
    assert meta["env_id"] == "ShipLanding/Timing-v0"
    assert meta["env_kwargs"] == {"episode_seconds": 20.0}
    assert meta["wrapper"] == "timing_decisions" and meta["features"] == "touchdown"
    assert meta["decision_interval_s"] == 0.5


def test_unset_wrapper_arguments_take_the_wrappers_defaults(tmp_path: Path) -> None:
    run = _zoo_run(tmp_path, wrapper="agents.features.decisions.LandingDecisions")
    meta = policy_metadata(run / "ShipLanding-Timing-v0.zip")
    assert meta["wrapper"] == "landing_decisions"
    assert meta["features"] == "obs_row_margins" and meta["decision_interval_s"] == 0.5


def test_an_rl_zoo3_run_folder_loads_and_acts(tmp_path: Path) -> None:
    run = _zoo_run(tmp_path)
    assert resolve_policy_path(str(run)) == run / "ShipLanding-Timing-v0.zip"
    env = gym.make("ShipLanding/Timing-v0", episode_seconds=5.0)
    policy = make_policy(str(run), env)
    assert isinstance(policy, SB3Policy) and policy.vecnorm is not None
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert env.action_space.contains(int(action))
    env.close()


def test_training_curricula_in_the_wrapper_list_are_skipped_on_replay(tmp_path: Path) -> None:
    curricula = (
        "{agents.training.curriculum.SeaCurriculum: {start_scale: 0.3, ramp_steps: 10}}, "
        "{agents.training.curriculum.StartCurriculum: {start_scale: 0.0, ramp_steps: 10}}"
    )
    run = _zoo_run(tmp_path, wrapper=f"[{{{TIMING}: {{features: touchdown}}}}, {curricula}]")
    meta = policy_metadata(run / "ShipLanding-Timing-v0.zip")
    assert meta["wrapper"] == "timing_decisions" and meta["features"] == "touchdown"
    only = _zoo_run(tmp_path / "only", wrapper=f"[{curricula}]")
    assert policy_metadata(only / "ShipLanding-Timing-v0.zip")["wrapper"] == "none"


@pytest.mark.parametrize(
    ("wrapper", "message"),
    [
        ("rl_zoo3.wrappers.TimeFeatureWrapper", "'rl_zoo3.wrappers.TimeFeatureWrapper' cannot be"),
        (f"[{TIMING}, rl_zoo3.wrappers.TimeFeatureWrapper]", "lists 2 wrappers"),
        (f"[{{{TIMING}: {{horizon: 3}}}}]", "no argument horizon"),
    ],
)
def test_wrappers_that_cannot_be_replayed_are_refused(
    wrapper: str, message: str, tmp_path: Path
) -> None:
    run = _zoo_run(tmp_path, wrapper=wrapper)
    with pytest.raises(ValueError, match=message) as err:
        policy_metadata(run / "ShipLanding-Timing-v0.zip")
    assert "agents.features.decisions.TimingDecisions" in str(err.value)  # the allowed ones


def test_rl_zoo3_yaml_is_read_without_running_code(tmp_path: Path) -> None:
    run = _zoo_run(tmp_path)
    marker = tmp_path / "ran"
    evil = f'!!python/object/apply:os.system ["touch {marker}"]\n'
    (run / "ShipLanding-Timing-v0" / "config.yml").write_text(evil)
    with pytest.raises(ValueError, match="cannot read rl-zoo3's"):
        policy_metadata(run / "ShipLanding-Timing-v0.zip")
    assert not marker.exists()


def test_folders_without_a_model_are_refused(tmp_path: Path) -> None:
    run = _zoo_run(tmp_path, model=False)
    with pytest.raises(FileNotFoundError, match="no SB3 model in folder"):
        resolve_policy_path(str(run))
    (tmp_path / "mine").mkdir()
    shutil.copy(SHIPPED / "ppo_timing.zip", tmp_path / "mine" / "model.zip")
    assert saved_agent_zip(tmp_path / "mine") == tmp_path / "mine" / "model.zip"


def test_the_documented_minimal_sidecar_is_enough(tmp_path: Path) -> None:
    """SB3Policy's docstring example: a hand-written train.json beside a zip."""
    folder = tmp_path / "agent"
    folder.mkdir()
    shutil.copy(SHIPPED / "ppo_timing.zip", folder / "model.zip")
    shutil.copy(SHIPPED / "ppo_timing_vecnormalize.pkl", folder / "vecnormalize.pkl")
    sidecar = {
        "algo": "ppo",
        "env_id": "ShipLanding/Timing-v0",
        "wrapper": "timing_decisions",
        "decision_interval_s": 0.5,
        "features": "touchdown",
    }
    (folder / "train.json").write_text(json.dumps(sidecar))
    env = gym.make("ShipLanding/Timing-v0", episode_seconds=5.0)
    policy = make_policy(str(folder), env)
    shipped = make_policy("ppo_timing", env)
    obs, _ = env.reset(seed=4)
    assert int(policy.predict(obs)[0]) == int(shipped.predict(obs)[0])
    env.close()
    (folder / "train.json").write_text(json.dumps({**sidecar, "algo": "dqnn"}))
    with pytest.raises(ValueError, match="unknown algo 'dqnn'; allowed: a2c, ddpg, dqn"):
        make_policy(str(folder), gym.make("ShipLanding/Timing-v0", episode_seconds=5.0))
