"""scripts/studies/envelope_shol.py: the fall-off curves count what the cells hold, and a cell's
wind over the deck is its true wind plus the ship's drawn speed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scripts.studies import envelope_shol

ENV = "ShipLanding/TimingIrregular-v2"


def _result(successes: int, episodes: int) -> dict:
    return {
        "episodes": episodes,
        "success_rate": successes / episodes,
        "outcomes": {"success": successes, "timeout": episodes - successes},
    }


def _envelope(tmp_path: Path) -> Path:
    cells = []
    for speed, direction, ok in ((0.0, 0.0, 2), (20.0, 0.0, 2), (20.0, 90.0, 1), (20.0, 180.0, 0)):
        cells.append({
            "sea_state": 5, "wind_speed_kn": speed, "wind_direction_deg": direction,
            "results": {"oracle": _result(ok, 2), "forecast": _result(max(ok - 1, 0), 2)},
        })  # fmt: skip
    data = {"env": ENV, "seed": 7, "episodes": 2, "complete": True,
            "policies": ["oracle", "forecast"], "cells": cells}  # fmt: skip
    path = tmp_path / "envelope.json"
    path.write_text(json.dumps(data))
    return path


def test_falloff_and_relative_wind(tmp_path: Path) -> None:
    args = envelope_shol.Args(envelope=_envelope(tmp_path), out=tmp_path / "out", sea_state=5)
    record = envelope_shol.main(args)
    for name in ("falloff.png", "shol.png", "shol.json"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    oracle = {p["speed_kn"]: p for p in record["falloff"]["oracle"]["5"]}
    assert oracle[0.0]["success"] == 1.0 and oracle[0.0]["episodes"] == 2
    assert oracle[20.0]["success"] == pytest.approx(3 / 6)
    assert oracle[20.0]["lo"] < 0.5 < oracle[20.0]["hi"]
    cells = {(c["wind_speed_kn"], c["wind_direction_deg"]): c for c in record["shol_cells"]}
    head = cells[(20.0, 0.0)]  # a head wind adds the ship's 5-15 kn
    assert 25.0 <= head["relative_speed_kn"] <= 35.0
    assert head["relative_direction_deg"] == pytest.approx(0.0, abs=1e-9)
    tail = cells[(20.0, 180.0)]  # a tail wind loses it
    assert 5.0 <= tail["relative_speed_kn"] <= 15.0
    beam = cells[(20.0, 90.0)]  # from port: the ship's speed turns it towards the bow
    assert 0.0 < beam["relative_direction_deg"] < 90.0
    calm = cells[(0.0, 0.0)]  # no true wind: the ship's own speed, from ahead
    assert 5.0 <= calm["relative_speed_kn"] <= 15.0


def test_the_record_goes_to_data_out(tmp_path: Path) -> None:
    args = envelope_shol.Args(
        envelope=_envelope(tmp_path), out=tmp_path / "fig", data_out=tmp_path / "data"
    )
    envelope_shol.main(args)
    assert (tmp_path / "fig" / "shol.png").is_file() and (tmp_path / "data" / "shol.json").is_file()
    assert not (tmp_path / "fig" / "shol.json").exists()


def test_wilson_interval() -> None:
    lo, hi = envelope_shol.wilson(0, 10)
    assert lo == 0.0 and 0.25 < hi < 0.35
    lo, hi = envelope_shol.wilson(10, 10)
    assert hi == 1.0 and 0.65 < lo < 0.75
