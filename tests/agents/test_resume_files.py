"""Hand-edited resume files and nonsense arguments (issue 40, items 9 and 10):
every defect of an envelope's ``--resume`` file is an error naming the file and
the field (never a ``KeyError``), a repeated ``--policy`` is refused, and a bool
is not an integer in a namespace built in code."""

from __future__ import annotations

import argparse
import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import agents.evaluation.run as run_module
from agents.cli import main
from agents.evaluation.envelope import (
    Envelope,
    EnvelopeConfig,
    Grid,
    _summary_json,
    load_previous,
)
from agents.evaluation.run import episode_seed
from agents.evaluation.scoring import EpisodeResult

ENV = "ShipLanding/TimingIrregular-v1"
SECONDS = 6.0


def _config(**kw: Any) -> EnvelopeConfig:
    return EnvelopeConfig(ENV, ("naive", "forecast"), Grid((4, 5)), 2, kw.pop("seed", 3),
                          episode_seconds=SECONDS, **kw)  # fmt: skip


def _envelope_doc(cfg: EnvelopeConfig) -> dict[str, Any]:
    """An envelope as the command writes it, its scores from synthetic episodes."""
    env = Envelope(cfg, cfg.grid.cells(), complete=True)
    for c in env.cells:
        for k, p in enumerate(cfg.policies):
            results = [
                EpisodeResult(i, episode_seed(7, i), "success" if (i + k) % 2 else "timeout",
                              bool((i + k) % 2), 10, 5.0)
                for i in range(cfg.episodes)
            ]  # fmt: skip
            env.scores[c.index, p] = _summary_json(results, p, cfg)
    return env.to_json()


@pytest.fixture
def resume_file(tmp_path: Path) -> Callable[[Callable[[dict], Any]], Path]:
    """``resume_file(edit)``: a valid envelope JSON, edited in place by ``edit(doc)``."""

    def make(edit: Callable[[dict], Any]) -> Path:
        doc = _envelope_doc(_config())
        edit(doc)
        path = tmp_path / "envelope.json"
        path.write_text(json.dumps(doc))
        return path

    return make


def test_a_valid_file_loads_every_complete_pair(resume_file: Any) -> None:
    got = load_previous(resume_file(lambda d: None), _config())
    assert set(got) == {(s, None, None, p) for s in (4, 5) for p in ("naive", "forecast")}


def _naive(d: dict) -> dict:
    return d["cells"][0]["results"]["naive"]


def _set(path: list[Any], value: Any) -> Callable[[dict], None]:
    def edit(d: dict) -> None:
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return edit


def _delete(path: list[Any]) -> Callable[[dict], None]:
    def edit(d: dict) -> None:
        node = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]

    return edit


NAIVE = ["cells", 0, "results", "naive"]
NAIVE_FIELD = "cells[0].results['naive']"


@pytest.mark.parametrize(
    ("edit", "field", "problem"),
    [
        (_delete(["seed"]), "seed", "missing"),
        (_delete(["episodes"]), "episodes", "missing"),
        (_set(["seed"], True), "seed", "must be an integer >= 0, got True"),
        (_set(["episodes"], "2"), "episodes", "must be an integer >= 0, got '2'"),
        (_set(["env"], ["x"]), "env", "must be an env id"),
        (_set(["cells"], {}), "cells", "must be a list of cells"),
        (_set(["cells", 0], 5), "cells[0]", "must be an object"),
        (_delete(["cells", 0, "sea_state"]), "cells[0].sea_state", "missing"),
        (_set(["cells", 0, "sea_state"], True), "cells[0].sea_state", "must be an integer"),
        (_set(["cells", 0, "sea_state"], 11), "cells[0].sea_state", "must be an integer in 2..8"),
        (_set(["cells", 0, "wind_speed_kn"], 5.0), "cells[0]", "give both, or neither"),
        (_set(["cells", 0, "results"], [1]), "cells[0].results", "must be an object"),
        (_set(NAIVE, "done"), NAIVE_FIELD, "must be an object"),
        (_delete([*NAIVE, "complete"]), f"{NAIVE_FIELD}.complete", "must be true or false"),
        (_set([*NAIVE, "complete"], 1), f"{NAIVE_FIELD}.complete", "must be true or false"),
        (_delete([*NAIVE, "episodes"]), f"{NAIVE_FIELD}.episodes", "missing"),
        (_set([*NAIVE, "episodes"], True), f"{NAIVE_FIELD}.episodes", "must be an integer"),
        (_delete([*NAIVE, "success_rate"]), f"{NAIVE_FIELD}.success_rate", "missing"),
        (_set([*NAIVE, "success_rate"], 2.0), f"{NAIVE_FIELD}.success_rate", "got 2.0"),
        (_set([*NAIVE, "success_rate"], "0.5"), f"{NAIVE_FIELD}.success_rate", "got '0.5'"),
        (_set([*NAIVE, "success_rate"], 1.0), f"{NAIVE_FIELD}.success_rate", "1 successes of 2"),
        (_set([*NAIVE, "success_ci95"], [0.9]), f"{NAIVE_FIELD}.success_ci95", "[low, high]"),
        (_set([*NAIVE, "success_ci95"], [0.9, 1.0]), f"{NAIVE_FIELD}.success_ci95", "does not"),
        (_set([*NAIVE, "outcomes"], []), f"{NAIVE_FIELD}.outcomes", "an object of outcome"),
        (_set([*NAIVE, "outcomes", "crash"], 5), f"{NAIVE_FIELD}.outcomes['crash']", "0..2"),
        (_set([*NAIVE, "outcomes", "crash"], 1), f"{NAIVE_FIELD}.outcomes", "add up to 3"),
    ],
)
def test_a_damaged_resume_file_names_the_file_and_the_field(
    edit: Callable[[dict], None], field: str, problem: str, resume_file: Any
) -> None:
    path = resume_file(edit)
    with pytest.raises(ValueError) as err:
        load_previous(path, _config())
    message = str(err.value)
    assert message.startswith(f"--resume: {path}: {field}: "), message
    assert problem in message and "\n" not in message


def test_a_cell_given_twice_is_refused(resume_file: Any) -> None:
    path = resume_file(lambda d: d["cells"].append(copy.deepcopy(d["cells"][0])))
    with pytest.raises(ValueError, match=r"cells\[2\]: the same cell as cells\[0\]"):
        load_previous(path, _config())


def test_another_env_or_seed_is_refused(resume_file: Any) -> None:
    with pytest.raises(ValueError, match=r"computed with --env 'ShipLanding/Timing-v0'"):
        load_previous(resume_file(_set(["env"], "ShipLanding/Timing-v0")), _config())
    with pytest.raises(ValueError, match=r"computed with --seed 3, not 1"):
        load_previous(resume_file(lambda d: None), _config(seed=1))


@pytest.fixture
def no_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an episode ran")

    monkeypatch.setattr(run_module, "run_specs", refuse)
    monkeypatch.setattr(run_module, "run_episode", refuse)


def test_the_command_reports_a_damaged_resume_file_in_one_line(
    resume_file: Any, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    path = resume_file(_set([*NAIVE, "success_rate"], 2.0))
    argv = ["envelope", "--policy", "naive", "--policy", "forecast", "--env", ENV,
            "--sea-states", "4", "5", "--episodes", "2", "--seed", "3", "--episode-seconds",
            str(SECONDS), "--workers", "1", "--quiet", "--json", str(path), "--resume"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"ship-landing: error: --resume: {path}: {NAIVE_FIELD}.success_rate")
    assert "\n" not in err and "KeyError" not in err


@pytest.mark.parametrize("command", ["evaluate", "envelope"])
def test_a_policy_given_twice_is_refused(
    command: str, capsys: pytest.CaptureFixture, no_episodes: None
) -> None:
    assert main([command, "--policy", "naive", "--policy", "naive", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "ship-landing: error: --policy: each policy once; 'naive' is given twice"


def test_an_env_given_twice_is_refused(capsys: pytest.CaptureFixture, no_episodes: None) -> None:
    argv = ["evaluate", "--policy", "naive", "--env", "ShipLanding/Timing-v0"]
    assert main([*argv, "--env", "ShipLanding/Timing-v0", "--quiet"]) == 2
    assert "--env: each env id once; 'ShipLanding/Timing-v0' is given twice" in (
        capsys.readouterr().err
    )


def _evaluate_ns(**kw: Any) -> argparse.Namespace:
    fields: dict[str, Any] = dict(
        policy=["naive"], env=None, sea=None, episodes=2, seed=0, workers=1, json=None,
        markdown=None, plot=None, plot_episodes=0, episode_seconds=None, env_kwargs={},
        quiet=True,
    )  # fmt: skip
    return argparse.Namespace(**{**fields, **kw})


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("seed", True, "--seed: must be an integer >= 0, got True"),
        ("episodes", True, "--episodes: must be an integer in 1..1000000, got True"),
        ("workers", False, "--workers: must be an integer in 1..64, got False"),
        ("episode_seconds", True, "--episode-seconds: must be a number"),
    ],
)
def test_a_bool_is_not_a_number_in_a_namespace(
    field: str, value: Any, message: str, no_episodes: None
) -> None:
    from agents.cli.evaluate import run_evaluate

    with pytest.raises(ValueError) as err:
        run_evaluate(_evaluate_ns(**{field: value}))
    assert message in str(err.value)


def test_the_envelope_threshold_refuses_a_bool(no_episodes: None) -> None:
    from agents.cli.envelope import run_envelope_command

    ns = argparse.Namespace(
        policy=["naive"], env=ENV, sea_states=[4], wind_speeds_kn=None, wind_directions_deg=None,
        episodes=1, seed=0, threshold=True, json=None, markdown=None, plot=None,
        backend="local", address=None, workers=1, resume=False, episode_seconds=None,
        quiet=True,
    )  # fmt: skip
    with pytest.raises(ValueError, match="--threshold: must be a number .*got True"):
        run_envelope_command(ns)
