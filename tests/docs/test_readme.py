"""The README is true: its ids table is what the environments say, every figure of its
results summary is the one in the results file it links, and its Python examples run."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
MAX_LINES = 400


def _text() -> str:
    return README.read_text(encoding="utf-8")


def test_the_readme_is_a_guide_of_at_most_400_lines() -> None:
    n = len(_text().splitlines())
    assert n <= MAX_LINES, (
        f"README.md has {n} lines (at most {MAX_LINES}: research detail goes to docs/)"
    )


def test_the_ids_table_is_what_ship_landing_list_prints() -> None:
    from agents.cli.listing import ids_markdown

    table = ids_markdown()
    assert table in _text(), (
        "README's ids table differs from `ship-landing list --markdown`:\n" + table
    )


def _summary_rows() -> list[tuple[str, str, str, str]]:
    """(env, policy, success text, linked file) of the README's results summary."""
    row = re.compile(
        r"^\| `(?P<env>[\w-]+)` \| `(?P<policy>[\w.-]+)` \| (?P<rate>[\d.]+) % \| \d+ \| "
        r"\[[^]]+\]\((?P<file>results/[^)]+\.json)\) \|$"
    )
    return [
        (m["env"], m["policy"], m["rate"], m["file"])
        for line in _text().splitlines()
        if (m := row.match(line))
    ]


def test_the_summary_has_rows() -> None:
    assert len(_summary_rows()) >= 10


@pytest.mark.parametrize("env,policy,rate,file", _summary_rows())
def test_each_summary_figure_is_the_one_in_its_results_file(
    env: str, policy: str, rate: str, file: str
) -> None:
    data = json.loads((ROOT / file).read_text(encoding="utf-8"))
    env_id = f"ShipLanding/{env}"
    results = [r for r in data["results"] if r["env"] == env_id]
    named = [r for r in results if r["policy"] == policy]
    # an agent evaluated from its file before it was shipped is recorded by its path
    chosen = named or (results if len(results) == 1 else [])
    assert len(chosen) == 1, f"{file}: no single result for {policy} on {env_id}"
    assert f"{100 * chosen[0]['success_rate']:.1f}" == rate
    assert "provenance" in data and data["provenance"].get("commit")


def _python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", _text(), flags=re.S)


def test_the_readme_has_its_three_examples() -> None:
    blocks = _python_blocks()
    assert len(blocks) == 3
    assert "env.step" in blocks[0] and "sea_options" in blocks[1] and "PPO" in blocks[2]


@pytest.mark.parametrize("index", [0, 1, 2])
def test_each_python_example_runs(index: int) -> None:
    code = _python_blocks()[index]
    namespace: dict[str, object] = {"__name__": "readme_example"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exec(compile(code, f"README.md python block {index}", "exec"), namespace)
    if index == 0:
        assert namespace["terminated"] is False and namespace["truncated"] is False
    elif index == 1:
        assert namespace["env"].unwrapped.sea_source.name == "irregular"  # type: ignore[attr-defined]
    else:
        assert isinstance(namespace["mean_return"], float)


def _cli_commands() -> list[list[str]]:
    """Every ``ship-landing ...`` command in the README's bash blocks (continuations
    joined, comments dropped), as argv without the program name."""
    import shlex

    out = []
    for block in re.findall(r"```bash\n(.*?)```", _text(), flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("#", 1)[0].strip()
            if line.startswith("ship-landing "):
                out.append(shlex.split(line)[1:])
    return out


def test_the_readme_shows_each_subcommand() -> None:
    shown = {argv[0] for argv in _cli_commands()}
    assert shown >= {"list", "deck", "demo", "evaluate", "envelope", "replay"}


@pytest.mark.parametrize("argv", _cli_commands(), ids=lambda a: " ".join(a)[:60])
def test_each_readme_command_parses(argv: list[str]) -> None:
    from agents.cli import _build_parser

    args = _build_parser().parse_args(argv)
    assert args.command == argv[0] and callable(args.func)
