"""scripts/studies/commit_agreement.py: where an agent's commits agree with the rule's."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scripts.studies.commit_agreement import Args, main


def test_the_rule_agrees_with_itself_and_the_counts_add_up(tmp_path: Path) -> None:
    out = tmp_path / "rule.json"
    s = main(Args(policy="forecast", episodes=1, seed=10000, out=str(out)))
    assert s["decisions"] > 0 and s["rule_commits"] > 0  # it held, then committed
    assert s["missed_commits"] == 0 and s["extra_commits"] == 0
    assert s["rule_commit_fraction"] == round(s["rule_commits"] / s["decisions"], 4)
    assert json.loads(out.read_text()) == s


def test_a_policy_that_always_descends_commits_wherever_the_rule_holds() -> None:
    n = main(Args(policy="naive", episodes=2, seed=10001))
    assert n["decisions"] > 0 and sum(n["outcomes"].values()) == 2
    # v1's naive rule sinks at 1 m/s over the sea, not the deck: its command is the
    # rule's descent give or take the pad's vertical speed, so nearly always a commit
    holds = n["decisions"] - n["rule_commits"]
    assert n["missed_commits"] == 0 and 0.75 * holds <= n["extra_commits"] <= holds
    assert 0 <= n["extra_commits_near_rule"] <= n["extra_commits"]
    # the same flights with a wider window: only more of them can count as near
    wide = main(Args(policy="naive", episodes=2, seed=10001, near_s=1e6))
    assert wide["extra_commits"] == n["extra_commits"]
    assert wide["extra_commits_near_rule"] >= n["extra_commits_near_rule"]


def test_bad_arguments_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="env_id"):
        main(Args(env_id="ShipLanding/Timing-v1", episodes=1))
    with pytest.raises(ValueError, match="episodes"):
        main(Args(episodes=0))
    with pytest.raises(ValueError, match="near_s"):
        main(Args(episodes=1, near_s=-1.0))
