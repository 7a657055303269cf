"""Mutation pass over the touchdown judge and the rest rules (mutmut, in a copy).

Copies the working tree (without ``.git``, ``.venv`` and build output) to a
temporary directory, writes a ``[mutmut]`` section there restricted to
``ship_landing_env/deck/rest.py`` and ``ship_landing_env/envs/judge.py`` and to the
tests that judge them, runs ``mutmut run`` (mutmut ≥ 3, ``pip install mutmut``),
and prints every surviving mutant's diff. The working tree is never modified.

Exit status: 0 when every mutant is killed (or listed in :data:`EQUIVALENT` with
the reason it cannot change behaviour), 1 otherwise. Results are in
``docs/mutation.md``.

    python -m scripts.studies.mutation_check            # 1-4 minutes on 2 cores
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

MUTATE = ("ship_landing_env/deck/rest.py", "ship_landing_env/envs/judge.py")
TESTS = ("tests/deck/test_rest.py", "tests/envs/test_judge.py")
COPY = ("agents", "assets", "predictors", "ship_landing_env", "tests", "pyproject.toml")

EQUIVALENT: dict[str, str] = {}
"""Mutant name → why it cannot change behaviour (none at present)."""

_RESULT = re.compile(r"^\s*(\S+__mutmut_\d+): (\w+)", re.MULTILINE)


@dataclass
class Args:
    """Mutation pass (mutmut) over ship_landing_env/deck/rest.py and envs/judge.py."""

    keep: bool = False
    """Keep the temporary copy (its path is printed)."""
    mutmut: str = str(Path(sys.executable).with_name("mutmut"))
    """The mutmut executable (mutmut >= 3)."""


def _setup_cfg() -> str:
    def lines(values: tuple[str, ...]) -> str:
        return "\n    ".join(values)

    return (
        "[mutmut]\n"
        "source_paths=ship_landing_env\n"
        f"only_mutate={lines(MUTATE)}\n"
        f"pytest_add_cli_args_test_selection={lines(TESTS)}\n"
        "also_copy=agents\n    assets\n    predictors\n"
        "pytest_add_cli_args=-p\n    no:cacheprovider\n"
    )


def _copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache", "mutants")
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    (dest / "setup.cfg").write_text(_setup_cfg())


def main(args: Args) -> int:
    """Run the pass; exits with status 1 if a mutant survives (2 if mutmut failed)."""
    code = _run(args)
    if code:
        raise SystemExit(code)
    return code


def _run(args: Args) -> int:
    work = Path(tempfile.mkdtemp(prefix="mutation_check_"))
    try:
        _copy_tree(work)
        run = subprocess.run([args.mutmut, "run"], cwd=work, capture_output=True, text=True)
        if run.returncode != 0:
            print(run.stdout[-2000:], run.stderr[-4000:], sep="\n", file=sys.stderr)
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
        per_file = {f: sum(1 for m in status if m.startswith(_module(f))) for f in MUTATE}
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
