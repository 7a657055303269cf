"""scripts/studies/learning_curves.py: curves of several runs into one figure, JSON and CSV."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from scripts.studies.learning_curves import Args, main


def _run(root: Path, seed: int, rates: list[float], curve_seed: int = 10_000) -> Path:
    run = root / f"s{seed}"
    run.mkdir()
    rows = [
        {"agent_steps": i * 100, "control_steps": i * 1500, "wall_s": 10.0 * i,
         "train_wall_s": 8.0 * i, "eval_s": 2.0, "success_rate": r, "mean_return": 100 * r - 50,
         "episodes": 4, "outcomes": {"success": int(4 * r)}}
        for i, r in enumerate(rates)
    ]  # fmt: skip
    (run / "curve.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    cmd = f"python -m scripts.train_agent --curve-seed {curve_seed} --seed {seed}"
    meta = {"command": cmd, "seed": seed, "env_id": "ShipLanding/Landing-v1", "wall_time_s": 9.0}
    (run / "train.json").write_text(json.dumps(meta))
    return run


def test_curves_are_collected_and_drawn(tmp_path: Path) -> None:
    runs = [_run(tmp_path, s, [0.0, 0.25 * s, 0.5]) for s in range(3)]
    ref = tmp_path / "ref.json"
    ref.write_text(json.dumps({"rule": "forecast", "success_rate": 0.75}))
    png = main(Args(runs=[str(r) for r in runs], out=str(tmp_path / "out" / "c"),
                    reference_json=str(ref)))  # fmt: skip
    assert png.is_file() and png.stat().st_size > 1000
    doc = json.loads((tmp_path / "out" / "c.json").read_text())
    assert doc["curve_seeds"] == [10_000, 10_003] and doc["reference"]["success_rate"] == 0.75
    assert [r["seed"] for r in doc["recipes"][0]["runs"]] == [0, 1, 2]
    rows = list(csv.DictReader((tmp_path / "out" / "c.csv").open()))
    assert len(rows) == 9 and rows[4]["success_rate"] == "0.25"


def test_a_second_recipe_is_drawn_beside_the_first(tmp_path: Path) -> None:
    a = [_run(tmp_path, s, [0.0, 0.1]) for s in range(2)]
    (tmp_path / "b").mkdir()
    b = _run(tmp_path / "b", 0, [0.0, 0.5, 0.9])
    main(Args(runs=[str(r) for r in a], other_runs=[str(b)], label="A", other_label="B",
              out=str(tmp_path / "c")))  # fmt: skip
    doc = json.loads((tmp_path / "c.json").read_text())
    assert [g["label"] for g in doc["recipes"]] == ["A", "B"]
    assert len(doc["recipes"][1]["runs"][0]["rows"]) == 3


def test_runs_on_different_seas_are_refused(tmp_path: Path) -> None:
    runs = [_run(tmp_path, 0, [0.0]), _run(tmp_path, 1, [0.0], curve_seed=5)]
    with pytest.raises(ValueError, match="different seas"):
        main(Args(runs=[str(r) for r in runs], out=str(tmp_path / "c")))


def test_chained_runs_join_into_one_curve(tmp_path: Path) -> None:
    first = _run(tmp_path, 0, [0.0, 0.2, 0.4, 0.3])  # steps 0 … 300
    (tmp_path / "b").mkdir()
    second = _run(tmp_path / "b", 1, [0.4, 0.6])  # a run that went on from step 200
    rows = [json.loads(line) for line in (second / "curve.jsonl").read_text().splitlines()]
    for r in rows:
        r["agent_steps"] += 200
        r["control_steps"] += 3000
    (second / "curve.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    chain = f"{first}+{second}"
    with pytest.raises(ValueError, match="init_from"):
        main(Args(runs=[chain], out=str(tmp_path / "c")))
    meta = json.loads((second / "train.json").read_text())
    (second / "train.json").write_text(json.dumps({**meta, "init_from": {"model": "m.zip"}}))
    main(Args(runs=[chain], out=str(tmp_path / "c")))
    (run,) = json.loads((tmp_path / "c.json").read_text())["recipes"][0]["runs"]
    assert [r["agent_steps"] for r in run["rows"]] == [0, 100, 200, 300]
    # the second link's wall time counts on from the first's
    assert [r["train_wall_s"] for r in run["rows"]] == [0.0, 8.0, 16.0, 24.0]
    assert run["chain"] == [str(first), str(second)]
    assert run["seed"] == 0  # labelled by the seed the chain started from
    rows[0]["agent_steps"] = 150  # not a point of the first run
    (second / "curve.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    with pytest.raises(ValueError, match="not a point"):
        main(Args(runs=[chain], out=str(tmp_path / "c")))


def test_the_data_of_a_figure_under_docs_goes_to_results() -> None:
    from scripts._records import DOCS, RESULTS, results_twin

    assert results_twin("docs/rl/curves") == Path("results/rl/curves")
    assert results_twin(DOCS / "rl" / "curves") == RESULTS / "rl" / "curves"
    assert results_twin("runs/curves") == Path("runs/curves")
    assert results_twin("/tmp/docs/curves") == Path("/tmp/docs/curves")


def test_data_out_writes_the_json_and_csv_apart_from_the_figure(tmp_path: Path) -> None:
    runs = [_run(tmp_path, s, [0.0, 0.5]) for s in range(2)]
    png = main(Args(runs=[str(r) for r in runs], out=str(tmp_path / "fig" / "c"),
                    data_out=str(tmp_path / "data" / "c")))  # fmt: skip
    assert png == tmp_path / "fig" / "c.png" and png.is_file()
    assert (tmp_path / "data" / "c.json").is_file() and (tmp_path / "data" / "c.csv").is_file()
    assert not (tmp_path / "fig" / "c.json").exists()
