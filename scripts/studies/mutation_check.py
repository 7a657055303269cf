"""Mutation pass over the code that decides every score (mutmut, in a copy): the
rest rules, the touchdown judge, the securing flight, the flight outcome, the
scoring, the episode seeds and the scripted rules (:data:`MUTATE`).

Copies the working tree (without ``.git``, ``.venv`` and build output) to a
temporary directory, writes a ``[mutmut]`` section there restricted to
:data:`MUTATE` and to the tests that judge them (:data:`TESTS`), runs ``mutmut
run`` (mutmut ≥ 3, ``pip install mutmut``), and prints every surviving mutant's
diff. The working tree is never modified.

Exit status: 0 when every mutant is killed (or listed in :data:`EQUIVALENT` with
the reason it cannot change behaviour), 1 otherwise. Results are in
``docs/mutation.md``.

    python -m scripts.studies.mutation_check            # about 30 minutes on 2 cores
    python -m scripts.studies.mutation_check --only ship_landing_env/envs/judge.py
    python -m scripts.studies.mutation_check --keep     # keep the copy (mutmut browse there)
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

MUTATE: dict[str, tuple[str, ...]] = {
    "ship_landing_env/deck/rest.py": ("tests/deck/test_rest.py",),
    "ship_landing_env/envs/judge.py": ("tests/envs/test_judge.py",),
    "ship_landing_env/envs/securing.py": ("tests/envs/test_securing.py", "tests/envs/test_gear.py"),
    "ship_landing_env/envs/geometry.py": (
        "tests/envs/test_geometry.py",
        "tests/envs/test_judge.py",
    ),
    "agents/evaluation/scoring.py": ("tests/agents/test_scoring.py",),
    "agents/evaluation/seeding.py": ("tests/agents/test_seeding.py",),
    "agents/policies/scripted.py": (
        "tests/agents/test_scripted_rules.py",
        "tests/agents/test_margin_warnings.py",
        "tests/agents/test_window_confirm.py",
    ),
    "agents/policies/window_setup.py": (
        "tests/agents/test_scripted_rules.py",
        "tests/agents/test_window_confirm.py",
    ),
}
"""The modules mutated, each with the tests run against its mutants (mutmut runs
only those that reach the mutated function, fastest first). Every outcome, success
rate, interval and episode seed reported passes through these modules. Each module
is its own mutmut run, so a mutant meets only its module's tests."""
SOURCES = ("agents", "ship_landing_env")
COPY = ("agents", "assets", "predictors", "ship_landing_env", "tests", "pyproject.toml")

_FIRST_WORD = (
    "SeedSequence.generate_state(n)[0] is the same word for every n >= 1: the words are "
    "drawn from the hashed pool one after another, so asking for more does not change "
    "the first"
)
EQUIVALENT: dict[str, str] = {
    "agents.evaluation.seeding.x_episode_seed__mutmut_12": _FIRST_WORD,
    "agents.evaluation.seeding.x_cell_seed__mutmut_27": _FIRST_WORD,
    "agents.policies.scripted.xǁScriptedPolicyǁpredict__mutmut_1": (
        "deterministic=False as predict's default: the argument is SB3's and is not read "
        "(the rules are deterministic)"
    ),
    "agents.policies.scripted.xǁScriptedPolicyǁact_decide_descend__mutmut_9": (
        "np.asarray(decision) without dtype=np.int64: a Python int is an int64 array already "
        "with NumPy >= 2 everywhere and with NumPy 1 on Linux and macOS, where the pass runs "
        "(the dtype stays for NumPy 1 on Windows, whose default int is int32)"
    ),
    "agents.policies.scripted.xǁScriptedPolicyǁact_decide_descend__mutmut_11": (
        "the same dtype removed by another operator"
    ),
    "agents.policies.scripted.x_landing_command__mutmut_15": (
        "lat >= max instead of lat > max: at lat == max the command is rescaled by max/lat "
        "= 1, which changes vx, vy by at most one float64 rounding, and the action is float32 "
        "(a float64 ulp is 2^-29 of a float32 one, lost in the cast unless it falls on a "
        "rounding tie)"
    ),
    "agents.policies.scripted.xǁScriptedPolicyǁ__init____mutmut_40": (
        "_window = '' instead of None for a rule without a window: only the window rules "
        "read it, and they set it"
    ),
    "agents.policies.scripted.xǁScriptedPolicyǁallows_landing__mutmut_32": (
        "early >= 0 instead of early > 0 in the window's start: at early == ±0.0 both "
        "branches give a zero start, and ±0.0 plus the forecast's age is the age"
    ),
    "agents.policies.window_setup.x_window_predictor_for__mutmut_26": (
        "a dt mismatch >= 1e-9 instead of > 1e-9: the forecasts' dt are 0.5 s and the "
        "difference is 0 or at least a forecaster's other dt, never exactly 1e-9"
    ),
}
"""Mutant name → why it cannot change behaviour (docs/mutation.md lists them)."""

DETECTED = ("killed", "timeout")
"""mutmut statuses of a mutant the tests caught: a failing test, or a run past mutmut's
time limit (15 times the test's own time, plus 1 s: the mutant loops forever, as
``n -= k`` → ``n += k`` in the securing loop does)."""

_RESULT = re.compile(r"^\s*(\S+__mutmut_\d+): (\w+)", re.MULTILINE)


@dataclass
class Args:
    """Mutation pass (mutmut) over the modules that decide the scores."""

    only: tuple[str, ...] = ()
    """Mutate only these modules of :data:`MUTATE` (default: all)."""
    keep: bool = False
    """Keep the temporary copy (its path is printed)."""
    mutmut: str = str(Path(sys.executable).with_name("mutmut"))
    """The mutmut executable (mutmut >= 3)."""


def _setup_cfg(module: str) -> str:
    def lines(values: tuple[str, ...]) -> str:
        return "\n    ".join(values)

    return (
        "[mutmut]\n"
        f"source_paths={lines(SOURCES)}\n"
        f"only_mutate={module}\n"
        f"pytest_add_cli_args_test_selection={lines(MUTATE[module])}\n"
        "also_copy=assets\n    predictors\n"
        "pytest_add_cli_args=-p\n    no:cacheprovider\n"
    )


def _copy_tree(dest: Path, module: str) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "mutants")
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    (dest / "setup.cfg").write_text(_setup_cfg(module))


def main(args: Args) -> int:
    """Run the pass; exits with status 1 if a mutant survives (2 if mutmut failed)."""
    code = _run(args)
    if code:
        raise SystemExit(code)
    return code


def _run(args: Args) -> int:
    unknown = sorted(set(args.only) - set(MUTATE))
    if unknown:
        print(f"--only: not a mutated module: {unknown} (one of {list(MUTATE)})", file=sys.stderr)
        return 2
    modules = args.only or tuple(MUTATE)
    rows: list[tuple[str, int, int, int, int, int]] = []
    alive_all = 0
    failed = []
    for module in modules:
        status = _run_module(args, module)
        if status is None:
            failed.append(module)
            continue
        killed = sum(1 for st in status.values() if st == "killed")
        timeouts = sum(1 for st in status.values() if st == "timeout")
        equivalent = sum(1 for m in status if m in EQUIVALENT)
        alive = [m for m, st in status.items() if st not in DETECTED and m not in EQUIVALENT]
        alive_all += len(alive)
        rows.append((module, len(status), killed, timeouts, len(alive), equivalent))
    print("\n| module | mutants | killed | timed out | not killed | equivalent (listed) |")
    print("|---|---:|---:|---:|---:|---:|")
    for module, *counts in rows:
        print(f"| `{module}` | " + " | ".join(str(c) for c in counts) + " |")
    totals = [sum(column) for column in zip(*(r[1:] for r in rows))] or [0] * 5
    print("| **total** | " + " | ".join(f"**{v}**" for v in totals) + " |")
    if failed:
        print(f"mutmut failed on: {', '.join(failed)}", file=sys.stderr)
        return 2
    return 1 if alive_all else 0


def _run_module(args: Args, module: str) -> dict[str, str] | None:
    """Mutate ``module`` in a fresh copy; its mutants' statuses (None if mutmut
    failed). Prints the diff of every mutant not killed and not listed."""
    work = Path(tempfile.mkdtemp(prefix="mutation_check_"))
    try:
        _copy_tree(work, module)
        print(f"{module}: mutating in {work} (mutmut shows its progress)", flush=True)
        run = subprocess.run([args.mutmut, "run"], cwd=work)  # its progress on the terminal
        if run.returncode != 0:
            print(f"{module}: mutmut run failed (exit {run.returncode})", file=sys.stderr)
            return None
        res = subprocess.run(
            [args.mutmut, "results", "--all", "true"], cwd=work, capture_output=True, text=True
        )
        status = dict(_RESULT.findall(res.stdout))
        if not status:
            print(res.stdout, res.stderr, sep="\n", file=sys.stderr)
            return None
        for name, st in status.items():
            if st not in DETECTED and name not in EQUIVALENT:
                shown = subprocess.run([args.mutmut, "show", name], cwd=work, capture_output=True)
                print(f"--- {name}: {st}")
                print(shown.stdout.decode(errors="replace"))
        if args.keep:
            print(f"{module}: copy kept at {work}")
        return status
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
