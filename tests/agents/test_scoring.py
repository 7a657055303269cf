"""Scores: Wilson intervals, summaries, the table and the JSON schema."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents.evaluation.plots import plot_summary
from agents.evaluation.scoring import (
    OUTCOMES,
    TOUCHDOWN_STATS,
    EpisodeResult,
    PolicySummary,
    format_legend,
    format_seas,
    format_table,
    seas_report,
    summarize,
    wilson_interval,
    write_json,
)


def _result(i: int, outcome: str, sink: float = 0.9) -> EpisodeResult:
    td = {"sink_rate_mps": sink, "deck_roll_deg": 1.0, "deck_pitch_deg": 0.5}
    td |= {"miss_distance_m": 0.1, "time_s": 10.0 + i}
    return EpisodeResult(i, i, outcome, outcome == "success", 100, 10.0, td, usable_rest=i != 3)


def test_wilson_interval_known_values() -> None:
    lo, hi = wilson_interval(95, 100)
    assert lo == pytest.approx(0.8882, abs=1e-4) and hi == pytest.approx(0.9785, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    for k, n in [(5, 3), (-1, 5), (-1, -1), (0, -1)]:
        with pytest.raises(
            ValueError, match=rf"^successes/n: need 0 <= successes <= n, got {k}/{n}$"
        ):
            wilson_interval(k, n)


def test_summary_counts_and_json_schema(tmp_path: Path) -> None:
    results = [_result(i, "success" if i % 4 else "outside_rest_period") for i in range(8)]
    s = summarize(results, "forecast", "ShipLanding/Timing-v0", "sea_state_5", 7)
    assert s.success_rate == 0.75 and s.outcomes["outside_rest_period"] == 2
    assert set(s.outcomes) == set(OUTCOMES) and sum(s.outcomes.values()) == 8
    assert s.seas_without_usable_rest == 1
    assert s.touchdown["sink_rate_mps"]["median"] == pytest.approx(0.9)
    doc = json.loads(write_json([s], tmp_path / "r.json").read_text())
    assert list(doc) == ["complete", "results", "seas_without_usable_rest"]
    assert doc["complete"] is True
    (entry,) = doc["results"]
    assert list(entry) == [
        "policy", "env", "sea", "episodes", "seed",
        "success_rate", "success_ci95", "outcomes", "touchdown",
    ]  # fmt: skip
    assert entry["touchdown"]["time_to_land_s"]["median"] == pytest.approx(13.5)
    assert doc["seas_without_usable_rest"][0]["without_usable_rest"] == 1
    row = format_table([s]).splitlines()[2]
    assert "| forecast |" in row and "75.0 %" in row


def test_summary_without_touchdowns() -> None:
    r = EpisodeResult(0, 0, "timeout", False, 10, 1.0)
    s = summarize([r], "naive", "e", "sea_state_5", 0)
    assert s.touchdown["miss_distance_m"] == {"median": None, "p95": None}
    assert s.median_time_to_land_s is None
    assert "–" in format_table([s])


def test_wilson_bounds_bracket_the_rate_exactly() -> None:
    # unclamped, 0/3 gave a lower bound of 5.6e-17 and 10/10 an upper bound of
    # 1 - 1.1e-16: the rate fell outside its own interval by rounding
    assert wilson_interval(0, 3)[0] == 0.0 and wilson_interval(0, 50)[0] == 0.0
    assert wilson_interval(10, 10)[1] == 1.0 and wilson_interval(27, 27)[1] == 1.0
    for n in range(1, 201):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n)


def test_json_marks_an_interrupted_run(tmp_path: Path) -> None:
    s = summarize([_result(0, "success")], "forecast", "ShipLanding/Timing-v0", "sea_state_5", 7)
    doc = json.loads(write_json([s], tmp_path / "r.json", complete=False).read_text())
    assert doc["complete"] is False and doc["results"][0]["episodes"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temporary file left


def _summary(policy: str, rate: float, ci: tuple[float, float]) -> PolicySummary:
    outcomes = {o: 0 for o in OUTCOMES} | {"success": round(10 * rate), "timeout": 10}
    outcomes["timeout"] -= outcomes["success"]
    none = {"median": None, "p95": None}
    return PolicySummary(
        policy, "ShipLanding/Timing-v0", "sea_state_5", 10, 0, rate, ci, outcomes,
        {k: dict(none) for k in ("sink_rate_mps", "deck_roll_deg")}, None, 0,
    )  # fmt: skip


def test_summary_plot_accepts_0_and_100_percent(tmp_path: Path) -> None:
    never = summarize([EpisodeResult(i, i, "timeout", False, 10, 1.0) for i in range(3)],
                      "naive", "ShipLanding/Timing-v0", "sea_state_5", 0)  # fmt: skip
    assert never.success_rate == 0.0 and never.success_ci95[0] == 0.0
    summaries = [
        never,
        # intervals that miss their rate by rounding (as the unclamped bounds did)
        _summary("zero", 0.0, (6.9e-18, 0.28)),
        _summary("all", 1.0, (0.72, 1.0 - 1.1e-16)),
    ]
    out = plot_summary(summaries, tmp_path / "summary.png")
    assert out.stat().st_size > 0


# --- the printed table, the notes and the JSON document, whole --------------------------


def _landed(
    i: int, outcome: str, sink: float, roll: float, pitch: float, miss: float, t: float
) -> EpisodeResult:
    td = {"sink_rate_mps": sink, "deck_roll_deg": roll, "deck_pitch_deg": pitch}
    td |= {"miss_distance_m": miss, "time_s": t}
    return EpisodeResult(
        i, 100 + i, outcome, outcome == "success", 10 * i + 1, 1.5 * i, td, usable_rest=i != 1,
        wall_s=0.25, extra={"wave_offs": 1.0} if i == 2 else {}, sea="ss5", deck_t0_s=2.0 * i,
        deck_start=(0.1, 0.02, -0.03) if i == 0 else None,
    )  # fmt: skip


FIVE = [
    _landed(0, "success", 0.5, 1.0, 0.2, 0.1, 10.0),
    _landed(1, "success", 0.7, 2.0, 0.4, 0.3, 12.0),
    _landed(2, "bounced", 1.1, 3.0, 0.6, 0.2, 20.0),
    _landed(3, "hard_landing", 2.5, 0.5, 0.1, 0.9, 30.0),
    EpisodeResult(4, 104, "timeout", False, 90, 60.0),
]
HEAD = (
    "| policy | env | episodes | success | 95 % CI | outcomes | sink rate m/s med / p95 "
    "| deck roll ° med / p95 | deck pitch ° med / p95 | miss m med / p95 "
    "| median time to land s |\n|---|---|---:|---:|---|---|---|---|---|---|---:|\n"
)
LEGEND = (
    "outcomes: ok success, rest outside_rest_period, hard hard_landing, pad off_pad, "
    "tip tipped, crash crash, oob out_of_bounds, time timeout"
)


def test_the_summary_of_five_episodes_number_by_number() -> None:
    s = summarize(FIVE, "forecast", "ShipLanding/Landing-v1", "sea_state_5", 7)
    assert (s.policy, s.env, s.sea, s.episodes, s.seed) == (
        "forecast", "ShipLanding/Landing-v1", "sea_state_5", 5, 7
    )  # fmt: skip
    assert s.success_rate == 0.4 and s.success_ci95 == wilson_interval(2, 5)
    assert s.outcomes == {o: 0 for o in OUTCOMES} | {
        "success": 2, "bounced": 1, "hard_landing": 1, "timeout": 1
    }  # fmt: skip
    assert list(s.outcomes)[: len(OUTCOMES)] == list(OUTCOMES)
    sinks = [0.5, 0.7, 1.1, 2.5]  # numpy's linear percentile: 1.1 + 0.85 · 1.4
    assert s.touchdown["sink_rate_mps"] == {"median": 0.9, "p95": float(np.percentile(sinks, 95))}
    assert s.touchdown["sink_rate_mps"]["p95"] == pytest.approx(2.29, abs=1e-12)
    assert s.touchdown["miss_distance_m"]["median"] == pytest.approx(0.25, abs=1e-15)
    assert list(s.touchdown) == list(TOUCHDOWN_STATS)
    assert s.median_time_to_land_s == 16.0 and s.seas_without_usable_rest == 1
    empty = summarize([], "naive", "e", "s", 0)
    assert (empty.episodes, empty.success_rate, empty.success_ci95) == (0, 0.0, (0.0, 1.0))


def test_an_outcome_the_table_does_not_know_is_counted_and_printed_by_name() -> None:
    r = EpisodeResult(0, 0, "mystery", False, 1, 1.0)
    s = summarize([r, r], "naive", "e", "s", 0)
    assert s.outcomes["mystery"] == 2 and list(s.outcomes)[-1] == "mystery"
    assert "| mystery 2 |" in format_table([s])


def test_the_table_the_legend_and_the_seas_line_exactly() -> None:
    s = summarize(FIVE, "forecast", "ShipLanding/Landing-v1", "sea_state_5", 7)
    row = (
        "| forecast | ShipLanding/Landing-v1 | 5 | 40.0 % | 11.8–76.9 % "
        "| ok 2 hard 1 time 1 bounce 1 | 0.90 / 2.29 | 1.50 / 2.85 | 0.30 / 0.57 "
        "| 0.25 / 0.81 | 16.0 |"
    )
    assert format_table([s], legend=False) == HEAD + row
    assert format_table([s]) == HEAD + row + "\n\n" + LEGEND + ", bounce bounced"
    assert format_legend([s]) == LEGEND + ", bounce bounced"
    slid = summarize([EpisodeResult(0, 0, "slid_off", False, 1, 1.0)], "naive", "e", "s", 0)
    assert format_legend([slid, s]) == LEGEND + ", bounce bounced, slid slid_off"
    none = summarize([EpisodeResult(0, 0, "timeout", False, 1, 1.0)], "naive", "e", "s", 0)
    assert format_legend([none]) == LEGEND
    assert format_table([none], legend=False).endswith(
        "| naive | e | 1 | 0.0 % | 0.0–79.3 % | time 1 | – / – | – / – | – / – | – / – | – |"
    )
    assert format_seas([s]) == (
        "ShipLanding/Landing-v1 / sea_state_5: 1 of 5 seas offered no usable rest period "
        "inside the time limit"
    )


def test_the_seas_report_has_one_entry_per_env_sea_count_and_seed() -> None:
    a = summarize(FIVE, "forecast", "E1", "sea", 7)
    b = summarize(FIVE, "oracle", "E1", "sea", 7)
    c = summarize(FIVE[:2], "forecast", "E2", "other", 8)
    assert seas_report([a, b, c]) == [
        {"env": "E1", "sea": "sea", "episodes": 5, "seed": 7, "without_usable_rest": 1},
        {"env": "E2", "sea": "other", "episodes": 2, "seed": 8, "without_usable_rest": 1},
    ]
    assert format_seas([a, b, c]) == (
        "E1 / sea: 1 of 5 seas offered no usable rest period inside the time limit\n"
        "E2 / other: 1 of 2 seas offered no usable rest period inside the time limit"
    )
    rows = format_table([a, c], legend=False).split("\n")
    assert len(rows) == 4 and rows[2].startswith("| forecast | E1 | 5 |")
    assert rows[3].startswith("| forecast | E2 | 2 | 100.0 % |")
    assert format_seas([]) == ""


def test_an_episode_record_is_its_fields_without_the_wall_time() -> None:
    rec = FIVE[0].record()
    assert rec == {
        "episode": 0, "seed": 100, "outcome": "success", "is_success": True, "steps": 1,
        "sim_time_s": 0.0, "touchdown": FIVE[0].touchdown, "usable_rest": True, "extra": {},
        "sea": "ss5", "commit_time_s": None, "deck_t0_s": 0.0, "deck_start": [0.1, 0.02, -0.03],
    }  # fmt: skip
    assert type(rec["deck_start"]) is list
    assert FIVE[4].record()["deck_start"] is None
    assert FIVE[2].record()["extra"] == {"wave_offs": 1.0}


def test_the_json_document_whole(tmp_path: Path) -> None:
    s = summarize(FIVE, "forecast", "ShipLanding/Landing-v1", "sea_state_5", 7)
    path = write_json(
        [s], tmp_path / "r.json", complete=False, provenance={"commit": "abc"}, episodes=[FIVE]
    )
    assert path == tmp_path / "r.json"
    doc = json.loads(path.read_text())
    assert list(doc) == [
        "complete",
        "results",
        "seas_without_usable_rest",
        "provenance",
        "episodes",
    ]
    assert doc["complete"] is False and doc["provenance"] == {"commit": "abc"}
    assert doc["results"] == [json.loads(json.dumps(s.to_json()))]
    (entry,) = doc["results"]
    assert entry["success_ci95"] == list(wilson_interval(2, 5))
    assert entry["touchdown"]["time_to_land_s"] == {"median": 16.0}
    assert "seas_without_usable_rest" not in entry and "median_time_to_land_s" not in entry
    assert doc["seas_without_usable_rest"] == seas_report([s])
    assert doc["episodes"] == [
        {
            "policy": "forecast",
            "env": "ShipLanding/Landing-v1",
            "records": [json.loads(json.dumps(r.record())) for r in FIVE],
        }
    ]
    bare = json.loads(write_json([s], tmp_path / "b.json").read_text())
    assert bare["complete"] is True and "provenance" not in bare and "episodes" not in bare


def test_newcombe_interval_gives_the_papers_example() -> None:
    from agents.evaluation.scoring import newcombe_interval

    d, lo, hi = newcombe_interval(56, 70, 48, 80)  # Newcombe 1998, example (a), method 10
    assert d == pytest.approx(0.2)
    assert (round(lo, 4), round(hi, 4)) == (0.0524, 0.3339)
    d, lo, hi = newcombe_interval(40, 40, 0, 40)
    assert d == 1.0 and hi == 1.0 and 0.8 < lo < 1.0
    d, lo, hi = newcombe_interval(20, 40, 20, 40)
    assert d == 0.0 and lo == pytest.approx(-hi)
