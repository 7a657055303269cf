"""SB3 training helpers: behaviour-cloning warm start from a scripted policy.

A Timing-v0 episode is an optimal-stopping problem with one sparse outcome, and
every exploratory commit costs a full simulated descent; PPO from scratch spends
most of a 2-core budget learning not to commit at once. :func:`behaviour_clone`
first fits the PPO actor to the decisions of a scripted rule (the ``forecast``
rule by default), on the training VecEnv itself so VecNormalize's statistics
are learned from the same data; PPO then fine-tunes from there.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from tqdm import tqdm

from agents.envinfo import EnvFacts
from agents.scripted import ScriptedPolicy

__all__ = ["behaviour_clone", "collect_expert"]


def collect_expert(
    venv: Any, facts: EnvFacts, rule: str, n_steps: int, progress: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Step the (VecNormalize-wrapped, decision-wrapped) ``venv`` for ``n_steps``
    agent steps with the scripted ``rule``; return the raw observations and the
    rule's decisions. VecNormalize's running statistics update on the way."""
    expert = ScriptedPolicy(rule, facts)
    size = facts.layout.size
    venv.reset()
    obs_list, act_list = [], []
    for _ in tqdm(range(n_steps), desc=f"expert {rule}", disable=not progress, leave=False):
        raw = venv.get_original_obs()
        acts = np.array([expert.decide(r[:size]) for r in raw], dtype=np.int64)
        obs_list.append(raw.copy())
        act_list.append(acts)
        venv.step(acts)
    return np.concatenate(obs_list), np.concatenate(act_list)


def behaviour_clone(
    model: Any,
    venv: Any,
    facts: EnvFacts,
    rule: str = "forecast",
    n_steps: int = 2000,
    epochs: int = 30,
    batch_size: int = 256,
    progress: bool = True,
) -> dict[str, float]:
    """Fit ``model.policy``'s action distribution to the rule's decisions by
    maximum likelihood; returns the final loss and the training accuracy."""
    import torch as th

    raw, acts = collect_expert(venv, facts, rule, n_steps, progress)
    x = th.as_tensor(venv.normalize_obs(raw.astype(np.float32)), dtype=th.float32)
    y = th.as_tensor(acts)
    policy = model.policy
    policy.set_training_mode(True)
    opt = th.optim.Adam(policy.parameters(), lr=1e-3)
    gen = th.Generator().manual_seed(int(model.seed or 0))
    loss = th.zeros(())
    for _ in range(epochs):
        perm = th.randperm(len(x), generator=gen)
        for i in range(0, len(x), batch_size):
            idx = perm[i : i + batch_size]
            dist = policy.get_distribution(x[idx])
            loss = -dist.log_prob(y[idx]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    policy.set_training_mode(False)
    with th.no_grad():
        pred = policy.get_distribution(x).mode()
    return {
        "bc_loss": float(loss.item()),
        "bc_accuracy": float((pred == y).float().mean()),
        "bc_samples": float(len(x)),
        "bc_commit_fraction": float(y.float().mean()),
    }
