"""One argument style for every script (scripts/_cli.py), and every documented command parses.

Each script is ``@dataclass class Args`` with a docstring under each field, parsed
by tyro, a ``main(args: Args)``, and ``if __name__ == "__main__": main(tyro.cli(Args))``.
The commands that README.md, docs/ and the shipped policies record must still parse.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from scripts._cli import parse

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted(
    ".".join(p.relative_to(ROOT).with_suffix("").parts)
    for p in [*(ROOT / "scripts").glob("*.py"), *(ROOT / "scripts" / "studies").glob("*.py")]
    if not p.stem.startswith("_") and 'if __name__ == "__main__":' in p.read_text()
)
"""The modules with a command line: ``scripts.NAME`` and ``scripts.studies.NAME``."""
# `python -m scripts.name ...` (the one documented way; a study is scripts.studies.name)
# or `python scripts/name.py ...`, up to the end of the line, a closing backtick or a
# shell comment; not a placeholder (`scripts.NAME`, `scripts.studies.<name>`).
COMMAND = re.compile(
    r"python (?:-m (scripts(?:\.studies)?\.[a-z0-9_]+)(?![\w<]|\.[\w<])"
    r"|(scripts(?:/studies)?/[a-z0-9_]+)\.py)([^`#\n]*)"
)


def _path(module: str) -> Path:
    return ROOT.joinpath(*module.split(".")).with_suffix(".py")


def _class_args(tree: ast.Module) -> ast.ClassDef:
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Args"]
    return cls


def _docstring(node: ast.stmt | None) -> str | None:
    """The text of a string-literal statement, None for anything else."""
    if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
        return node.value.value if isinstance(node.value.value, str) else None
    return None


def test_scripts_are_found() -> None:
    assert {
        "scripts.benchmark",
        "scripts.train_agent",
        "scripts.reference_benchmark",
        "scripts.studies.train_forecaster",
    } <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_script_reads_the_one_way(name: str) -> None:
    tree = ast.parse(_path(name).read_text())
    cls = _class_args(tree)
    assert any(isinstance(d, ast.Name) and d.id == "dataclass" for d in cls.decorator_list)
    assert _docstring(cls.body[0]), "Args needs a class docstring (the --help description)"
    body = cls.body[1:]
    for i, node in enumerate(body):
        if isinstance(node, ast.AnnAssign):
            field = ast.unparse(node.target)
            doc = _docstring(body[i + 1] if i + 1 < len(body) else None)
            assert doc, f"{field}: no docstring"
            # tyro keeps the line breaks of an indented continuation line in --help
            assert "\n" not in doc, f"{field}: keep the field docstring on one line"
    (main,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    assert [ast.unparse(a.annotation) for a in main.args.args if a.annotation] == ["Args"]
    guard = tree.body[-1]
    assert isinstance(guard, ast.If) and ast.unparse(guard.test) == "__name__ == '__main__'"
    *imports, call = [ast.unparse(node) for node in guard.body]
    assert call == "main(tyro.cli(Args))" and imports in ([], ["import tyro"])


@pytest.mark.parametrize("name", SCRIPTS)
def test_help_lists_every_field_with_its_docstring(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    args_cls = importlib.import_module(name).Args
    with pytest.raises(SystemExit) as exc:
        parse(args_cls, ["--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for f in dataclasses.fields(args_cls):
        assert "--" + f.name.replace("_", "-") in text, f.name
    assert "(default: " in text
    assert parse(args_cls, []) == args_cls()  # every field has a default


def test_train_agent_runs_as_a_module_and_by_path() -> None:
    """``python -m scripts.train_agent`` is the documented way; the commands recorded
    with the shipped policies (``python scripts/train_agent.py``) still work."""
    for cmd in (["-m", "scripts.train_agent"], ["scripts/train_agent.py"]):
        out = subprocess.run(
            [sys.executable, *cmd, "--help"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
        assert "--bc-commit-prob" in out and "--no-progress" in out and "SB3 verbosity" in out


def _commands(text: str) -> list[tuple[str, list[str]]]:
    """(module, argv) of every script command in a text."""
    text = text.replace("\\\n", " ")  # shell line continuations
    return [(a or b.replace("/", "."), shlex.split(rest)) for a, b, rest in COMMAND.findall(text)]


def _as_run(module: str) -> str:
    """The script a shipped asset's recorded command ran: the command is kept as it was
    run, so a study recorded before it moved to ``scripts/studies/`` reads
    ``scripts.NAME`` there (README.md and docs/ name it by its module now)."""
    moved = "scripts.studies." + module.rpartition(".")[2]
    return moved if module not in SCRIPTS and moved in SCRIPTS else module


def _recorded(path: Path) -> str:
    """The text of a Markdown file, or the recorded ``command`` of a shipped asset's JSON."""
    if path.suffix == ".json":
        data = json.loads(path.read_text())
        return str(data.get("command", "")) if isinstance(data, dict) else ""
    return path.read_text()


PAGES = [ROOT / "README.md", ROOT / "scripts" / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
DOCUMENTED = [
    (str(path.relative_to(ROOT)), script, argv)
    for path in PAGES
    for script, argv in _commands(_recorded(path))
] + [
    (str(path.relative_to(ROOT)), _as_run(script), argv)
    for path in sorted((ROOT / "assets").glob("*/*.json"))
    for script, argv in _commands(_recorded(path))
]


def test_documented_commands_are_found() -> None:
    found = {(where, script) for where, script, _ in DOCUMENTED}
    assert ("README.md", "scripts.train_agent") in found
    assert ("README.md", "scripts.benchmark") in found
    assert ("README.md", "scripts.studies.hold_station") in found
    assert ("assets/policies/ppo_timing.json", "scripts.train_agent") in found
    # recorded as scripts.train_sea_forecaster, before the move
    assert ("assets/forecaster/lstm_sea.json", "scripts.studies.train_sea_forecaster") in found


def test_pages_name_each_script_where_it_is() -> None:
    """README.md, scripts/README.md and docs/ name a study ``scripts.studies.NAME``."""
    stale = sorted(
        f"{path.relative_to(ROOT)}: {script}"
        for path in PAGES
        for script, _ in _commands(_recorded(path))
        if script not in SCRIPTS
    )
    assert not stale, f"commands of scripts that are not there: {stale}"


@pytest.mark.parametrize(("where", "script", "argv"), DOCUMENTED)
def test_documented_command_parses(where: str, script: str, argv: list[str]) -> None:
    args_cls = importlib.import_module(script).Args
    args = parse(args_cls, argv)
    if script == "scripts.train_agent" and argv:
        from scripts.train_agent import _argv_of

        assert parse(args_cls, _argv_of(args)) == args


def test_shipped_policy_commands_keep_their_values() -> None:
    from scripts.train_agent import Args

    for name in ("ppo_timing", "ppo_landing"):
        meta = json.loads((ROOT / "assets" / "policies" / f"{name}.json").read_text())
        ((script, argv),) = _commands(meta["command"])
        args = parse(Args, argv)
        assert script == "scripts.train_agent" and args.seed == meta["seed"]
        assert args.progress is False and args.verbose == 1 and args.features == "touchdown"
        assert (args.n_steps, args.batch_size, args.learning_rate) == (1024, 256, 1e-5)
