"""scripts/studies/probe_policy.py: a rule held between decisions, an agent's commit bias."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from agents.evaluation.run import EvalSpec, episode_seed, make_eval_env, run_episode
from agents.policies.registry import make_policy
from scripts.studies import probe_policy as probe


class Counting:
    """A policy whose action is the number of times it has been asked."""

    def __init__(self) -> None:
        self.calls, self.resets = 0, 0

    def reset(self) -> None:
        self.resets += 1

    def predict(self, obs: Any, *args: Any, **kwargs: Any) -> tuple[np.ndarray, None]:
        self.calls += 1
        return np.full(4, float(self.calls)), None


def test_held_policy_asks_every_k_steps_and_holds() -> None:
    inner = Counting()
    held = probe.HeldPolicy(inner, 3)
    got = [float(held.predict(None)[0][0]) for _ in range(7)]
    assert got == [1, 1, 1, 2, 2, 2, 3]
    held.reset()  # a new episode asks again at once
    assert float(held.predict(None)[0][0]) == 4 and inner.resets == 2
    with pytest.raises(ValueError, match="every"):
        probe.HeldPolicy(inner, 0)


def test_held_every_step_is_the_rule_itself(tmp_path: Path) -> None:
    """At the control rate the held rule flies the rule's own episode."""
    out = tmp_path / "h.json"
    res = probe.main(probe.Args(rates=(30.0,), episodes=1, seed=3, workers=1, out=out))
    env = make_eval_env(EvalSpec("forecast", "ShipLanding/Landing-v1"))
    plain = run_episode(env, make_policy("forecast", env), 0, episode_seed(3, 0))
    env.close()
    assert res["rates"]["30"]["per_episode"] == [plain.outcome]
    assert json.loads(out.read_text())["rates"]["30"]["episodes"] == 1
    irregular = probe.eval_spec(probe.Args(env_id="ShipLanding/LandingIrregular-v1"))
    assert irregular.sea == "irregular"  # the id's own sea, as `ship-landing evaluate`
    with pytest.raises(ValueError, match="decision_hz"):
        probe.run_chunk(probe.Args(), "hz", 7.0, [0])
    with pytest.raises(ValueError, match="commit_biases"):
        probe.main(probe.Args(commit_biases=(1.0,)))
    with pytest.raises(ValueError, match="rates"):
        probe.main(probe.Args(policy="e2e_bc_landing_v1", rates=(2.0,)))


def test_summary_counts_the_outcomes_that_occurred_and_keeps_episode_order() -> None:
    from agents.evaluation.scoring import EpisodeResult, wilson_interval

    def res(i: int, outcome: str) -> EpisodeResult:
        return EpisodeResult(i, i, outcome, outcome == "success", 10, 1.0)

    found = [res(2, "timeout"), res(0, "success"), res(1, "success"), res(3, "hard_landing")]
    s = probe.summary(found)
    assert s["episodes"] == 4 and s["success_rate"] == 0.5
    assert s["success_ci95"] == pytest.approx(list(wilson_interval(2, 4)))
    assert s["outcomes"] == {"success": 2, "timeout": 1, "hard_landing": 1}
    assert s["per_episode"] == ["success", "success", "timeout", "hard_landing"]
