"""Train RLlib PPO on a ship-landing environment, with the success rate logged.

The path for training on a Ray cluster (``docs/rllib.md`` is the guide; the SB3
recipes are ``scripts/train_agent.py``). RLlib's new API stack: one
``PPOConfig().environment(...).env_runners(...).training(...)``, EnvRunners that
make the env by its ``ship_landing_env:`` id (so that a worker imports the package
and registers its ids itself) and an ``on_episode_end`` callback that logs
``info["is_success"]``, which RLlib does not read (both in
:mod:`agents.training.rllib_support`, importable on every node).

Examples (from the repository root; ``--help`` lists every flag)::

    python -m scripts.train_rllib --timesteps 20000
    python -m scripts.train_rllib --address auto --num-env-runners 8 --timesteps 500000

Without ``--address`` a private Ray instance of ``--num-cpus`` CPUs is started and
stopped; ``--address auto`` (the cluster of ``ray start --head`` on this machine)
or ``HOST:PORT`` joins a running cluster and leaves it running.

Prints one line per iteration (iteration, env steps, episodes, mean return,
success rate). Outputs in ``out``: ``checkpoint/`` (``Algorithm.from_checkpoint``
restores it), ``checkpoints/iter_N/`` every ``--checkpoint-every`` iterations, and
``metrics.json`` (the command, the config and every iteration's numbers).
"""

from __future__ import annotations

import json
import logging
import os
import shlex
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import tyro

from scripts._cli import argv_of as _argv_of
from scripts.train_agent import JsonObject

__all__ = ["Args", "build_config", "main"]


@dataclass
class Args:
    """Train RLlib PPO (new API stack) on a ship-landing environment and log its success rate.

    The EnvRunners make the env by its ship_landing_env: id, so any node with the package
    installed can run them. A decision wrapper (as in scripts/train_agent.py) makes one agent
    step a decision interval and adds rest features; --wrapper none trains on the raw 30 Hz
    env. Without --address a private local Ray instance is started; with --address auto or
    HOST:PORT the run joins the cluster of `ray start --head`.
    """

    env_id: str = "ShipLanding/Timing-v1"
    """Gymnasium id of the environment (the ship_landing_env: prefix is added)."""
    wrapper: str = "auto"
    """Wrapper: timing_decisions, landing_decisions, vertical, residual, none, auto (by env_id)."""
    decision_interval_s: float = 0.5
    """Simulated seconds per agent decision (wrappers only)."""
    features: str = "touchdown_margins"
    """Rest features the wrappers give (agents.features.decisions.FEATURE_SETS)."""
    decision_hz: float = 5.0
    """Agent decisions per simulated second (vertical, residual)."""
    stack: int = 4
    """Decisions in the pilot designs' frame stack (vertical, residual; 1: none)."""
    max_sink_mps: float = 1.0
    """Sink rate relative to the pad at action -1 (vertical)."""
    authority: float = 0.25
    """Residual's share of the command range (residual)."""
    window_leads: int = 0
    """Landing-window probabilities observed, touchdowns 0.5 s apart (vertical, residual; 0-16)."""
    episode_seconds: float | None = None
    """Simulated seconds per episode (None: the env's default)."""
    env_kwargs: JsonObject = field(default_factory=dict)
    """Extra gym.make keyword arguments, as one JSON object ('{"sea": "knox"}')."""
    timesteps: int = 100_000
    """Train until this many agent steps have been sampled (whole iterations)."""
    seed: int = 0
    """Seed of RLlib (network init, EnvRunners and their envs)."""
    num_env_runners: int = 1
    """Remote EnvRunner actors (one CPU each); 0 samples in this process."""
    num_envs_per_env_runner: int = 1
    """Envs stepped together by each EnvRunner."""
    train_batch_size: int = 512
    """Agent steps per training iteration."""
    minibatch_size: int = 64
    """SGD minibatch size."""
    num_epochs: int = 10
    """Passes over each training batch."""
    learning_rate: float = 3e-4
    """Optimizer step size."""
    gamma: float = 0.99
    """Discount factor (per agent step)."""
    ent_coef: float = 0.01
    """PPO entropy bonus."""
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layer sizes of the policy and value networks."""
    sample_timeout_s: float | None = None
    """Seconds to wait for the EnvRunners' samples each iteration (None: as long as it takes)."""
    address: str | None = None
    """Ray cluster to join: auto or HOST:PORT of its head node (None: a private local instance)."""
    num_cpus: int = 2
    """CPUs of the private local Ray instance (without --address)."""
    checkpoint_every: int = 10
    """Iterations between checkpoints under out/checkpoints (0: only the final one)."""
    out: str = "runs/rllib_ppo"
    """Output directory (checkpoint/, checkpoints/, metrics.json)."""


def build_config(args: Args) -> Any:
    """The ``PPOConfig`` of a run (the env registered under ``ENV_NAME`` first)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from agents.training.rllib_support import log_success_rate, qualified_env_id, register

    env_config: dict[str, Any] = {
        **args.env_kwargs,
        "env_id": qualified_env_id(args.env_id),
        "wrapper": args.wrapper,
        "decision_interval_s": args.decision_interval_s,
        "features": args.features,
    }
    if args.wrapper in ("vertical", "residual"):
        pilot: dict[str, Any] = {
            "decision_hz": args.decision_hz,
            "stack": args.stack,
            "window_leads": args.window_leads,
        }
        if args.wrapper == "vertical":
            pilot["max_sink_mps"] = args.max_sink_mps
        else:
            pilot["authority"] = args.authority
        env_config["pilot"] = pilot
    if args.episode_seconds is not None:
        env_config["episode_seconds"] = args.episode_seconds
    return (
        PPOConfig()
        .environment(register(), env_config=env_config)
        .framework("torch")
        .env_runners(
            num_env_runners=args.num_env_runners,
            num_envs_per_env_runner=args.num_envs_per_env_runner,
            num_cpus_per_env_runner=1,
            # RLlib's 60 s default drops an iteration's samples when the simulation
            # is slower than that (busy cores, long batches): wait for them instead.
            sample_timeout_s=args.sample_timeout_s,
        )
        .learners(num_learners=0)  # the learner runs in this (the driver's) process
        .training(
            train_batch_size_per_learner=args.train_batch_size,
            minibatch_size=args.minibatch_size,
            num_epochs=args.num_epochs,
            lr=args.learning_rate,
            gamma=args.gamma,
            entropy_coeff=args.ent_coef,
        )
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(args.net_arch)))
        .callbacks(on_episode_end=log_success_rate)
        .debugging(seed=args.seed)
    )


def _check(args: Args) -> None:
    from agents.training.rllib_support import qualified_env_id

    qualified_env_id(args.env_id)
    positive = {
        "timesteps": args.timesteps,
        "train_batch_size": args.train_batch_size,
        "minibatch_size": args.minibatch_size,
        "num_epochs": args.num_epochs,
        "num_envs_per_env_runner": args.num_envs_per_env_runner,
        "num_cpus": args.num_cpus,
    }
    for name, value in positive.items():
        if value < 1:
            raise ValueError(f"{name}: must be >= 1, got {value}")
    if args.num_env_runners < 0 or args.checkpoint_every < 0:
        raise ValueError("num_env_runners and checkpoint_every: must be >= 0")
    if args.sample_timeout_s is not None and not args.sample_timeout_s > 0:
        raise ValueError(f"sample_timeout_s: must be > 0 or None, got {args.sample_timeout_s}")
    if args.minibatch_size > args.train_batch_size:
        raise ValueError("minibatch_size: must be <= train_batch_size")


def _start_ray(args: Args) -> bool:
    """Start or join Ray unless this process already did; True if this call did."""
    import ray

    if ray.is_initialized():
        return False
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    quiet: dict[str, Any] = {"logging_level": logging.WARNING, "log_to_driver": False}
    if args.address:
        from agents.evaluation.backends import check_ray_address

        ray.init(address=check_ray_address(args.address), **quiet)
    else:
        ray.init(address="local", num_cpus=args.num_cpus, include_dashboard=False, **quiet)
    return True


def _line(s: dict[str, Any]) -> str:
    def fmt(value: float | None, spec: str) -> str:
        return "n/a" if value is None else format(value, spec)

    return (
        f"iter {s['iteration']:4d}  env steps {s['env_steps']:8d}  "
        f"episodes {s['episodes']:4d} ({s['episodes_lifetime']} total)  "
        f"return mean {fmt(s['episode_return_mean'], '8.2f')}  "
        f"success rate {fmt(s['success_rate'], '.3f')} "
        f"({fmt(s['success_rate_lifetime'], '.3f')} total)"
    )


def main(args: Args) -> Path:
    """Train, print one line per iteration, save ``checkpoint/`` and ``metrics.json``;
    return ``out``. A Ray started here is shut down at the end; one already running
    in this process (or a cluster joined with --address) is left running."""
    from agents.training.rllib_support import iteration_summary

    _check(args)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    started = _start_ray(args)
    algo = None
    try:
        algo = build_config(args).build_algo()
        history: list[dict[str, Any]] = []
        meta: dict[str, Any] = {
            "command": "python -m scripts.train_rllib " + shlex.join(_argv_of(args)),
            "args": asdict(args),
            "python": sys.version.split()[0],
        }
        steps, stalled = 0, 0
        while steps < args.timesteps:
            summary = iteration_summary(algo.train())
            history.append(summary)
            stalled = stalled + 1 if summary["env_steps"] <= steps else 0
            steps = summary["env_steps"]
            print(_line(summary), flush=True)
            if stalled >= 3:
                raise RuntimeError(
                    "no new samples in 3 iterations: the EnvRunners are failing or slower "
                    "than --sample-timeout-s"
                )
            if args.checkpoint_every and summary["iteration"] % args.checkpoint_every == 0:
                algo.save_to_path(out / "checkpoints" / f"iter_{summary['iteration']}")
        checkpoint = algo.save_to_path(out / "checkpoint")
        meta.update(
            {
                "checkpoint": str(checkpoint),
                "wall_time_s": round(time.time() - t0, 1),
                "final": history[-1] if history else None,
                "iterations": history,
            }
        )
        (out / "metrics.json").write_text(json.dumps(meta, indent=2) + "\n")
        print(f"checkpoint: {checkpoint}\nmetrics: {out / 'metrics.json'}", flush=True)
    finally:
        if algo is not None:
            algo.stop()
        if started:
            import ray

            ray.shutdown()
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
