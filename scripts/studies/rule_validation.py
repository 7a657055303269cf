"""A scripted rule's settings, chosen on the validation seed (313) only.

Flies one rule of :class:`~agents.policies.scripted.ScriptedPolicy` with each setting of
a grid over the same validation episodes (:func:`agents.evaluation.run.episode_seed` of
the seed, as ``ship-landing evaluate --seed 313`` does) and writes one JSON with
per-episode records and provenance:

* ``--rule lpd``: the Energy Index's ``--periods-s`` (pitch and pad channels) ×
  ``--thresholds``, the roll period fixed by ``--roll-period-s``;
* ``--rule window``: the landing-window probability's ``--thresholds`` (the env built
  with the rule's ``forecaster="ar_long", forecast_spread=True``);
* ``--rule window_margin``: its timing margins ``--margins-s`` × ``--thresholds``;
* ``--rule window_confirm``: its confirmation leads ``--confirm-leads-s`` × commit
  ``--thresholds`` (the confirmation at the ``window`` rule's threshold).

Examples::

    python -m scripts.studies.rule_validation --rule lpd --episodes 40 \\
        --json results/eval/v2/validation/lpd.json
    python -m scripts.studies.rule_validation --rule window --thresholds 0.6 0.7 0.8 0.9 \\
        --episodes 60 --json results/eval/v2/validation/window_threshold.json
    python -m scripts.studies.rule_validation --rule window_margin --env ShipLanding/Landing-v2 \
        --margins-s 0 0.15 0.3 0.45 --thresholds 0.8 --episodes 30 \
        --json results/eval/v2/validation/window_margin_landing_v2.json
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Literal

import tyro

from scripts.studies.v2_validation import REPORTING_SEEDS, fly, outcome_row, write_records

VALIDATION_SEED = 313
WINDOW_ENV = {"forecaster": "ar_long", "forecast_spread": True}


@dataclass
class Args:
    """Choose a scripted rule's settings on the validation seed."""

    rule: Literal["lpd", "window", "window_margin", "window_confirm"] = "lpd"
    """The rule."""
    env: str = "ShipLanding/TimingIrregular-v2"
    """Env id."""
    periods_s: tuple[float, ...] = (6.0, 9.0)
    """lpd: periods of the pitch and pad channels to try (s)."""
    roll_period_s: float = 10.5
    """lpd: period of the roll channel (s): the frigate's roll period."""
    margins_s: tuple[float, ...] = (0.0, 0.15, 0.3, 0.45)
    """window_margin: timing margins to try (s)."""
    confirm_leads_s: tuple[float, ...] = (1.5, 2.5)
    """window_confirm: seconds before touchdown from which the confirmation is asked."""
    thresholds: tuple[float, ...] = (0.25, 0.5, 0.75)
    """Commit thresholds to try (lpd: the index; the window rules: the probability)."""
    episodes: int = 40
    """Episodes per setting."""
    seed: int = VALIDATION_SEED
    """The validation seed; never the reporting seed."""
    workers: int = 2
    """Processes."""
    env_kwargs: str = "{}"
    """JSON of further ``gym.make`` keywords (for example ``{"wind": null}``)."""
    json: str | None = None
    """Write the records here."""


def _setting(rule: str) -> str:
    """The record's name for the grid's first setting: the lpd period or the margin."""
    names = {"window_margin": "timing_margin_s", "window_confirm": "confirm_lead_s"}
    return names.get(rule, "period_s")


def _job(job: tuple[str, str, float, float, float, int, int, str]) -> dict[str, Any]:
    rule, env_id, period, roll_period, threshold, seed, episode, extra = job
    import gymnasium as gym

    import ship_landing_env  # noqa: F401
    from agents.envinfo import env_facts
    from agents.evaluation.run import episode_seed, run_episode
    from agents.policies.lpd import EnergyIndexParams
    from agents.policies.scripted import ScriptedPolicy

    kwargs = json.loads(extra)
    if rule != "lpd":
        kwargs = {**WINDOW_ENV, **kwargs}
    env = gym.make(env_id, **kwargs)
    facts = env_facts(env)
    if rule == "lpd":
        params = EnergyIndexParams(roll_period_s=roll_period, period_s=period, threshold=threshold)
        pol = ScriptedPolicy("lpd", facts, lpd=params)
    elif rule == "window":
        pol = ScriptedPolicy("window", facts, window_threshold=threshold)
    elif rule == "window_confirm":  # the grid's "period" is the confirmation's lead
        pol = ScriptedPolicy(
            "window_confirm", facts, commit_threshold=threshold, confirm_lead_s=period
        )
    else:  # the grid's "period" is the timing margin
        pol = ScriptedPolicy(
            "window_margin", facts, window_threshold=threshold, timing_margin_s=period
        )
    res = run_episode(env, pol, episode, episode_seed(seed, episode))
    env.close()
    return {_setting(rule): period, "threshold": threshold, **res.record()}


def main(args: Args) -> dict[str, Any]:
    if args.seed in REPORTING_SEEDS:
        raise ValueError(
            f"--seed: {args.seed} is a reporting seed {REPORTING_SEEDS}; "
            "choose on the validation seed"
        )
    grids = {
        "lpd": args.periods_s,
        "window_margin": args.margins_s,
        "window_confirm": args.confirm_leads_s,
    }
    periods = grids.get(args.rule, (0.0,))
    jobs = [
        (args.rule, args.env, p, args.roll_period_s, t, args.seed, i, args.env_kwargs)
        for p in periods
        for t in args.thresholds
        for i in range(args.episodes)
    ]
    records = fly(_job, jobs, args.workers)
    summary = {}
    setting = _setting(args.rule)
    for p in periods:
        for t in args.thresholds:
            label = {
                "lpd": f"period {p:g} s / threshold {t:g}",
                "window_margin": f"margin {p:g} s / threshold {t:g}",
                "window_confirm": f"confirm from {p:g} s / commit at {t:g}",
            }.get(args.rule, f"{t:g}")
            row = summary[label] = outcome_row(
                [r for r in records if r.get(setting) == p and r["threshold"] == t]
            )
            print(f"{args.rule} {label}: {row['line']}")
    return write_records(args, summary, records)


if __name__ == "__main__":
    main(tyro.cli(Args))
