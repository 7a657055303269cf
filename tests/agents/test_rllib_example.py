"""The RLlib example (scripts/train_rllib.py, docs/rllib.md) trains PPO for two tiny
iterations of the vertical-only pilot design on ``Landing-v2`` on a private 2-CPU Ray
instance started here, with one remote EnvRunner (so the env is made by its
ship_landing_env: id in another process, as on a cluster), and its on_episode_end
callback logs the success rate of every episode."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from agents.training.rllib_support import (
    NUM_EPISODES_JUDGED,
    NUM_EPISODES_WITHOUT_IS_SUCCESS,
    NUM_SUCCESSES,
    SUCCESS_RATE,
    iteration_summary,
    log_success_rate,
    make_env,
    qualified_env_id,
)
from scripts.train_rllib import Args, main

ENV = "ShipLanding/Timing-v1"
PILOT_ENV = "ShipLanding/Landing-v2"


class _Episode:
    def __init__(self, info: Any) -> None:
        self.info = info

    def get_infos(self, index: int) -> Any:
        assert index == -1
        return self.info


class _Logger:
    def __init__(self) -> None:
        self.logged: list[tuple[str, float, dict[str, Any]]] = []

    def log_value(self, key: str, value: float, **kwargs: Any) -> None:
        self.logged.append((key, value, kwargs))


def test_callback_logs_the_final_is_success() -> None:
    logger = _Logger()
    for info in ({"is_success": True}, {"is_success": False}, {"outcome": "timeout"}):
        log_success_rate(episode=_Episode(info), metrics_logger=logger, env_index=0)
    rates = [(v, kw) for k, v, kw in logger.logged if k == SUCCESS_RATE]
    assert [v for v, _ in rates] == [1.0, 0.0]
    assert all(kw == {"window": 100} for _, kw in rates)  # RLlib's default episode window
    counts = {k: sum(v for kk, v, _ in logger.logged if kk == k) for k, _, _ in logger.logged}
    assert counts[NUM_SUCCESSES] == 1 and counts[NUM_EPISODES_JUDGED] == 2
    assert counts[NUM_EPISODES_WITHOUT_IS_SUCCESS] == 1  # not counted as a failure


def test_env_ids_are_made_by_the_module_prefix() -> None:
    assert qualified_env_id(ENV) == "ship_landing_env:" + ENV
    assert qualified_env_id("ship_landing_env:" + ENV) == "ship_landing_env:" + ENV
    with pytest.raises(ValueError, match="another module"):
        qualified_env_id("gymnasium.envs:CartPole-v1")
    env = make_env({"env_id": ENV, "wrapper": "auto", "episode_seconds": 6.0})
    assert env.action_space.n == 2 and type(env).__name__ == "TimingDecisions"
    env.close()


@pytest.mark.slow
def test_ppo_trains_and_logs_the_success_rate(
    local_ray: Any, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    args = Args(
        env_id=PILOT_ENV,
        wrapper="vertical",
        stack=2,
        episode_seconds=6.0,
        timesteps=128,
        train_batch_size=64,
        minibatch_size=32,
        num_epochs=2,
        net_arch=(16, 16),
        num_env_runners=1,
        checkpoint_every=0,
        out=str(tmp_path / "run"),
    )
    out = main(args)
    assert local_ray.is_initialized()  # a Ray it did not start is left running

    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("iter ")]
    assert len(lines) == 2 and "success rate" in lines[-1]
    meta = json.loads((out / "metrics.json").read_text())
    assert meta["command"].startswith("python -m scripts.train_rllib ")
    iterations = meta["iterations"]
    assert [it["iteration"] for it in iterations] == [1, 2]
    assert iterations[-1]["env_steps"] >= 128
    for it in iterations:
        assert it["episodes"] > 0  # every tiny iteration ends episodes (30 decisions of 0.2 s)
        assert isinstance(it[SUCCESS_RATE], float) and 0.0 <= it[SUCCESS_RATE] <= 1.0
    final = meta["final"]
    # the callback saw every episode RLlib counted, and each had is_success
    assert final[NUM_EPISODES_JUDGED] == final["episodes_lifetime"] > 0
    assert final[NUM_EPISODES_WITHOUT_IS_SUCCESS] == 0
    assert 0 <= final[NUM_SUCCESSES] <= final[NUM_EPISODES_JUDGED]
    assert final["success_rate_lifetime"] == final[NUM_SUCCESSES] / final[NUM_EPISODES_JUDGED]

    # the checkpoint's policy loads and acts on the env's observation
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    checkpoint = Path(meta["checkpoint"])
    assert (checkpoint / "rllib_checkpoint.json").is_file()
    module_dir = checkpoint / "learner_group" / "learner" / "rl_module" / "default_policy"
    module = RLModule.from_checkpoint(module_dir)
    pilot = {"stack": 2}
    env = make_env(
        {"env_id": PILOT_ENV, "wrapper": "vertical", "pilot": pilot, "episode_seconds": 6.0}
    )
    assert type(env).__name__ == "VerticalOnly" and env.action_space.shape == (1,)
    obs, _ = env.reset(seed=0)
    out = module.forward_inference({"obs": torch.as_tensor(obs[None])})["action_dist_inputs"]
    assert tuple(out.shape) == (1, 2)  # the Gaussian's mean and log-std of the one action
    env.close()


def test_summary_of_a_result_before_any_episode() -> None:
    summary = iteration_summary({"training_iteration": 1, "env_runners": {}})
    assert summary[SUCCESS_RATE] is None and summary["success_rate_lifetime"] is None
    assert summary["env_steps"] == 0 and summary["episodes"] == 0
