"""Learning curves on fixed evaluation seas: a Stable-Baselines3 callback.

:class:`FixedSeedEvaluation` runs the current policy deterministically every
``every`` agent steps on the same episodes (``env.reset(seed=s)`` for
``s in seeds``), with the training env's current VecNormalize statistics, and
appends one row per evaluation to ``path`` (JSON lines): agent steps, control
steps, wall time since training started (``wall_s``; ``train_wall_s`` without the
time spent in these evaluations), success rate, mean return and the
outcome counts, and, when the training envs run a curriculum
(:mod:`agents.training.curriculum`), its current scale averaged over them
(``curriculum_scale``). Fixed seas make the points of one curve, and the curves of
different training seeds, comparable.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

__all__ = ["FixedSeedEvaluation", "evaluate_fixed_seeds"]


def evaluate_fixed_seeds(
    model: Any,
    env: Any,
    seeds: Sequence[int],
    normalize: Callable[[Any], Any] | None = None,
    records: bool = False,
) -> dict[str, Any]:
    """Deterministic episodes of ``model`` on ``env`` (a wrapped, non-vector env),
    one per seed: success rate, mean return and outcome counts (with ``records``, each
    episode's seed, outcome, return and simulated time too)."""
    outcomes: Counter[str] = Counter()
    returns: list[float] = []
    rows: list[dict[str, Any]] = []
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        total, done = 0.0, False
        info: dict[str, Any] = {}
        while not done:
            x = normalize(obs[None]) if normalize is not None else obs[None]
            act, _ = model.predict(x, deterministic=True)
            obs, r, term, trunc, info = env.step(act[0])
            total += float(r)
            done = term or trunc
        outcomes[str(info.get("outcome"))] += 1
        returns.append(total)
        if records:
            rows.append({"seed": int(s), "outcome": str(info.get("outcome")), "return": total,
                         "sim_time_s": info.get("t")})  # fmt: skip
    n = max(len(returns), 1)
    out: dict[str, Any] = {
        "success_rate": outcomes["success"] / n,
        "mean_return": float(np.mean(returns)) if returns else 0.0,
        "episodes": len(returns),
        "outcomes": dict(sorted(outcomes.items())),
    }
    if records:
        out["records"] = rows
    return out


class FixedSeedEvaluation(BaseCallback):
    """Evaluate on fixed seeds every ``every`` agent steps; rows go to ``path``."""

    def __init__(
        self,
        make_env: Callable[[], Any],
        seeds: Sequence[int],
        every: int,
        path: Path,
        steps_per_decision: int = 1,
        t_start: float | None = None,
    ) -> None:
        super().__init__()
        self.make_env, self.seeds, self.every = make_env, list(seeds), int(every)
        self.path, self.steps_per_decision = Path(path), int(steps_per_decision)
        self.t_start = time.time() if t_start is None else t_start
        self.env: Any = None
        self._next = 0
        self._eval_total = 0.0
        self.rows: list[dict[str, Any]] = []

    def _on_training_start(self) -> None:
        self.env = self.make_env()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text("")
        self._evaluate()  # the policy before this run's training: the curve's first point
        # the next multiple of `every`: a run that goes on from a saved model (whose
        # count carries on) keeps the same grid of points as the run before it
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._evaluate()
            self._next += self.every
        return True

    def _on_training_end(self) -> None:
        if not self.rows or self.rows[-1]["agent_steps"] != self.num_timesteps:
            self._evaluate()
        if self.env is not None:
            self.env.close()

    def _curriculum_scale(self) -> float | None:
        """The training envs' mean curriculum scale (None without a curriculum)."""
        try:
            scales = self.training_env.get_attr("scale")
        except AttributeError:
            return None
        return round(float(np.mean(scales)), 4)

    def _evaluate(self) -> None:
        venv = self.model.get_vec_normalize_env()
        norm = venv.normalize_obs if venv is not None else None
        t_eval = time.time()
        res = evaluate_fixed_seeds(self.model, self.env, self.seeds, norm)
        eval_s = time.time() - t_eval
        row = {
            "agent_steps": int(self.num_timesteps),
            "control_steps": int(self.num_timesteps) * self.steps_per_decision,
            "wall_s": round(t_eval - self.t_start, 1),
            "train_wall_s": round(t_eval - self.t_start - self._eval_total, 1),
            "eval_s": round(eval_s, 1),
            **res,
        }
        scale = self._curriculum_scale()
        if scale is not None:
            row["curriculum_scale"] = scale
            self.logger.record("curve/curriculum_scale", scale)
        self._eval_total += eval_s
        self.rows.append(row)
        with self.path.open("a") as fh:
            fh.write(json.dumps(row) + "\n")
        self.logger.record("curve/success_rate", res["success_rate"])
        self.logger.record("curve/mean_return", res["mean_return"])
        print(
            f"[curve] {row['agent_steps']:>8} steps  {row['wall_s']:>7.0f} s  "
            f"success {res['success_rate']:.2f}  return {res['mean_return']:.1f}  "
            f"{res['outcomes']}",
            flush=True,
        )
