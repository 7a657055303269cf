"""scripts/studies/family_forecasters.py: its checks and its scores."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from scripts.studies.family_forecasters import Args, check_args, main, sea_record


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"families": ("tanker",)}, "--families: each must be one of"),
        ({"leads_s": (0.3,)}, r"--leads-s: each must be a multiple of 0.5 s in \[0.5, 10"),
        ({"leads_s": (12.0,)}, "--leads-s"),
        ({"seas": 0}, "--seas: must be an integer >= 1"),
        ({"forecasters": ()}, "--forecasters: name at least one"),
    ],
)
def test_bad_flags_are_named(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        check_args(Args(**kwargs))


def test_records_are_the_window_studys_origins() -> None:
    hist, fut, truth = sea_record("frigate", "val", 5, 0, 600, 3)
    assert hist.shape == (3, 600, 3) and fut.shape == (3, 20, 3)
    # the first future row follows the first history's last true row by one sample
    np.testing.assert_array_equal(fut[0, 0], truth[600])
    np.testing.assert_array_equal(fut[1, 0], truth[630])


def test_scores_persistence_and_ar_long(tmp_path: Path) -> None:
    out = tmp_path / "f.json"
    doc = main(Args(forecasters=("persistence", "ar_long"), families=("frigate",),
                    sea_states=(5,), seas=1, origins=4, out_json=out))  # fmt: skip
    fam = json.loads(out.read_text())["families"]["frigate"]
    assert doc["families"]["frigate"] == fam
    for name in ("persistence", "ar_long"):
        for lead in ("2s", "5s", "8s"):
            assert all(np.isfinite(fam[name][lead]["nrmse"]))
    assert all(0.0 <= c <= 1.0 for c in fam["ar_long"]["5s"]["coverage90"])
    assert fam["persistence"]["5s"]["coverage90"] is None  # a point forecast: no interval
    # a fitted AR beats holding the last sample at 2 s on heave
    assert fam["ar_long"]["2s"]["nrmse"][0] < fam["persistence"]["2s"]["nrmse"][0]


def test_the_per_sea_limit_is_fitted_on_each_sea(tmp_path: Path) -> None:
    """``per_sea_limit`` is a reference fitted on the very sea it is scored on: a point
    forecast (no interval), no export hash, and on one validation sea it forecasts
    heave and pitch at 5 s better than ar_long, which has only the 300-s history."""
    out = tmp_path / "limit.json"
    doc = main(Args(forecasters=("ar_long", "per_sea_limit"), families=("frigate",),
                    sea_states=(5,), seas=1, origins=6, out_json=out))  # fmt: skip
    fam = doc["families"]["frigate"]
    assert doc["exports"] == {}
    assert fam["per_sea_limit"]["5s"]["coverage90"] is None
    limit, ar = fam["per_sea_limit"]["5s"]["nrmse"], fam["ar_long"]["5s"]["nrmse"]
    assert all(np.isfinite(limit)) and limit[0] < ar[0] and limit[1] < ar[1], (limit, ar)


def test_a_forecaster_on_another_history_length_is_named_by_its_rows() -> None:
    from scripts.studies.family_forecasters import load

    assert load("ar_long@window=1200").window == 1200
    for bad in ("ar_long@window=", "ar_long@order=8", "ar_long@window=1.5"):
        with pytest.raises(ValueError, match="^--forecasters: NAME@window=N takes a row count"):
            load(bad)
