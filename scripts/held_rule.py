"""A scripted rule with its command sampled at a decision rate and held.

An end-to-end agent (``agents.features.end_to_end.EndToEnd``) decides every
``1/decision_hz`` s and holds its velocity command in between; the clones of the
``forecast`` rule decide at 2 Hz. This flies the rule itself the same way: at each
decision it is asked for a command, which is then held, so the result is what a
perfect copy of the rule lands at that rate. The seas are those of
``ship-landing evaluate --seed`` (the same episode seeds, ``agents.evaluation.run``).

    python -m scripts.held_rule --env-id ShipLanding/Landing-v1 --rates 2 5 30 \
        --episodes 100 --seed 10000 --out docs/rl/probes/held_rule/landing_v1.json
"""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.envinfo import env_facts
from agents.evaluation.provenance import provenance
from agents.evaluation.run import EvalSpec, episode_seed, make_eval_env, run_episode
from agents.evaluation.scoring import EpisodeResult, wilson_interval
from agents.features.end_to_end import steps_per_decision
from agents.policies.registry import make_policy
from agents.policies.scripted import RULES


@dataclass
class Args:
    """Fly a scripted rule with its command held between decisions."""

    env_id: str = "ShipLanding/Landing-v1"
    """Landing id to fly (a velocity action)."""
    policy: str = "forecast"
    """Scripted rule to hold."""
    rates: tuple[float, ...] = (2.0, 5.0, 30.0)
    """Decision rates in Hz; each must divide the control rate (30 Hz: every step)."""
    episodes: int = 100
    """Episodes per rate (the same seas for every rate)."""
    seed: int = 10000
    """Seed of the episode seeds, as ``ship-landing evaluate --seed``."""
    workers: int = 2
    """Worker processes."""
    out: Path | None = None
    """JSON of the results (per rate: success, outcomes, per-episode outcomes)."""


class HeldPolicy:
    """``inner``'s action, asked for every ``every`` steps and held in between."""

    def __init__(self, inner: Any, every: int) -> None:
        if every < 1:
            raise ValueError(f"every: must be >= 1 control step, got {every!r}")
        self.inner, self.every = inner, int(every)
        self.reset()

    def reset(self) -> None:
        if hasattr(self.inner, "reset"):
            self.inner.reset()
        self._step, self._action = 0, None

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[Any, None]:
        if self._action is None or self._step % self.every == 0:
            self._action, _ = self.inner.predict(observation, state, episode_start, deterministic)
        self._step += 1
        return self._action, None


def run_chunk(args: Args, rate: float, episodes: list[int]) -> list[EpisodeResult]:
    """Episodes of ``args.policy`` held at ``rate`` (one env and policy per chunk)."""
    env = make_eval_env(EvalSpec(args.policy, args.env_id))
    facts = env_facts(env)
    every = steps_per_decision(1.0 / facts.control_dt_s, rate)
    policy = HeldPolicy(make_policy(args.policy, env), every)
    try:
        return [run_episode(env, policy, i, episode_seed(args.seed, i)) for i in episodes]
    finally:
        env.close()


def summary(results: list[EpisodeResult]) -> dict[str, Any]:
    n = len(results)
    wins = sum(r.is_success for r in results)
    outcomes: dict[str, int] = {}
    for r in sorted(results, key=lambda r: r.episode):
        outcomes[r.outcome] = outcomes.get(r.outcome, 0) + 1
    lo, hi = wilson_interval(wins, n)
    return {
        "episodes": n,
        "success_rate": wins / n if n else 0.0,
        "success_ci95": [lo, hi],
        "outcomes": outcomes,
        "per_episode": [r.outcome for r in sorted(results, key=lambda r: r.episode)],
    }


def main(args: Args) -> dict[str, Any]:
    if args.policy not in RULES:
        raise ValueError(f"policy: a scripted rule ({', '.join(RULES)}), got {args.policy!r}")
    if args.episodes < 1:
        raise ValueError(f"episodes: must be >= 1, got {args.episodes!r}")
    if args.workers < 1:
        raise ValueError(f"workers: must be >= 1, got {args.workers!r}")
    per = max(1, int(np.ceil(args.episodes / (2 * args.workers))))
    chunks = [list(range(i, min(args.episodes, i + per))) for i in range(0, args.episodes, per)]
    found: dict[float, list[EpisodeResult]] = {r: [] for r in args.rates}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = {pool.submit(run_chunk, args, r, c): r for r in args.rates for c in chunks}
        done = 0
        for job in as_completed(jobs):
            found[jobs[job]] += job.result()
            done += 1
            print(f"[{done}/{len(jobs)}] chunks, {time.perf_counter() - t0:.0f} s", flush=True)
    result = {
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in asdict(args).items()},
        "rates": {f"{r:g}": summary(found[r]) for r in args.rates},
        "wall_s": time.perf_counter() - t0,
        "provenance": provenance(),
    }
    for r in args.rates:
        s = result["rates"][f"{r:g}"]
        print(
            f"{args.policy} held at {r:g} Hz: {s['success_rate']:.1%} "
            f"of {s['episodes']} {s['outcomes']}"
        )
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    return result


if __name__ == "__main__":
    main(tyro.cli(Args))
