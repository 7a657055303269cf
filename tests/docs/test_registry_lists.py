"""The names the README and the docs list are the registries' names: the scripted
rules and the shipped agents (agents.policies.registry), and the forecasters
(predictors.registry). A policy or forecaster added or renamed without its docs
fails here."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _text(name: str) -> str:
    return " ".join((ROOT / name).read_text(encoding="utf-8").split())


def _names(text: str) -> list[str]:
    return re.findall(r"`([\w.]+)`", text)


def _scripted() -> list[str]:
    from agents.policies.registry import policy_entries

    return [e.name for e in policy_entries() if e.family == "scripted"]


def test_the_readme_lists_the_scripted_rules() -> None:
    found = re.search(r"A policy is a scripted rule \(([^)]*)\)", _text("README.md"))
    assert found, "README: the sentence 'A policy is a scripted rule (...)' is gone"
    assert _names(found[1]) == _scripted()


def test_the_agents_doc_lists_every_policy_name() -> None:
    from agents.policies.registry import policy_names

    found = re.search(
        r"Policies are loaded by name \((.*?)\), from a path", _text("docs/agents.md")
    )
    assert found, "docs/agents.md: the sentence 'Policies are loaded by name (...)' is gone"
    listed = found[1]
    # "`NAME_seed1` … `_seed4`" stands for the seeds from 1 to 4
    for prefix, lo, hi in re.findall(r"`(\w+_seed)(\d+)` … `_seed(\d+)`", listed):
        listed = listed.replace(f"`_seed{hi}`", "")
        listed += "".join(f" `{prefix}{k}`" for k in range(int(lo), int(hi) + 1))
    assert set(_names(listed)) == set(policy_names())
    assert _names(listed)[: len(_scripted())] == _scripted()


def test_the_forecasting_doc_lists_every_forecaster() -> None:
    from predictors.registry import forecaster_entries

    text = _text("docs/forecasting.md")
    tables = re.findall(r"\| name \| what it is \| \|---\|---\| ((?:\| `\w+` \|.*?\| )+)", text)
    assert len(tables) == 2, "docs/forecasting.md: the two tables of forecasters are gone"
    rows = [n for table in tables for n in re.findall(r"\| `(\w+)` \|", table)]
    assert sorted(rows) == sorted(e.name for e in forecaster_entries())
    found = re.search(r"The forecasters for irregular seas \(([^)]*)\)", text)
    assert found
    spread = {e.name for e in forecaster_entries() if e.distribution}
    assert set(_names(found[1])) == spread
    assert '(`forecaster="oracle"` in the envs)' in text
