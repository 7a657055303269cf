"""The difference of two policies' success rates with its Newcombe 95 % interval.

Reads the results files of ``ship-landing evaluate`` (one or several: the policies may
come from different runs on the same seed) and prints, for each env the two policies
share, both success rates and ``A − B`` with Newcombe's hybrid score interval
(:func:`agents.evaluation.scoring.newcombe_interval`)::

    python -m scripts.studies.policy_difference --json results/rl/a.json results/eval/b.json \
        --a vert_landing_irregular_v2 --b forecast
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tyro

from agents.cli.replay import load_results
from agents.evaluation.scoring import newcombe_interval

__all__ = ["Args", "differences", "main"]


@dataclass
class Args:
    """Print policy A's success rate minus policy B's, with its 95 % interval."""

    json: tuple[Path, ...] = ()
    """Results files of ship-landing evaluate (at least one)."""
    a: str = ""
    """Policy A (as named in the results' "policy" field)."""
    b: str = "forecast"
    """Policy B."""


def _rows(paths: tuple[Path, ...]) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for path in paths:
        doc = load_results(str(path))  # errors name --json and the file
        results = doc.get("results")
        if not isinstance(results, list):
            raise ValueError(f"--json: {path} has no 'results' list (not an evaluate file)")
        rows.extend({**r, "file": str(path)} for r in results)
    return rows


def differences(paths: tuple[Path, ...], a: str, b: str) -> list[dict[str, Any]]:
    """One entry per env where both policies were flown on the same seed."""
    rows = _rows(paths)
    out = []
    for ra in (r for r in rows if r["policy"] == a):
        for rb in (r for r in rows if r["policy"] == b and r["env"] == ra["env"]):
            if rb["seed"] != ra["seed"]:
                continue
            sa, na = int(ra["outcomes"]["success"]), int(ra["episodes"])
            sb, nb = int(rb["outcomes"]["success"]), int(rb["episodes"])
            d, lo, hi = newcombe_interval(sa, na, sb, nb)
            out.append({
                "env": ra["env"], "seed": ra["seed"], "a": a, "b": b,
                "a_success": f"{sa}/{na}", "b_success": f"{sb}/{nb}",
                "difference": d, "ci95": [lo, hi],
            })  # fmt: skip
    if not out:
        raise ValueError(f"a/b: no env where both {a!r} and {b!r} were flown on one seed")
    return out


def main(args: Args) -> list[dict[str, Any]]:
    if not args.json:
        raise ValueError("--json: name at least one results file of ship-landing evaluate")
    if not args.a or not args.b:
        raise ValueError("--a, --b: name the two policies (as in the results' policy field)")
    out = differences(args.json, args.a, args.b)
    for d in out:
        lo, hi = d["ci95"]
        print(
            f"{d['env']} seed {d['seed']}: {d['a']} {d['a_success']} − {d['b']} "
            f"{d['b_success']} = {100 * d['difference']:+.1f} points "
            f"(Newcombe 95 % {100 * lo:+.1f} to {100 * hi:+.1f})"
        )
    return out


if __name__ == "__main__":
    main(tyro.cli(Args))
