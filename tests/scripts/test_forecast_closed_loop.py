from __future__ import annotations

import json
from pathlib import Path

import pytest

from scripts.studies import forecast_closed_loop


def test_closed_loop_runs_evaluate_per_forecaster_and_reuses_runs(tmp_path: Path) -> None:
    args = forecast_closed_loop.Args(
        envs=("ShipLanding/Timing-v1",),
        forecasters=("persistence",),
        spread_forecasters=("ar_long",),
        episodes=1,
        seed=5,
        workers=1,
        runs_dir=str(tmp_path / "runs"),
        out_md=str(tmp_path / "cl.md"),
        out_json=str(tmp_path / "cl.json"),
    )
    res = forecast_closed_loop.main(args)
    rows = res["results"]["ShipLanding/Timing-v1"]
    assert set(rows) == {"persistence", "ar_long+spread", "oracle"}
    run = json.loads((tmp_path / "runs" / "Timing-v1__persistence.json").read_text())
    assert "persistence" in str(run["provenance"]["arguments"]["env_kwargs"])
    run = json.loads((tmp_path / "runs" / "Timing-v1__ar_long+spread.json").read_text())
    assert "'forecast_spread': True" in str(run["provenance"]["arguments"]["env_kwargs"])
    assert rows["persistence"]["episodes"] == 1
    assert sum(rows["oracle"]["outcomes"].values()) == 1
    md = (tmp_path / "cl.md").read_text()
    assert "| forecast + `persistence` |" in md and "| oracle" in md
    assert "| forecast, spread-aware + `ar_long` |" in md
    # a second call with the same episodes and seed reuses the runs' JSONs
    stamp = (tmp_path / "runs" / "Timing-v1__oracle.json").stat().st_mtime_ns
    forecast_closed_loop.main(args)
    assert (tmp_path / "runs" / "Timing-v1__oracle.json").stat().st_mtime_ns == stamp


def test_summary_rejects_an_incomplete_run() -> None:
    with pytest.raises(ValueError, match="complete"):
        forecast_closed_loop._summary({"complete": False, "results": []})


def test_markdown_marks_the_cells_flown_with_a_forecaster_s_own_margins() -> None:
    def row(rate: float) -> dict[str, object]:
        return {"success_rate": rate, "ci95": [rate - 0.1, rate + 0.1], "source": "closed_loop/"}

    envs = ("ShipLanding/Timing-v1", "ShipLanding/TimingIrregular-v1")
    result = {
        "args": {"episodes": 500, "seed": 2026},
        "results": {e: {"ar_long": row(0.5), "ar_long+spread": row(0.4)} for e in envs},
    }
    md = forecast_closed_loop.to_markdown(result)
    assert "| forecast + `ar_long` | 50.0 %† (40.0–60.0) | 50.0 % (40.0–60.0) |" in md
    assert "| forecast, spread-aware + `ar_long` | 40.0 % (30.0–50.0) | 40.0 % (30.0–50.0) |" in md


def test_extra_env_kwargs_are_checked_and_named_in_the_command() -> None:
    from dataclasses import asdict

    for bad, match in [
        ("[1]", "JSON object"),
        ("{", "valid JSON"),
        ('{"forecaster": "x"}', "per row"),
    ]:
        with pytest.raises(ValueError, match=f"env_kwargs: .*{match}"):
            forecast_closed_loop.main(forecast_closed_loop.Args(env_kwargs=bad))
    args = forecast_closed_loop.Args(
        envs=("ShipLanding/TimingIrregular-v1",), env_kwargs='{"wind": null}', tables=()
    )
    assert forecast_closed_loop.extra_env_kwargs(args) == {"wind": None}
    cmd = forecast_closed_loop.command_line(asdict(args))
    assert cmd == (
        "python -m scripts.studies.forecast_closed_loop --envs ShipLanding/TimingIrregular-v1 "
        "--tables --env-kwargs '{\"wind\": null}'"
    )
    assert forecast_closed_loop.command_line(asdict(forecast_closed_loop.Args())) == (
        "python -m scripts.studies.forecast_closed_loop"
    )
