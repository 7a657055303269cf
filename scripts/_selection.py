"""What the forecaster validation studies (``scripts.studies.forecast_validation`` and
``scripts.studies.refresh_validation``) share: the rule that picks a setting, and the commit label
of the code their results depend on."""

from __future__ import annotations

from typing import Any

from agents.evaluation.provenance import commit_label

FORECASTER_CODE = (
    "predictors",
    "assets/forecaster",
    "scripts/studies/forecast_benchmark.py",
    "scripts/_forecast_report.py",
    "scripts/studies/forecast_validation.py",
    "scripts/studies/irregular_benchmark.py",
    "scripts/studies/irregular_data.py",
    "scripts/studies/train_linear_forecaster.py",
    "scripts/studies/deck_data.py",
)
"""The tracked files a result depends on; uncommitted edits to them are flagged."""


def choose(
    scores: dict[str, float], settings: dict[str, dict[str, Any]], family: str, tol: float
) -> str:
    """The cheapest setting of ``family`` within ``tol`` of its best score."""
    names = [n for n in scores if settings[n]["family"] == family]
    best = min(scores[n] for n in names)
    ok = [n for n in names if scores[n] <= best * (1.0 + tol)]
    return min(ok, key=lambda n: (settings[n]["cost"], scores[n]))


def forecaster_commit() -> str:
    """``git rev-parse --short HEAD``, with ``+changes`` when the forecaster code differs."""
    return commit_label(FORECASTER_CODE)
