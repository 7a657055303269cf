"""Learning curves of training runs: success rate against environment steps.

Reads the ``curve.jsonl`` of ``scripts/train_agent.py --curve-episodes N`` runs
(one per training seed, all on the same fixed evaluation seas), writes their
points to one JSON and one CSV, and draws the mean over runs with a min–max band. The
figure goes to ``--out``'s stem, the JSON and CSV to its twin under ``results/``
(``--out docs/rl/x`` writes ``docs/rl/x.png``, ``results/rl/x.json`` and ``.csv``).
Optionally runs the ``forecast`` scripted rule on the same seas as a reference
line (``--reference-rule forecast``).

Example (from the repository root)::

    python -m scripts.studies.learning_curves --runs runs/e2e_s0 runs/e2e_s1 runs/e2e_s2 \\
        --out docs/rl/learning_curves_landing_v1 --reference-rule forecast
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.figures import save_png
from agents.jsontext import json_text
from scripts._records import results_twin

__all__ = ["Args", "main", "read_curve"]


@dataclass
class Args:
    """Collect the learning curves of training runs into a figure, a JSON and a CSV."""

    runs: list[str] = field(default_factory=list)
    """Run folders of train_agent.py (curve.jsonl, train.json); A+B: B went on from A."""
    label: str = "PPO"
    """Legend label of the runs' recipe."""
    other_runs: list[str] = field(default_factory=list)
    """Run folders of a second recipe, drawn beside the first (optional)."""
    other_label: str = "PPO, other recipe"
    """Legend label of the second recipe."""
    out: str = "docs/rl/learning_curves_landing_v1"
    """Output stem: writes STEM.png (STEM.json and STEM.csv too, unless --data-out says where)."""
    data_out: str = ""
    """Stem of the JSON and CSV ("": --out's twin under results/ for an --out under docs/)."""
    title: str = "PPO from scratch, end-to-end, ShipLanding/Landing-v1 (300-s episodes)"
    """Figure title."""
    reference_rule: str | None = None
    """Scripted rule to run on the same seas as a reference line (e.g. forecast)."""
    reference_json: str | None = None
    """Read the reference from this JSON (written by an earlier --reference-rule run)."""


def read_curve(run: Path) -> dict[str, Any]:
    """One run's curve rows and its training record.

    ``A+B+…`` chains runs that went on from each other (``train_agent --init-from``
    a model of the run before, saved at one of A's curve points): A's points up to
    B's first one are kept, B's after it appended with its training wall time
    counted on from A's there, and the record is B's (the last link's) with
    ``chain`` listing every link."""
    links = str(run).split("+")
    if len(links) > 1:
        return _chain([read_curve(Path(link)) for link in links])
    rows = [json.loads(line) for line in (run / "curve.jsonl").read_text().splitlines() if line]
    if not rows:
        raise ValueError(f"{run}: curve.jsonl has no rows")
    meta = json.loads((run / "train.json").read_text()) if (run / "train.json").is_file() else {}
    return {"run": str(run), "seed": meta.get("seed"), "train": meta, "rows": rows}


def _chain(parts: list[dict[str, Any]]) -> dict[str, Any]:
    rows = list(parts[0]["rows"])
    for part in parts[1:]:
        if part["train"].get("init_from") is None:
            raise ValueError(f"runs: {part['run']} did not go on from a saved model (no init_from)")
        start = part["rows"][0]["agent_steps"]  # its first point: the model it went on from
        at = [r for r in rows if r["agent_steps"] == start]
        if not at:
            raise ValueError(
                f"runs: {part['run']} starts at step {start}, not a point of the run before"
            )
        rows = [r for r in rows if r["agent_steps"] <= start]
        wall = at[0]["train_wall_s"]
        later = [r for r in part["rows"] if r["agent_steps"] > start]
        rows += [{**r, "train_wall_s": r["train_wall_s"] + wall} for r in later]
    train = {**parts[-1]["train"], "chain": [p["run"] for p in parts]}
    train["chain_seeds"] = [p["seed"] for p in parts]
    run = "+".join(p["run"] for p in parts)
    # a chain is labelled by the seed it started from (later links may reseed)
    return {"run": run, "seed": parts[0]["seed"], "train": train, "rows": rows}


def _curve_seeds(curves: list[dict[str, Any]]) -> tuple[str, int, int]:
    """Env id, first seed and episodes of the curves' seas (the same for all runs)."""
    facts = set()
    for c in curves:
        cmd = c["train"].get("command", "")
        parts = cmd.split()
        seed = int(parts[parts.index("--curve-seed") + 1]) if "--curve-seed" in parts else 10_000
        facts.add((c["train"].get("env_id", ""), seed, int(c["rows"][0]["episodes"])))
    if len(facts) != 1:
        raise ValueError(f"runs: evaluated on different seas {sorted(facts)}")
    return facts.pop()


def _aligned(curves: list[dict[str, Any]], key: str) -> tuple[np.ndarray, np.ndarray]:
    """The points every run has (same control steps), in order, and their values."""
    common = set.intersection(*({r["control_steps"] for r in c["rows"]} for c in curves))
    if not common:
        raise ValueError("runs: the curves share no evaluation point (same --curve-freq?)")
    steps = np.array(sorted(common))
    vals = np.array(
        [[{r["control_steps"]: r[key] for r in c["rows"]}[s] for s in steps] for c in curves]
    )
    return steps, vals


def _group_plot(ax: Any, curves: list[dict[str, Any]], label: str, color: str) -> None:
    steps, succ = _aligned(curves, "success_rate")
    _, wall = _aligned(curves, "train_wall_s")
    x = steps / 1e6
    n = len(curves)
    minutes = wall.mean(0)[-1] / 60
    if n > 1:
        ax.fill_between(x, succ.min(0) * 100, succ.max(0) * 100, color=color, alpha=0.2)
    ax.plot(x, succ.mean(0) * 100, lw=2, color=color,
            label=f"{label}: {'mean, min–max of ' if n > 1 else ''}{n} seed{'s' * (n > 1)}, "
                  f"{minutes:.0f} min/run")  # fmt: skip
    if n > 1:
        for s in succ:
            ax.plot(x, s * 100, lw=0.6, alpha=0.5, color=color)


def plot(
    groups: list[tuple[str, list[dict[str, Any]]]], ref: dict[str, Any] | None, args: Args,
    path: Path,
) -> None:  # fmt: skip
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    for (label, curves), color in zip(groups, ("tab:blue", "tab:orange", "tab:green")):
        _group_plot(ax, curves, label, color)
    if ref is not None:
        ax.axhline(ref["success_rate"] * 100, color="k", ls="--", lw=1,
                   label=f"{ref['rule']} rule on the same seas")  # fmt: skip
    ax.axhline(80, color="grey", ls=":", lw=1, label="80 % target")
    ax.set_xlabel("environment control steps (30 Hz), millions")
    episodes = groups[0][1][0]["rows"][0]["episodes"]
    ax.set_ylabel(f"success rate on {episodes} fixed seas, %")
    ax.set_ylim(-2, 102)
    ax.set_title(args.title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="best")
    fig.tight_layout()
    save_png(fig, path, dpi=120)
    plt.close(fig)


def main(args: Args) -> Path:
    """Write STEM.png and the JSON and CSV of its data; return the figure's path."""
    if not args.runs:
        raise ValueError("runs: give at least one run folder")
    groups = [(args.label, [read_curve(Path(r)) for r in args.runs])]
    if args.other_runs:
        groups.append((args.other_label, [read_curve(Path(r)) for r in args.other_runs]))
    env_id, first, episodes = _curve_seeds([c for _, cs in groups for c in cs])
    ref = None
    if args.reference_json:
        ref = json.loads(Path(args.reference_json).read_text())
    elif args.reference_rule:
        from scripts.studies.curve_reference import reference

        ref = reference(args.reference_rule, env_id, first, episodes)
    stem = Path(args.out)
    stem.parent.mkdir(parents=True, exist_ok=True)
    data = Path(args.data_out) if args.data_out else results_twin(stem)
    data.parent.mkdir(parents=True, exist_ok=True)
    doc = {
        "env_id": env_id,
        "curve_seeds": [first, first + episodes - 1],
        "reference": ref,
        "recipes": [{"label": label, "runs": [{k: c[k] for k in ("run", "seed", "rows")} | {
            "command": c["train"].get("command"), "wall_time_s": c["train"].get("wall_time_s"),
            "notes": c["train"].get("notes"), "chain": c["train"].get("chain")} for c in cs]}
            for label, cs in groups],
    }  # fmt: skip
    data.with_suffix(".json").write_text(json_text(doc, indent=1))
    with data.with_suffix(".csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["recipe", "seed", "agent_steps", "control_steps", "train_wall_s",
                    "success_rate", "mean_return"])  # fmt: skip
        for label, cs in groups:
            for c in cs:
                for r in c["rows"]:
                    w.writerow([label, c["seed"], r["agent_steps"], r["control_steps"],
                                r["train_wall_s"], r["success_rate"],
                                round(r["mean_return"], 3)])  # fmt: skip
    png = stem.with_suffix(".png")
    plot(groups, ref, args, png)
    print(f"figure: {png}")
    return png


if __name__ == "__main__":
    main(tyro.cli(Args))
