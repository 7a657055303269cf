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

MUTATE = (
    "ship_landing_env/deck/rest.py",
    "ship_landing_env/envs/judge.py",
    "ship_landing_env/envs/securing.py",
    "ship_landing_env/envs/geometry.py",
    "agents/evaluation/scoring.py",
    "agents/evaluation/seeding.py",
    "agents/policies/scripted.py",
)
"""The modules mutated: every outcome, success rate and interval reported passes
through them."""
TESTS = (
    "tests/deck/test_rest.py",
    "tests/envs/test_judge.py",
    "tests/envs/test_securing.py",
    "tests/envs/test_gear.py",
    "tests/envs/test_geometry.py",
    "tests/agents/test_scoring.py",
    "tests/agents/test_seeding.py",
    "tests/agents/test_scripted_rules.py",
    "tests/agents/test_policies.py",
    "tests/agents/test_margin_warnings.py",
)
"""The tests run against each mutant (mutmut runs only those that reach the
mutated function, fastest first)."""
SOURCES = ("agents", "ship_landing_env")
COPY = ("agents", "assets", "predictors", "ship_landing_env", "tests", "pyproject.toml")

EQUIVALENT: dict[str, str] = {}
"""Mutant name → why it cannot change behaviour."""

_RESULT = re.compile(r"^\s*(\S+__mutmut_\d+): (\w+)", re.MULTILINE)


@dataclass
class Args:
    """Mutation pass (mutmut) over the modules that decide the scores."""

    only: tuple[str, ...] = ()
    """Mutate only these of :data:`MUTATE` (default: all)."""
    keep: bool = False
    """Keep the temporary copy (its path is printed)."""
    mutmut: str = str(Path(sys.executable).with_name("mutmut"))
    """The mutmut executable (mutmut >= 3)."""


def _setup_cfg(mutate: tuple[str, ...]) -> str:
    def lines(values: tuple[str, ...]) -> str:
        return "\n    ".join(values)

    return (
        "[mutmut]\n"
        f"source_paths={lines(SOURCES)}\n"
        f"only_mutate={lines(mutate)}\n"
        f"pytest_add_cli_args_test_selection={lines(TESTS)}\n"
        "also_copy=assets\n    predictors\n"
        "pytest_add_cli_args=-p\n    no:cacheprovider\n"
    )


def _copy_tree(dest: Path, mutate: tuple[str, ...]) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "mutants")
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    (dest / "setup.cfg").write_text(_setup_cfg(mutate))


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
    mutate = args.only or MUTATE
    work = Path(tempfile.mkdtemp(prefix="mutation_check_"))
    try:
        _copy_tree(work, mutate)
        print(f"mutating {len(mutate)} modules in {work} (mutmut shows its progress)", flush=True)
        run = subprocess.run([args.mutmut, "run"], cwd=work)  # its progress on the terminal
        if run.returncode != 0:
            print(f"mutmut run failed (exit {run.returncode})", file=sys.stderr)
            return 2
        res = subprocess.run(
            [args.mutmut, "results", "--all", "true"], cwd=work, capture_output=True, text=True
        )
        status = dict(_RESULT.findall(res.stdout))
        if not status:
            print(res.stdout, res.stderr, sep="\n", file=sys.stderr)
            return 2
        counts: dict[str, int] = {}
        for s in status.values():
            counts[s] = counts.get(s, 0) + 1
        alive = [m for m, s in status.items() if s != "killed" and m not in EQUIVALENT]
        for name in alive:
            shown = subprocess.run([args.mutmut, "show", name], cwd=work, capture_output=True)
            print(shown.stdout.decode(errors="replace"))
        per_file = {f: sum(1 for m in status if m.startswith(_module(f))) for f in mutate}
        print(
            f"mutants tried: {len(status)} ({', '.join(f'{f}: {n}' for f, n in per_file.items())})"
        )
        print("results: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
        print(f"equivalent (listed): {sum(1 for m in status if m in EQUIVALENT)}")
        print(f"not killed: {len(alive)}")
        if args.keep:
            print(f"copy kept at {work}")
        return 1 if alive else 0
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


def _module(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".") + "."


if __name__ == "__main__":
    import tyro

    main(tyro.cli(Args))
