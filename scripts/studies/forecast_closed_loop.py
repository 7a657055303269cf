"""Closed loop: the ``forecast`` rule flown with each forecaster, beside the oracle.

    python -m scripts.studies.forecast_closed_loop

writes the table to ``docs/forecasters/closed_loop.md`` and its record to
``results/forecasters/closed_loop.json``.

For every env id and forecaster this runs ``ship-landing evaluate --policy forecast
--env ID --env-kwargs '{"forecaster": NAME}'`` on the same seeded episodes (episode
i of seed S is the same sea for every forecaster), plus ``--policy oracle`` once per
env; each run writes its own results JSON (with its provenance: commit, weight
hashes, arguments) under ``runs_dir``, and this script collects them into one
table. The rule's margins are the env id's frozen ones (tuned on seed 77 with the
env's default forecaster, ``python -m scripts.studies.tune_margins``), except where
:data:`agents.policies.scripted.FORECASTER_MARGINS` has margins tuned (also on
seed 77) for that forecaster on that id; the table marks those cells †.

Each forecaster in ``spread_forecasters`` is also flown with its spread in the
observation (``--env-kwargs '{"forecaster": NAME, "forecast_spread": true}'``),
where the rule takes the spread-aware margins
(:data:`agents.policies.scripted.SPREAD_MARGIN_TABLES`: rest along the mean and
along mean ± ``spread_z`` standard deviations, tuned on seed 77).

The env's default-forecaster row and the oracle row are not flown again when a
table in ``tables`` (the README's v1 tables in ``results/eval/v1/``) has them for the
same env, episode count and seed: those are the same episodes, and the env and
rule code has not changed since. Their JSONs record their own commit.

Seed 2026 is the reporting seed of the README's v1 tables: run once, after every
forecaster and margin is frozen.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import tyro

from agents.jsontext import json_text
from scripts._cli import argv_of

REPO = Path(__file__).resolve().parents[2]
SPREAD_SUFFIX = "+spread"
"""Row and file-name suffix of a forecaster flown with its spread in the observation."""


@dataclass
class Args:
    """Fly the forecast rule with each forecaster on the v1 Timing ids."""

    envs: tuple[str, ...] = ("ShipLanding/Timing-v1", "ShipLanding/TimingIrregular-v1")
    """env ids flown"""
    forecasters: tuple[str, ...] = (
        "lstm", "lstm_sea", "lstm_sea_long", "ar_long", "kalman", "linear_irregular",
        "lstm_ar_blend",
    )  # fmt: skip
    """forecasters (load_forecaster names) the rule is flown with"""
    spread_forecasters: tuple[str, ...] = ("lstm_sea_long", "ar_long", "lstm_sea", "lstm_ar_blend")
    """forecasters also flown with forecast_spread=True (the spread-aware rule)"""
    episodes: int = 500
    """episodes per env and forecaster"""
    seed: int = 2026
    """seed of the episode seeds (2026: the README's reporting seed)"""
    workers: int = 2
    """worker processes per run"""
    runs_dir: str = str(REPO / "results" / "forecasters" / "closed_loop")
    """one results JSON per (env, forecaster) goes here"""
    reuse: bool = True
    """skip a run whose JSON exists with the same episodes and seed"""
    tables: tuple[str, ...] = (
        str(REPO / "results" / "eval" / "v1" / "Timing-v1_results.json"),
        str(REPO / "results" / "eval" / "v1" / "TimingIrregular-v1_results.json"),
    )
    """README v1 tables whose forecast (default forecaster) and oracle rows are reused"""
    out_md: str = str(REPO / "docs" / "forecasters" / "closed_loop.md")
    """Markdown table ("" to skip)"""
    out_json: str = str(REPO / "results" / "forecasters" / "closed_loop.json")
    """collected JSON ("" to skip)"""
    env_kwargs: str = "{}"
    """JSON object of gym.make kwargs for every run, e.g. '{"wind": null}' (no table is reused)"""


def _slug(env_id: str) -> str:
    return env_id.split("/")[-1]


def default_forecaster(env_id: str) -> str:
    """The forecaster an env id flies when none is given."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401  (registers the ids)
    from ship_landing_env.envs.config import DEFAULT_FORECASTER

    return str(gym.spec(env_id).kwargs.get("forecaster", DEFAULT_FORECASTER))


def _from_tables(args: Args, env_id: str, policy: str) -> dict[str, Any] | None:
    """The ``policy`` row of a README table with this env, episode count and seed."""
    for path in args.tables:
        p = Path(path)
        if not p.is_file():
            continue
        res = json.loads(p.read_text())
        for r in res.get("results", []):
            same = (r["env"], r["episodes"], r["seed"]) == (env_id, args.episodes, args.seed)
            if res.get("complete") and same and r["policy"] == policy:
                return {**res, "results": [r], "source": str(p.relative_to(REPO))
                        if p.is_relative_to(REPO) else str(p)}  # fmt: skip
    return None


def extra_env_kwargs(args: Args) -> dict[str, Any]:
    """``args.env_kwargs`` as a dict; ``ValueError`` naming the field otherwise."""
    try:
        extra = json.loads(args.env_kwargs)
    except json.JSONDecodeError as exc:
        raise ValueError(f"env_kwargs: not valid JSON ({exc}): {args.env_kwargs!r}") from exc
    if not isinstance(extra, dict):
        raise ValueError(f"env_kwargs: expected a JSON object, got {args.env_kwargs!r}")
    for key in ("forecaster", "forecast_spread"):
        if key in extra:
            raise ValueError(f"env_kwargs: {key!r} is set per row by this script")
    return extra


def _run(
    args: Args,
    extra: dict[str, Any],
    env_id: str,
    policy: str,
    forecaster: str | None,
    spread: bool = False,
) -> dict[str, Any]:
    default = forecaster is None or forecaster == default_forecaster(env_id)
    if not spread and not extra and default:
        table = _from_tables(args, env_id, policy)
        if table is not None:
            return table
    name = (forecaster or "oracle") + (SPREAD_SUFFIX if spread else "")
    out = Path(args.runs_dir) / f"{_slug(env_id)}__{name}.json"
    if args.reuse and out.is_file():
        old = json.loads(out.read_text())
        prev = old.get("provenance", {}).get("arguments", {})
        if (
            old.get("complete", True)
            and prev.get("episodes") == args.episodes
            and prev.get("seed") == args.seed
        ):
            return old
    cmd = [sys.executable, "-m", "agents.cli", "evaluate", "--policy", policy, "--env", env_id]
    cmd += ["--episodes", str(args.episodes), "--seed", str(args.seed)]
    cmd += ["--workers", str(args.workers), "--json", str(out)]
    kwargs: dict[str, Any] = dict(extra)
    if forecaster is not None:
        kwargs["forecaster"] = forecaster
        if spread:
            kwargs["forecast_spread"] = True
    if kwargs:
        cmd += ["--env-kwargs", json.dumps(kwargs)]
    out.parent.mkdir(parents=True, exist_ok=True)
    print("$", " ".join(cmd[1:]), flush=True)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    subprocess.run(cmd, check=True, cwd=REPO, env=env)
    return json.loads(out.read_text())


def main(args: Args) -> dict[str, Any]:
    """Run (or reuse) every evaluation and write the collected table."""
    extra = extra_env_kwargs(args)  # a bad value fails before any run
    rows: dict[str, dict[str, Any]] = {}
    for env_id in args.envs:
        rows[env_id] = {}
        for fc in args.forecasters:
            rows[env_id][fc] = _summary(_run(args, extra, env_id, "forecast", fc))
        for fc in args.spread_forecasters:
            rows[env_id][fc + SPREAD_SUFFIX] = _summary(
                _run(args, extra, env_id, "forecast", fc, True)
            )
        rows[env_id]["oracle"] = _summary(_run(args, extra, env_id, "oracle", None))
    result = {"args": asdict(args), "results": rows}
    if args.out_json:
        Path(args.out_json).write_text(json_text(result))
    md = to_markdown(result)
    if args.out_md:
        Path(args.out_md).write_text(md)
    print(md)
    return result


def _summary(res: dict[str, Any]) -> dict[str, Any]:
    """Success rate, its interval and the outcome counts of a one-policy evaluate JSON."""
    if not res.get("complete", False) or len(res["results"]) != 1:
        raise ValueError("evaluate JSON: expected one complete policy/env result")
    (r,) = res["results"]
    prov = res.get("provenance", {})
    return {
        "success_rate": r["success_rate"],
        "ci95": r.get("success_ci95"),
        "episodes": r["episodes"],
        "outcomes": r.get("outcomes", {}),
        "commit": prov.get("commit"),
        "uncommitted_changes": prov.get("uncommitted_changes"),
        "source": res.get("source", "closed_loop/"),
    }


def _rel(value: Any) -> str:
    """A path under the repository as written from its root; anything else as is."""
    p = Path(str(value))
    return str(p.relative_to(REPO)) if p.is_absolute() and p.is_relative_to(REPO) else str(value)


def command_line(a: dict[str, Any]) -> str:
    """The command that gives these arguments (``asdict(Args)``, or as read back from
    the JSON): the script and its non-default options, paths from the repository root."""
    names = {f.name for f in fields(Args)}
    given: dict[str, Any] = {
        k: tuple(v) if isinstance(v, list) else v for k, v in a.items() if k in names
    }
    args = Args(**given)
    return " ".join(
        [
            "python -m scripts.studies.forecast_closed_loop",
            *map(shlex.quote, map(_rel, argv_of(args))),
        ]
    )


def to_markdown(result: dict[str, Any]) -> str:
    a = result["args"]
    lines = [
        "# The forecast rule with each forecaster (closed loop)",
        "",
        f"{a['episodes']} episodes per env and forecaster, seed {a['seed']} (the same seas for "
        "every row); the rule's frozen margins, or † its margins tuned for that forecaster "
        "on that id (`FORECASTER_MARGINS`, seed 77); spread-aware rows: the env passes the "
        "forecast's spread and the rule takes `SPREAD_MARGIN_TABLES`. "
        f"Command: `{command_line(a)}`. "
        f"Per-run JSONs (with provenance) are in `{_rel(a.get('runs_dir', Args().runs_dir))}/`; "
        "rows marked * are the README's v1 tables (`results/eval/v1/`, the same episodes, the "
        "env's default forecaster).",
    ]
    if a.get("env_kwargs", "{}") != "{}":
        lines[-1] += f" Every run is built with `{a['env_kwargs']}` as well."
    lines += [
        "",
        "| forecaster | " + " | ".join(_slug(e) for e in result["results"]) + " |",
        "|---|" + "---|" * len(result["results"]),
    ]
    from agents.policies.scripted import FORECASTER_MARGINS

    names = list(next(iter(result["results"].values())))
    for name in names:
        cells = []
        for env_id, env_rows in result["results"].items():
            r = env_rows[name]
            ci = r.get("ci95")
            ci_s = f" ({100 * ci[0]:.1f}–{100 * ci[1]:.1f})" if ci else ""
            # the v1 tables' JSONs, read from results/ (from docs/ before they moved there)
            star = "*" if r.get("source", "").startswith(("results/eval", "docs/eval")) else ""
            star += "†" if (env_id, name) in FORECASTER_MARGINS else ""
            cells.append(f"{100 * r['success_rate']:.1f} %{star}{ci_s}")
        if name == "oracle":
            label = "oracle (true future; the bound)"
        elif name.endswith(SPREAD_SUFFIX):
            label = f"forecast, spread-aware + `{name.removesuffix(SPREAD_SUFFIX)}`"
        else:
            label = f"forecast + `{name}`"
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main(tyro.cli(Args))
