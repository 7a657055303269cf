"""scripts/studies/window_calibration.py: its scores, its families and its seeds."""

from __future__ import annotations

import numpy as np
import pytest

from scripts.studies.window_calibration import (
    FAMILIES,
    HELD_OUT,
    TRAINING,
    Args,
    calibration,
    fit,
    sea,
)


def test_calibration_scores_against_their_definitions() -> None:
    rng = np.random.default_rng(0)
    p = rng.uniform(size=20_000)
    y = rng.uniform(size=p.size) < p  # calibrated by construction
    cal = calibration(p, y)
    assert cal["ece"] < 0.02
    assert cal["brier"] == pytest.approx(np.mean((p - y) ** 2))
    assert cal["brier_base_rate"] == pytest.approx(y.mean() * (1 - y.mean()))
    assert cal["brier"] < cal["brier_base_rate"]
    assert sum(r["count"] for r in cal["reliability"]) == p.size
    # a forecast that says 0.9 where the truth is 0.5 is off by 0.4
    off = calibration(np.full(1000, 0.9), np.arange(1000) % 2 == 0)
    assert off["ece"] == pytest.approx(0.4) and len(off["reliability"]) == 1


def test_the_held_out_report_shares_no_sea_with_the_training_families() -> None:
    """The held-out families' report seeds are none of the training families' fitting or
    validation seeds. (The scheme's known flaw, kept so the shipped fit reproduces: the
    family offset equals the split offset, so the frigate's validation seeds are the
    destroyer's fitting seeds: the same waves through another hull.)"""
    assert set(TRAINING) | set(HELD_OUT) == set(FAMILIES) and not set(TRAINING) & set(HELD_OUT)

    def seeds(families: tuple[str, ...], splits: tuple[str, ...]) -> set[int]:
        return {sea(f, sp, s, i)[1] for f in families for sp in splits for s in (4, 5, 6)
                for i in range(10)}  # fmt: skip

    used = seeds(TRAINING, ("train", "val"))
    assert not used & seeds(HELD_OUT, ("report",))
    assert seeds(("frigate",), ("val",)) == seeds(("destroyer",), ("train",))  # the flaw
    model, _ = sea("peaked", "val", 5, 0)
    assert model.ship.ship == "frigate" and "gamma 7" in model.name
    assert "(opv)" in sea("opv", "val", 4, 1)[0].name


def test_fit_refuses_a_held_out_family() -> None:
    with pytest.raises(SystemExit, match="fit only on the training families"):
        fit(Args(mode="fit", families=("opv",)))
