"""scripts/studies/curve_reference.py flies a rule on a curve's own seas, with the env
keyword arguments it is given, and writes per-episode records with provenance."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest

from scripts.studies.curve_reference import Args, main


def test_the_reference_flies_the_curve_seas_with_the_given_env(tmp_path: Path) -> None:
    out = tmp_path / "ref.json"
    args = Args(
        rule="naive",
        env_id="ShipLanding/Landing-v2",
        env_kwargs={"episode_seconds": 15.0, "forecaster": "ar_long"},
        first_seed=10_000,
        episodes=2,
        json=str(out),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = main(args)
    saved = json.loads(out.read_text())
    assert saved["env_kwargs"] == {"episode_seconds": 15.0, "forecaster": "ar_long"}
    assert [r["seed"] for r in saved["records"]] == [10_000, 10_001]
    assert sum(saved["outcomes"].values()) == 2 == saved["episodes"]
    wins = sum(r["outcome"] == "success" for r in saved["records"])
    assert saved["success_rate"] == pytest.approx(wins / 2)
    assert all(0.0 < r["sim_time_s"] <= 15.0 + 1e-6 for r in saved["records"])
    assert "commit" in saved["provenance"]
    assert doc["rule"] == "naive"


@pytest.mark.parametrize(
    ("kw", "flag"),
    [
        ({"json": ""}, "--json"),
        ({"episodes": 0}, "--episodes"),
        ({"first_seed": -1}, "--first-seed"),
    ],
)
def test_bad_arguments_name_the_flag(kw: dict[str, object], flag: str, tmp_path: Path) -> None:
    args = Args(json=str(tmp_path / "x.json"))
    for k, v in kw.items():
        setattr(args, k, v)
    with pytest.raises(ValueError, match=flag):
        main(args)


def test_the_oracle_gets_its_true_future_forecast(tmp_path: Path) -> None:
    args = Args(rule="oracle", env_id="ShipLanding/Landing-v2", episodes=1,
                env_kwargs={"episode_seconds": 10.0}, json=str(tmp_path / "o.json"))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = main(args)
    assert doc["episodes"] == 1
