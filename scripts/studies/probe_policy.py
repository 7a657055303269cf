"""A policy flown in variants on the seas of ``ship-landing evaluate --seed``.

Two kinds of variant, each on the same episodes (the evaluate command's episode
seeds, ``agents.evaluation.run``):

* ``--rates`` (a scripted rule): the rule's command sampled at a decision rate and
  held in between;
* ``--commit-biases`` (a saved agent with a commit head,
  ``agents.policies.commit_head``): the shift of its commit logit
  (``SB3Policy.set_commit_bias``), so it descends only when more (or less) sure.

**Held rules.** An end-to-end agent (``agents.features.end_to_end.EndToEnd``) decides every
``1/decision_hz`` s and holds its velocity command in between; the clones of the
``forecast`` rule decide at 2 Hz. This flies the rule itself the same way: at each
decision it is asked for a command, which is then held, so the result is what a
perfect copy of the rule lands at that rate.

    python -m scripts.studies.probe_policy --env-id ShipLanding/Landing-v1 --rates 2 5 30 \
        --episodes 100 --seed 10000 --out results/rl/probes/held_rule/landing_v1.json
    python -m scripts.studies.probe_policy --policy runs/ch10 --commit-biases 0 1 2 \
        --episodes 100 --seed 20000 --out results/rl/probes/commit_bias/ch10.json
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.envinfo import env_facts
from agents.evaluation.provenance import provenance
from agents.evaluation.run import (
    EvalSpec,
    episode_seed,
    make_eval_env,
    run_episode,
)
from agents.evaluation.scoring import EpisodeResult, summarize
from agents.features.end_to_end import steps_per_decision
from agents.jsontext import json_text
from agents.policies.registry import make_policy
from agents.policies.scripted import RULES


@dataclass
class Args:
    """Fly a policy in variants (held rule rates, or commit biases) on the same seas."""

    env_id: str = "ShipLanding/Landing-v1"
    """Landing id to fly (a velocity action)."""
    policy: str = "forecast"
    """A scripted rule, a shipped agent's name or a saved agent's path."""
    rates: tuple[float, ...] = ()
    """Scripted rule: decision rates in Hz, each dividing the control rate (30: every step)."""
    commit_biases: tuple[float, ...] = ()
    """Saved agent with a commit head: shifts of its commit logit (0: as trained)."""
    episodes: int = 100
    """Episodes per variant (the same seas for every variant)."""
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


def variants(args: Args) -> list[tuple[str, float]]:
    """``(kind, value)`` per variant: ``("hz", rate)`` for a rule, ``("bias", b)`` for an agent."""
    if args.policy in RULES:
        if args.commit_biases:
            raise ValueError(f"commit_biases: a scripted rule ({args.policy}) has no commit head")
        return [("hz", float(r)) for r in (args.rates or (30.0,))]
    if args.rates:
        raise ValueError(f"rates: only a scripted rule is held; {args.policy!r} decides itself")
    return [("bias", float(b)) for b in (args.commit_biases or (0.0,))]


def label(kind: str, value: float) -> str:
    return f"{value:g}" if kind == "hz" else f"bias {value:g}"


def eval_spec(args: Args) -> EvalSpec:
    """The env of ``ship-landing evaluate --policy P --env E``: the id's own sea."""
    return EvalSpec(args.policy, args.env_id)


def run_chunk(args: Args, kind: str, value: float, episodes: list[int]) -> list[EpisodeResult]:
    """Episodes of one variant (one env and policy per chunk)."""
    env = make_eval_env(eval_spec(args))
    facts = env_facts(env)
    policy: Any = make_policy(args.policy, env)
    if kind == "hz":
        policy = HeldPolicy(policy, steps_per_decision(1.0 / facts.control_dt_s, value))
    else:
        policy.set_commit_bias(value)
    try:
        return [run_episode(env, policy, i, episode_seed(args.seed, i)) for i in episodes]
    finally:
        env.close()


def summary(results: list[EpisodeResult]) -> dict[str, Any]:
    """The success rate, its Wilson interval and the outcomes that occurred
    (:func:`~agents.evaluation.scoring.summarize`), and each episode's outcome in order."""
    s = summarize(results, "", "", "", 0)
    return {
        "episodes": s.episodes,
        "success_rate": s.success_rate,
        "success_ci95": list(s.success_ci95),
        "outcomes": {k: v for k, v in s.outcomes.items() if v},
        "per_episode": [r.outcome for r in sorted(results, key=lambda r: r.episode)],
    }


def main(args: Args) -> dict[str, Any]:
    if args.episodes < 1:
        raise ValueError(f"episodes: must be >= 1, got {args.episodes!r}")
    if args.workers < 1:
        raise ValueError(f"workers: must be >= 1, got {args.workers!r}")
    todo = variants(args)
    per = max(1, int(np.ceil(args.episodes / (2 * args.workers))))
    chunks = [list(range(i, min(args.episodes, i + per))) for i in range(0, args.episodes, per)]
    found: dict[str, list[EpisodeResult]] = {label(*v): [] for v in todo}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = {pool.submit(run_chunk, args, *v, c): label(*v) for v in todo for c in chunks}
        done = 0
        for job in as_completed(jobs):
            found[jobs[job]] += job.result()
            done += 1
            print(f"[{done}/{len(jobs)}] chunks, {time.perf_counter() - t0:.0f} s", flush=True)
    summaries = {k: summary(v) for k, v in found.items()}
    result = {
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in asdict(args).items()},
        "rates" if todo[0][0] == "hz" else "variants": summaries,
        "wall_s": time.perf_counter() - t0,
        "provenance": provenance([args.policy] if args.policy not in RULES else []),
    }
    for k, s in summaries.items():
        what = f"held at {k} Hz" if todo[0][0] == "hz" else f"with commit {k}"
        print(f"{args.policy} {what}: {s['success_rate']:.1%} of {s['episodes']} {s['outcomes']}")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json_text(result, indent=1))
    return result


if __name__ == "__main__":
    main(tyro.cli(Args))
