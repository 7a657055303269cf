"""scripts/studies/long_history_forecaster.py: its flags are checked by name, and a
small run writes a choice file that ``load_ar_long_20min`` reads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from predictors.ar_long import load_ar_long_20min
from scripts.studies.long_history_forecaster import Args, check_args, main


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"window": 599}, r"^--window: rows in \[600, 20000\]"),
        ({"seas": 0}, "^--seas: must be an integer >= 1"),
        ({"origins": 0}, "^--origins: must be an integer >= 1"),
        ({"sea_states": ()}, "^--sea-states: name at least one"),
    ],
)
def test_bad_flags_are_named(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        check_args(Args(**kwargs))


def test_a_small_run_writes_a_file_the_loader_reads(tmp_path: Path) -> None:
    out = tmp_path / "ar_long_20min.json"
    doc = main(Args(window=1200, sea_states=(5,), seas=1, origins=3, out=out))
    assert json.loads(out.read_text()) == doc
    model = load_ar_long_20min(path=out)
    assert model.window == 1200 and model.order == 96
    scale = np.asarray(doc["std_scale"])
    assert scale.shape == (20, 3) and np.isfinite(scale).all() and (scale > 0).all()
    assert "3 forecasts" in doc["std_scale_from"]
