"""Does an end-to-end agent commit where the ``forecast`` rule would?

The agent flies each episode; at every decision (``decision_hz``) the rule reads
the same observation. In the *station zone* (centred over the pad, above the
rule's decision height, below 1.5× its station height) the rule either holds or
commits to a descent. The agent's vertical command is then counted as a commit
when it is nearer the rule's descent command than the rule's hold command at that
state (:func:`agents.policies.scripted.landing_command` with and without the
descent), else as a hold. The summary gives how often the rule commits there,
and the two disagreements: the agent holding at a rule commit (a missed commit)
and committing at a rule hold. Each extra commit is also timed against the
rule's own commits in that episode: ``extra_commits_near_rule`` counts those within
``near_s`` seconds of one (the boundary learnt a little off in time), the rest
came at states the rule did not accept anywhere near. Example::

    python -m scripts.studies.commit_agreement --policy e2e_bc_landing_v1 --episodes 20 \\
        --seed 20000 --out results/rl/probes/commit_agreement/e2e_bc_landing_v1.json
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tyro

from agents.jsontext import json_text
from scripts._cli import LandingEpisodes

__all__ = ["Args", "main", "station_zone"]


@dataclass
class Args(LandingEpisodes):
    """Count where an agent's commits agree with the forecast rule's."""

    policy: str = "e2e_bc_landing_v1"
    """Policy name (scripted or shipped), SB3 zip path or run folder."""
    decision_hz: float = 2.0
    """How often the two are compared (Hz; a divisor of the control rate)."""
    near_s: float = 1.0
    """An extra commit this close (s) to one of the rule's commits counts as near it."""
    out: str | None = None
    """Write the summary JSON here."""


def station_zone(o: Any, facts: Any, flight: Any) -> bool:
    """Centred over the pad and between the decision height and 1.5× the station
    height above touchdown height: where the rule holds or commits."""
    from agents.policies.scripted import landing_centred

    height = float(o.pos_rel_pad_m[2]) - facts.touchdown_height_m
    top = 1.5 * flight.station_height_m
    return landing_centred(o, flight) and flight.decision_height_m < height <= top


def main(args: Args) -> dict[str, Any]:
    """Fly the episodes, print one line each and the summary; return the summary."""
    import gymnasium as gym

    import ship_landing_env  # noqa: F401
    from agents.envinfo import env_facts
    from agents.features.end_to_end import steps_per_decision
    from agents.policies import make_policy
    from agents.policies.scripted import ScriptedPolicy, landing_command
    from ship_landing_env.obs import unpack_observation
    from ship_landing_env.validation import check_number

    args.check()
    check_number("near_s", args.near_s, 0.0)
    env = gym.make(args.env_id)
    facts = env_facts(env)
    every = steps_per_decision(1.0 / facts.control_dt_s, args.decision_hz)
    policy = make_policy(args.policy, env)
    rule = ScriptedPolicy("forecast", facts)
    counts = {"decisions": 0, "rule_commits": 0, "missed_commits": 0, "extra_commits": 0}
    near = 0
    outcomes: dict[str, int] = {}
    for i in range(args.episodes):
        obs, _ = env.reset(seed=args.seed + i)
        policy.reset()
        k, ep = 0, dict.fromkeys(counts, 0)
        rule_t: list[float] = []  # times (s) of the rule's commits and the extra ones
        extra_t: list[float] = []
        while True:
            action, _ = policy.predict(obs, deterministic=True)
            if k % every == 0:
                o = unpack_observation(np.asarray(obs, dtype=np.float64), facts.layout)
                if station_zone(o, facts, rule.flight):
                    commit = rule.decide(obs) == 1
                    down = float(landing_command(o, facts, rule.flight, True)[2])
                    hold = float(landing_command(o, facts, rule.flight, False)[2])
                    vz = float(action[2])
                    agent_commits = abs(vz - down) < abs(vz - hold)
                    ep["decisions"] += 1
                    ep["rule_commits"] += int(commit)
                    ep["missed_commits"] += int(commit and not agent_commits)
                    ep["extra_commits"] += int(agent_commits and not commit)
                    t = k * facts.control_dt_s
                    if commit:
                        rule_t.append(t)
                    elif agent_commits:
                        extra_t.append(t)
            obs, _, term, trunc, info = env.step(action)
            k += 1
            if term or trunc:
                break
        outcomes[info["outcome"]] = outcomes.get(info["outcome"], 0) + 1
        for key in counts:
            counts[key] += int(ep[key])
        near += sum(any(abs(t - r) <= args.near_s + 1e-9 for r in rule_t) for t in extra_t)
        print(f"[{i + 1}/{args.episodes}] {info['outcome']} {json.dumps(ep)}", flush=True)
    env.close()
    n, c = counts["decisions"], counts["rule_commits"]
    summary = {
        "policy": args.policy,
        "env_id": args.env_id,
        "seed": args.seed,
        "episodes": args.episodes,
        "decision_hz": args.decision_hz,
        "outcomes": outcomes,
        **counts,
        "rule_commit_fraction": round(c / n, 4) if n else None,
        "missed_commit_fraction": round(counts["missed_commits"] / c, 4) if c else None,
        "extra_commit_fraction": round(counts["extra_commits"] / (n - c), 4) if n > c else None,
        "near_s": args.near_s,
        "extra_commits_near_rule": near,
    }
    print(json.dumps(summary, indent=2))
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json_text(summary))
    return summary


if __name__ == "__main__":
    main(tyro.cli(Args))
