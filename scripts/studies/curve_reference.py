"""A scripted rule flown on a learning curve's own seas: the reference line of
``scripts/studies/learning_curves.py --reference-json``.

The curve of ``scripts/train_agent.py --curve-episodes N`` flies the agent on the seas
of the env seeds ``curve_seed … curve_seed + N − 1`` (default 10,000: validation seas,
never a reporting seed); this flies a rule on exactly those, optionally on the env built
with other keyword arguments (the forecaster an agent observed, for one), and writes
the success rate, outcomes, per-episode records and provenance::

    python -m scripts.studies.curve_reference --rule window \
        --env-id ShipLanding/LandingIrregular-v2 \
        --env-kwargs '{"forecaster": "ar_long", "forecast_spread": true}' \
        --json results/rl/pilot/reference_window_landing_irregular_v2.json
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tyro

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents.evaluation.provenance import provenance  # noqa: E402
from agents.jsontext import json_text  # noqa: E402
from scripts.train_agent import JsonObject  # noqa: E402

__all__ = ["Args", "main", "reference"]


@dataclass
class Args:
    """Fly a scripted rule on a learning curve's seas and write its reference JSON."""

    rule: str = "forecast"
    """Scripted rule (naive, reactive, forecast, oracle, lpd, window)."""
    env_id: str = "ShipLanding/LandingIrregular-v2"
    """Environment id the curve was drawn on."""
    env_kwargs: JsonObject = field(default_factory=dict)
    """Extra gym.make keyword arguments, as one JSON object."""
    first_seed: int = 10_000
    """First env seed of the curve (train_agent's --curve-seed)."""
    episodes: int = 20
    """Seas (train_agent's --curve-episodes), 1-1000."""
    json: str = ""
    """Write the reference here (required)."""


def reference(
    rule: str, env_id: str, first_seed: int, episodes: int, env_kwargs: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The rule on the seeds ``first_seed … first_seed + episodes − 1``: success rate,
    mean return, outcomes and each episode's record."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401
    from agents.policies.registry import make_policy, policy_env_kwargs
    from agents.training.curves import evaluate_fixed_seeds

    # what the evaluators give the rule (the oracle's true-future forecast), then the user's
    env = gym.make(env_id, **{**policy_env_kwargs(rule), **(env_kwargs or {})})
    policy = make_policy(rule, env)

    class _Model:  # evaluate_fixed_seeds calls predict on a batch of one
        def predict(self, x: Any, deterministic: bool = True) -> Any:
            return policy.predict(x, deterministic=deterministic)

    res = evaluate_fixed_seeds(
        _Model(), env, range(first_seed, first_seed + episodes), records=True
    )
    return {
        "rule": rule,
        "env_id": env_id,
        "env_kwargs": dict(env_kwargs or {}),
        "first_seed": first_seed,
        **res,
    }


def main(args: Args) -> dict[str, Any]:
    if not args.json:
        raise ValueError("--json: give the file to write the reference to")
    if not 1 <= args.episodes <= 1000:
        raise ValueError(f"--episodes: 1-1000, got {args.episodes}")
    if args.first_seed < 0:
        raise ValueError(f"--first-seed: a seed >= 0, got {args.first_seed}")
    doc = reference(args.rule, args.env_id, args.first_seed, args.episodes, args.env_kwargs)
    doc["provenance"] = provenance()
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json_text(doc, indent=1))
    rate = f"{100 * doc['success_rate']:.1f} %"
    kw = args.env_kwargs or ""
    print(f"{args.rule} on {args.env_id} {kw}: {rate} {doc['outcomes']} -> {out}")
    return doc


if __name__ == "__main__":
    main(tyro.cli(Args))
