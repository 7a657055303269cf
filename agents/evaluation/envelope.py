"""The operating envelope of landing policies: success over a grid of sea states
and winds, in the manner of a Ship Helicopter Operating Limits
(SHOL) diagram.

The grid's cells are sea state × wind speed × wind direction, or sea states
alone when no wind axes are given. Each cell is one set of env keyword arguments
(:func:`cell_env_kwargs`): ``sea_options={"sea_state": s}`` merged with the id's
registered sea options, and ``wind={"speed_kn": v, "direction_deg": d}`` merged
with the id's registered wind options (turbulence, airwake). The wind axes are
those of the env's ``wind`` option (:class:`ship_landing_env.sim.wind.WindSpec`):
the true wind's speed and the direction it comes from, relative to the bow,
positive to port; the wind over the deck adds the ship's speed, which the
irregular sea draws per episode.

**Seeds.** Episode ``i`` of cell ``c`` in an envelope seeded ``S`` resets with
:func:`envelope_episode_seed` ``(S, c, i)``: :func:`agents.evaluation.run.episode_seed`
of the cell's seed (:func:`cell_seed`, drawn from ``S`` and the cell's
coordinates) and ``i``. It does not depend on the policy, so every policy meets
the same seas in a cell and policies compare cell by cell; nor on the rest of the
grid, so a grid extended on ``--resume`` keeps the episodes of the cells it
already had; nor on the backend or the number of workers.

A cell is **accepted** when its success rate reaches the threshold (90 % by
default); the boundary of the accepted cells is the envelope drawn on the polar
plots (:func:`plot_polar`, :func:`plot_overview`; drawn by :mod:`agents.evaluation.plots`,
importable from here too). Episodes run on a backend of
:mod:`agents.evaluation.backends` (local processes or Ray tasks), one episode
per job, so an interrupted run keeps every finished episode.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluation.backends import Backend
from agents.evaluation.grid import (
    Cell,
    Grid,
    cell_env_kwargs,
    cell_seed,
    cell_spec,
    check_wind_supported,
    envelope_episode_seed,
    grid_coordinate,
    sea_family,
)
from agents.evaluation.plots import boundary_edges, plot_files, plot_overview, plot_polar
from agents.evaluation.provenance import provenance
from agents.evaluation.run import EvalSpec, EvaluationFailed, EvaluationInterrupted, run_specs
from agents.evaluation.scoring import EpisodeResult, summarize
from agents.jsontext import json_text, write_text_replacing
from ship_landing_env.validation import check_integer, check_number

__all__ = [
    "DEFAULT_THRESHOLD",
    "Cell",
    "Envelope",
    "EnvelopeConfig",
    "EvaluationFailed",
    "EvaluationInterrupted",
    "Grid",
    "accepted",
    "boundary_edges",
    "cell_env_kwargs",
    "cell_seed",
    "check_wind_supported",
    "envelope_episode_seed",
    "load_previous",
    "plot_files",
    "plot_overview",
    "plot_polar",
    "run_envelope",
    "sea_family",
]

DEFAULT_THRESHOLD = 0.9
"""The acceptance threshold of a cell's success rate."""
SEEDING = 1
"""Version of the seed derivation, recorded in the JSON (a resume checks it)."""
_KIND = "ship-landing envelope"


@dataclass(frozen=True)
class EnvelopeConfig:
    """What an envelope is computed from (all of it recorded in the JSON)."""

    env_id: str
    policies: tuple[str, ...]
    grid: Grid
    episodes: int
    seed: int
    threshold: float = DEFAULT_THRESHOLD
    episode_seconds: float | None = None

    def __post_init__(self) -> None:
        if not self.policies:
            raise ValueError("--policy: give at least one")
        if len(set(self.policies)) != len(self.policies):
            raise ValueError("--policy: each policy once")
        if not 0.0 < self.threshold <= 1.0:
            raise ValueError(f"--threshold: must be in (0, 1], got {self.threshold!r}")
        if self.episodes < 1:
            raise ValueError(f"--episodes: must be >= 1, got {self.episodes}")

    def same_episodes(self) -> dict[str, Any]:
        """The settings that decide a cell's episodes (a resume must match them)."""
        return {
            "env": self.env_id,
            "episodes": self.episodes,
            "seed": self.seed,
            "episode_seconds": self.episode_seconds,
            "seeding": SEEDING,
        }


def accepted(summary: Mapping[str, Any], threshold: float) -> bool:
    """Whether a cell's success rate reaches ``threshold`` (a rate equal to it counts)."""
    return float(summary["success_rate"]) >= threshold - 1e-12


def _cleared(summary: Mapping[str, Any], threshold: float) -> bool:
    """Whether the Wilson 95 % lower bound reaches ``threshold``."""
    return float(summary["success_ci95"][0]) >= threshold - 1e-12


def _summary_json(results: Sequence[EpisodeResult], policy: str, cfg: EnvelopeConfig) -> dict:
    ordered = sorted(results, key=lambda r: r.episode)
    s = summarize(ordered, policy, cfg.env_id, sea_family(cfg.env_id), cfg.seed)
    d = s.to_json()
    d["complete"] = s.episodes == cfg.episodes
    d["seas_without_usable_rest"] = s.seas_without_usable_rest
    d["records"] = [r.record() for r in ordered]
    return d


@dataclass
class Envelope:
    """An envelope's scores: per cell and policy, the :func:`summarize` JSON entry
    (success rate, Wilson interval, outcome counts, touchdown statistics) plus
    ``complete`` (all episodes ran) and ``seas_without_usable_rest``."""

    config: EnvelopeConfig
    cells: list[Cell]
    scores: dict[tuple[int, str], dict[str, Any]] = field(default_factory=dict)
    complete: bool = True
    wall_s: float = 0.0
    episodes_run: int = 0

    def score(self, cell: Cell, policy: str) -> dict[str, Any] | None:
        """The complete score of ``cell`` and ``policy``, or None."""
        s = self.scores.get((cell.index, policy))
        return s if s is not None and s.get("complete") else None

    def to_json(self) -> dict[str, Any]:
        cfg = self.config
        cells = []
        for c in self.cells:
            res = {p: self.scores[c.index, p] for p in cfg.policies if (c.index, p) in self.scores}
            cells.append(
                {
                    "sea_state": c.sea_state,
                    "wind_speed_kn": c.wind_speed_kn,
                    "wind_direction_deg": c.wind_direction_deg,
                    "seed": cell_seed(cfg.seed, c),
                    "results": res,
                }
            )
        return {
            "kind": _KIND,
            "complete": bool(self.complete),
            **cfg.same_episodes(),
            "policies": list(cfg.policies),
            "threshold": cfg.threshold,
            "grid": cfg.grid.to_json(),
            "table": self.table_rows(),
            "cells": cells,
            "provenance": provenance(cfg.policies),
        }

    def write_json(self, path: Path | str) -> Path:
        """Write :meth:`to_json` (to a temporary name, then renamed; only a regular
        file is replaced: :func:`agents.jsontext.write_text_replacing`)."""
        return write_text_replacing(path, json_text(self.to_json()))

    def table_rows(self) -> list[dict[str, Any]]:
        """Per sea state and policy: cells scored, cells accepted (rate ≥ threshold),
        cells cleared (Wilson 95 % lower bound ≥ threshold), mean success."""
        cfg = self.config
        rows = []
        for s in cfg.grid.sea_states:
            in_state = [c for c in self.cells if c.sea_state == s]
            for p in cfg.policies:
                got = [x for x in (self.score(c, p) for c in in_state) if x is not None]
                n_acc = sum(accepted(x, cfg.threshold) for x in got)
                rows.append(
                    {
                        "sea_state": s,
                        "policy": p,
                        "cells": len(in_state),
                        "cells_scored": len(got),
                        "cells_accepted": n_acc,
                        "fraction_accepted": n_acc / len(got) if got else None,
                        "cells_cleared_95": sum(_cleared(x, cfg.threshold) for x in got),
                        "mean_success": (
                            float(np.mean([x["success_rate"] for x in got])) if got else None
                        ),
                    }
                )
        return rows

    def format_table(self) -> str:
        """The sea-state × policy table (Markdown)."""
        thr = f"{100 * self.config.threshold:g} %"
        head = (
            f"| sea state | policy | cells | success ≥ {thr} | Wilson lower bound ≥ {thr} "
            "| mean success |\n|---:|---|---:|---:|---:|---:|\n"
        )
        lines = []
        for r in self.table_rows():
            n = r["cells_scored"]
            scored = f"{n}" if n == r["cells"] else f"{n} of {r['cells']}"
            if n:
                acc = f"{r['cells_accepted']} ({100 * r['fraction_accepted']:.0f} %)"
                clr = f"{r['cells_cleared_95']} ({100 * r['cells_cleared_95'] / n:.0f} %)"
                mean = f"{100 * r['mean_success']:.1f} %"
            else:
                acc = clr = mean = "–"
            head_cells = f"| {r['sea_state']} | {r['policy']} | {scored} "
            lines.append(head_cells + f"| {acc} | {clr} | {mean} |")
        return head + "\n".join(lines)

    def rates(self, policy: str, sea_state: int) -> np.ndarray:
        """Success rates of one policy and sea state as [direction, speed] (NaN:
        not scored); a grid without wind gives a 1 × 1 array."""
        g = self.config.grid
        dirs = g.wind_directions_deg or (None,)
        speeds = g.wind_speeds_kn or (None,)
        out = np.full((len(dirs), len(speeds)), np.nan)
        for c in self.cells:
            if c.sea_state != sea_state:
                continue
            s = self.score(c, policy)
            if s is not None:
                out[dirs.index(c.wind_direction_deg), speeds.index(c.wind_speed_kn)] = s[
                    "success_rate"
                ]
        return out


def _resume_error(path: Path, field: str, problem: str) -> ValueError:
    return ValueError(f"--resume: {path}: {field}: {problem}")


def _resume_number(path: Path, field: str, value: Any, lo: float, hi: float) -> float:
    """``value`` as a number in ``[lo, hi]`` by the package's one number rule (no
    bools, no strings), else ``ValueError`` naming ``--resume``, the file and the field."""
    try:
        return check_number(field, value, lo, hi)
    except ValueError as err:
        raise ValueError(f"--resume: {path}: {err}") from None


def _resume_integer(path: Path, field: str, value: Any, lo: int, hi: int | None = None) -> int:
    try:
        return check_integer(field, value, lo, hi)
    except ValueError as err:
        raise ValueError(f"--resume: {path}: {err}") from None


def _check_score(path: Path, field: str, s: Any, episodes: int) -> None:
    """A complete cell-policy score of a resume file: the fields the table, the
    plots and a rewrite of the file read, each of the right type and range."""
    for key in ("success_rate", "success_ci95", "outcomes"):
        if key not in s:
            raise _resume_error(path, f"{field}.{key}", "missing")
    rate = _resume_number(path, f"{field}.success_rate", s["success_rate"], 0.0, 1.0)
    outcomes = s["outcomes"]
    if not isinstance(outcomes, dict) or not all(isinstance(k, str) for k in outcomes):
        raise _resume_error(path, f"{field}.outcomes", "must be an object of outcome counts")
    counts = [
        _resume_integer(path, f"{field}.outcomes[{k!r}]", v, 0, episodes)
        for k, v in outcomes.items()
    ]
    if sum(counts) != episodes:
        raise _resume_error(
            path,
            f"{field}.outcomes",
            f"the counts add up to {sum(counts)}, not {episodes} episodes",
        )
    wins = outcomes.get("success", round(rate * episodes))
    if abs(rate * episodes - wins) > 1e-6:
        raise _resume_error(
            path,
            f"{field}.success_rate",
            f"{rate!r} is not {wins} successes of {episodes} episodes",
        )
    ci = s["success_ci95"]
    if not isinstance(ci, list) or len(ci) != 2:
        raise _resume_error(path, f"{field}.success_ci95", f"must be [low, high], got {ci!r}")
    lo, hi = (
        _resume_number(path, f"{field}.success_ci95[{k}]", v, 0.0, 1.0) for k, v in enumerate(ci)
    )
    if not lo - 1e-9 <= rate <= hi + 1e-9:
        raise _resume_error(
            path, f"{field}.success_ci95", f"{ci!r} does not hold the success rate {rate!r}"
        )


def _check_settings(path: Path, doc: dict[str, Any], cfg: EnvelopeConfig) -> None:
    """The settings that decide the episodes: present, of the right type, and
    those of ``cfg``."""
    flags = {"env": "--env", "episodes": "--episodes", "seed": "--seed"}
    flags.update(episode_seconds="--episode-seconds", seeding="the seeding version")
    for k, want in cfg.same_episodes().items():
        if k not in doc:
            raise _resume_error(path, k, "missing")
        got = doc[k]
        if k == "env" and not isinstance(got, str):
            raise _resume_error(path, k, f"must be an env id, got {got!r}")
        if k in ("episodes", "seed", "seeding"):
            _resume_integer(path, k, got, 0)  # True is not 1 here
        if k == "episode_seconds" and got is not None:
            _resume_number(path, k, got, 0.0, math.inf)
        if got != want:
            raise ValueError(
                f"--resume: {path} was computed with {flags[k]} {got!r}, not {want!r}; "
                "give the same settings, or another --json"
            )


def _cell_key(path: Path, field: str, c: Any) -> tuple[int, float | None, float | None]:
    """The coordinates of cell ``c`` of a resume file, checked."""
    if not isinstance(c, dict):
        raise _resume_error(path, field, "must be an object")
    if "sea_state" not in c:
        raise _resume_error(path, f"{field}.sea_state", "missing")
    state = _resume_integer(path, f"{field}.sea_state", c["sea_state"], 2, 8)
    speed, direction = c.get("wind_speed_kn"), c.get("wind_direction_deg")
    if (speed is None) != (direction is None):
        raise _resume_error(
            path, field, "wind_speed_kn and wind_direction_deg: give both, or neither"
        )
    if speed is None or direction is None:
        return (state, None, None)
    speed = _resume_number(path, f"{field}.wind_speed_kn", speed, 0.0, math.inf)
    direction = _resume_number(path, f"{field}.wind_direction_deg", direction, 0.0, 360.0)
    return (state, grid_coordinate(speed), grid_coordinate(direction))


def _complete_scores(path: Path, field: str, c: dict[str, Any], episodes: int) -> dict[str, dict]:
    """The complete scores of cell ``c`` of a resume file, by policy, checked."""
    results = c.get("results") or {}
    if not isinstance(results, dict):
        raise _resume_error(path, f"{field}.results", "must be an object keyed by policy")
    out = {}
    for p, score in results.items():
        where = f"{field}.results[{p!r}]"
        if not isinstance(score, dict):
            raise _resume_error(path, where, "must be an object")
        complete = score.get("complete")
        if not isinstance(complete, bool):
            raise _resume_error(
                path, f"{where}.complete", f"must be true or false, got {complete!r}"
            )
        if "episodes" not in score:
            raise _resume_error(path, f"{where}.episodes", "missing")
        n = _resume_integer(path, f"{where}.episodes", score["episodes"], 0, episodes)
        if complete and n == episodes:
            _check_score(path, where, score, n)
            out[p] = score
    return out


def load_previous(path: Path | str, cfg: EnvelopeConfig) -> dict[tuple[Any, ...], dict]:
    """The complete cell-policy scores of an envelope JSON written with the same
    episode settings as ``cfg``, keyed ``(sea_state, speed, direction, policy)``.
    ``ValueError`` naming ``--resume``, the file and the field when the file is
    not such an envelope, was written with other settings, or was edited into
    something the envelope would not write (a missing key, a wrong type, a rate
    outside [0, 1], outcome counts that do not add up, a cell given twice)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"--resume: cannot read {path}: {err}") from None
    if not isinstance(doc, dict) or doc.get("kind") != _KIND:
        raise ValueError(f"--resume: {path} is not a ship-landing envelope JSON")
    _check_settings(path, doc, cfg)
    cells = doc.get("cells", [])
    if not isinstance(cells, list):
        raise _resume_error(path, "cells", f"must be a list of cells, got {type(cells).__name__}")
    out: dict[tuple[Any, ...], dict] = {}
    seen: dict[tuple[Any, ...], int] = {}
    for i, c in enumerate(cells):
        key = _cell_key(path, f"cells[{i}]", c)
        if key in seen:
            raise _resume_error(path, f"cells[{i}]", f"the same cell as cells[{seen[key]}] {key}")
        seen[key] = i
        for p, score in _complete_scores(path, f"cells[{i}]", c, cfg.episodes).items():
            out[key + (p,)] = score
    return out


def _pending(
    cfg: EnvelopeConfig, env: Envelope, previous: Mapping[tuple[Any, ...], dict]
) -> tuple[list[tuple[int, str]], list[EvalSpec], list[int]]:
    """The cell-policy pairs not in ``previous`` (those are copied into ``env``),
    cell by cell, with their specs and the cells' seeds."""
    keys: list[tuple[int, str]] = []
    specs: list[EvalSpec] = []
    seeds: list[int] = []
    for c in env.cells:
        for p in cfg.policies:
            if (*c.key, p) in previous:
                env.scores[c.index, p] = dict(previous[c.key + (p,)])
                continue
            keys.append((c.index, p))
            specs.append(cell_spec(cfg.env_id, p, c, cfg.episode_seconds))
            seeds.append(cell_seed(cfg.seed, c))
    return keys, specs, seeds


def run_envelope(
    cfg: EnvelopeConfig,
    backend: Backend | None = None,
    previous: Mapping[tuple[Any, ...], dict] | None = None,
    progress: bool = True,
    checkpoint: Callable[[Envelope], None] | None = None,
    checkpoint_every_s: float = 30.0,
) -> Envelope:
    """Score every cell and policy of ``cfg`` on ``backend`` (default: one local
    worker), with the runner of ``evaluate`` (:func:`agents.evaluation.run.run_specs`:
    one :class:`EvalSpec` per cell and policy, seeded by its cell). Pairs found in
    ``previous`` (:func:`load_previous`) are not run again. ``checkpoint(envelope)``
    is called, at most every ``checkpoint_every_s``, when a cell is finished.
    Raises :class:`EvaluationInterrupted` on Ctrl-C or SIGTERM, and
    :class:`~agents.evaluation.run.EvaluationFailed` when an episode fails, each
    with ``partial`` the :class:`Envelope` of what finished (``complete`` false)."""
    cells = cfg.grid.cells()
    env = Envelope(cfg, cells, complete=False)
    keys, specs, seeds = _pending(cfg, env, previous or {})
    results: dict[tuple[int, str], list[EpisodeResult]] = {}
    left: dict[int, int] = {}
    for cell_index, _ in keys:
        left[cell_index] = left.get(cell_index, 0) + cfg.episodes
    done_cells = len(cells) - len(left)
    last = time.monotonic()
    t0 = time.perf_counter()

    def score(key: tuple[int, str]) -> None:
        env.scores[key] = _summary_json(results[key], key[1], cfg)

    def take(j: int, res: EpisodeResult) -> None:
        nonlocal done_cells, last
        key = keys[j]
        results.setdefault(key, []).append(res)
        env.episodes_run += 1
        if len(results[key]) == cfg.episodes:
            score(key)
        left[key[0]] -= 1
        if left[key[0]] == 0:
            done_cells += 1
            if checkpoint is not None and time.monotonic() - last >= checkpoint_every_s:
                env.wall_s = time.perf_counter() - t0
                checkpoint(env)
                last = time.monotonic()

    desc = f"envelope ({len(cells)} cells, {len(cells) - len(left)} done before)"

    def partial() -> Envelope:
        for key in results:
            if key not in env.scores:
                score(key)
        env.wall_s = time.perf_counter() - t0
        return env

    try:
        run_specs(specs, cfg.episodes, seeds, backend, (), progress, take, desc=desc)
    except EvaluationInterrupted as stop:
        raise EvaluationInterrupted(partial(), "envelope", stop.exit_status) from None
    except EvaluationFailed as failed:
        raise EvaluationFailed(partial(), failed.message) from failed
    env.complete = True
    env.wall_s = time.perf_counter() - t0
    return env
