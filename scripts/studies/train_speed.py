"""Decisions per second of a PPO recipe, and a fingerprint of what it learned.

Trains the vertical-only pilot recipe of ``docs/rl/pilot.md`` (``Landing-v2``,
``--wrapper vertical``, the recipe's hyperparameters) for ``--timesteps`` decisions in
this process, with one BLAS and one torch thread, and reports:

- ``decisions_per_s``: decisions over the wall time of ``scripts.train_agent.main``
  (env construction, the rollouts and the PPO updates; the interpreter's start-up
  and imports are not counted);
- ``policy_sha256``: a SHA-256 of the trained policy's parameters (every tensor of
  the saved ``policy.pth``, in name order). Two commits that give the same digest
  trained the same agent bit for bit, so a speed change that keeps it keeps the
  learning curve exactly;
- ``split_s``: where the wall time went: the env's own steps (``ShipLandingBase.step``),
  the wrapper around them (the vector env's ``step_wait`` less those steps), the
  policy's forward passes in the rollouts, PPO's updates, and the rest (building the
  envs and the model, the rollout buffer, saving). With ``--vec-env subproc`` the env
  steps run in the workers and are not split out. How much faster the recipe can get
  when only the env gets faster is ``wall / (wall - env)``.

Run: ``python -m scripts.studies.train_speed`` (about a minute on 2 cores; run it at two
commits to compare, on a quiet machine).
"""

from __future__ import annotations

import os

for _k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_k, "1")

import hashlib  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import zipfile  # noqa: E402
from collections.abc import Iterator  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import tyro  # noqa: E402

from agents.evaluation.provenance import provenance  # noqa: E402
from agents.jsontext import json_text, write_text_replacing  # noqa: E402
from predictors._validation import check_integer  # noqa: E402

RECIPE: tuple[str, ...] = (
    "--env-id", "ShipLanding/Landing-v2", "--wrapper", "vertical", "--max-sink-mps", "1.5",
    "--env-kwargs", json.dumps({"failure_penalty": 100.0, "rest_excess_scale": 4.0}),
    "--gamma", "0.9995", "--gae-lambda", "0.98",
    "--ent-coef", "0.0", "--eval-freq", "0", "--curve-episodes", "0", "--no-progress",
)  # fmt: skip
"""``scripts.train_agent`` flags of the timed recipe (``tlast`` in ``docs/rl/pilot.md``),
without the rollout length and minibatch (``--n-steps 1024 --batch-size 128``, from
:class:`Args`), the budget, seed and output folder."""


@dataclass
class Args:
    """Time a PPO recipe's training in decisions per second."""

    timesteps: int = 4096
    """Decisions (agent steps) to train for (a multiple of the recipe's n_steps, 1024)."""
    seed: int = 0
    """Training seed."""
    n_steps: int = 1024
    """PPO rollout length (the recipe's 1024; the minibatch is min(128, n_steps))."""
    n_envs: int = 2
    """Training envs (the recipe's 2, train_agent's default; n_steps is per env)."""
    vec_env: str = "dummy"
    """The recipe's dummy (every env in this process) or subproc (a process per env)."""
    json_out: Path | None = None
    """Optional JSON file for the figures."""


def policy_digest(model_zip: Path) -> str:
    """SHA-256 of the parameters in an SB3 ``model.zip``'s ``policy.pth`` (name order)."""
    import torch

    with zipfile.ZipFile(model_zip) as z:
        state = torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu")
    h = hashlib.sha256()
    for name in sorted(state):
        h.update(name.encode())
        h.update(state[name].detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


@contextmanager
def _split_timers() -> Iterator[dict[str, float]]:
    """The exclusive wall time of a few methods (wrapped on their classes for the
    duration of the block): the env's steps, the vector env's steps less those, the
    policy's forward, PPO's updates. Timing changes nothing they compute."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env import DummyVecEnv

    from scripts._benchmark_profile import PartTimer
    from ship_landing_env.envs.base import ShipLandingBase

    timer = PartTimer()
    for cls, name, key in (
        (ShipLandingBase, "step", "env"),
        (DummyVecEnv, "step_wait", "vec_env"),
        (ActorCriticPolicy, "forward", "policy"),
        (PPO, "train", "update"),
    ):
        timer.wrap(cls, name, key)
    seconds: dict[str, float] = {}
    try:
        yield seconds
    finally:
        timer.restore()
        seconds.update({k: v for k, v in timer.seconds.items() if timer.calls[k]})


def _split(seconds: dict[str, float], wall: float) -> dict[str, float]:
    """The wall time in parts (s): env steps, the wrapper, policy, update, rest."""
    parts = {
        "env_steps": seconds.get("env", 0.0),
        "wrapper": seconds.get("vec_env", 0.0),  # its own time: the env's steps are not in it
        "policy_forward": seconds.get("policy", 0.0),
        "ppo_update": seconds.get("update", 0.0),
    }
    parts["rest"] = wall - sum(parts.values())
    return {k: round(v, 2) for k, v in parts.items()}


def main(args: Args) -> dict[str, Any]:
    check_integer("timesteps", args.timesteps, 1, 10**8)
    check_integer("n_steps", args.n_steps, 2, 10**6)
    check_integer("n_envs", args.n_envs, 1, 64)
    from scripts import train_agent

    with tempfile.TemporaryDirectory() as tmp:
        argv = [
            *RECIPE, "--n-steps", str(args.n_steps), "--batch-size", str(min(128, args.n_steps)),
            "--timesteps", str(args.timesteps), "--seed", str(args.seed),
            "--n-envs", str(args.n_envs), "--vec-env", args.vec_env,
        ]  # fmt: skip
        targs = tyro.cli(train_agent.Args, args=[*argv, "--out", tmp])
        with _split_timers() as seconds:
            t = time.perf_counter()
            out = train_agent.main(targs)
            wall = time.perf_counter() - t
        digest = policy_digest(out / "model.zip")
    split = _split(seconds, wall)
    res = {
        "recipe": " ".join(argv),
        "timesteps": args.timesteps,
        "seed": args.seed,
        "wall_s": round(wall, 2),
        "decisions_per_s": round(args.timesteps / wall, 1),
        "policy_sha256": digest,
        "split_s": split,
        "provenance": provenance(),
    }
    print(
        f"{args.timesteps} decisions in {wall:.1f} s: {res['decisions_per_s']} decisions/s; "
        f"policy {digest[:16]}"
    )
    print("  where the time went (s): " + ", ".join(f"{k} {v}" for k, v in split.items()))
    if args.json_out is not None:
        write_text_replacing(args.json_out, json_text(res))
    return res


if __name__ == "__main__":
    main(tyro.cli(Args))
