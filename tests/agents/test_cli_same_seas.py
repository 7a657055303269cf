"""Every policy meets the same seas, episode by episode (issue 40, item 12).

``test_episode_seeds_do_not_depend_on_the_policy`` in test_cli_evaluate.py checks
only that ``episode_seed`` is a stable function; this flies two policies through
``ship-landing evaluate`` and compares what their episodes met, from the
per-episode records of ``--json``: the reset seed, the sea as the deck model
names it, the sea's phase at the start and the deck's heave, pitch and roll
there. Giving each policy its own seeds (e.g. mixing the policy's index into
the episode seed in agents/evaluation/run.py) fails it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agents.cli import main
from agents.evaluation.run import episode_seed

SEED = 17
EPISODES = 4


@pytest.mark.parametrize(
    ("env_id", "seconds", "policies"),
    [
        ("ShipLanding/Timing-v0", "4", ["naive", "oracle"]),  # oracle: other env keywords
        ("ShipLanding/TimingIrregular-v1", "4", ["naive", "forecast"]),  # seas drawn per episode
    ],
)
def test_two_policies_meet_the_same_seas_episode_by_episode(
    env_id: str, seconds: str, policies: list[str], tmp_path: Path
) -> None:
    out = tmp_path / "scores.json"
    argv = ["evaluate", "--env", env_id, "--episodes", str(EPISODES), "--seed", str(SEED)]
    argv += ["--episode-seconds", seconds, "--workers", "1", "--quiet", "--json", str(out)]
    for p in policies:
        argv += ["--policy", p]
    assert main(argv) == 0
    runs = json.loads(out.read_text())["episodes"]
    assert [r["policy"] for r in runs] == policies

    def seas(run: dict) -> list[tuple]:
        recs = sorted(run["records"], key=lambda r: r["episode"])
        assert [r["episode"] for r in recs] == list(range(EPISODES))
        return [(r["seed"], r["sea"], r["deck_t0_s"], tuple(r["deck_start"])) for r in recs]

    first, second = (seas(r) for r in runs)
    for i, (a, b) in enumerate(zip(first, second)):
        assert a == b, f"episode {i}: {policies[0]} met {a}, {policies[1]} met {b}"
        assert a[0] == episode_seed(SEED, i)
    # the records do tell seas apart: every episode met another phase and deck state
    assert len({s[2] for s in first}) == EPISODES
    assert len({s[3] for s in first}) == EPISODES
