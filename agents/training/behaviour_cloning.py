"""SB3 training helpers: behaviour-cloning warm start from a scripted policy.

A Timing-v0 episode is an optimal-stopping problem with one sparse outcome, and
every exploratory commit costs a full simulated descent; PPO from scratch spends
most of a 2-core budget learning not to commit at once. :func:`behaviour_clone`
first fits the PPO actor to the decisions of a scripted rule (the ``forecast``
rule by default) and the critic to that rule's returns, on the training VecEnv
itself so VecNormalize's statistics are learned from the same data; PPO then
fine-tunes from there.

The same warm start serves the end-to-end agents
(:class:`agents.features.end_to_end.EndToEnd`, a continuous 4-D action): the
labels are then the rule's velocity commands at each decision, the actor's mean
is fitted to them by least squares (its standard deviation is left as set), and
the data are gathered with the rule's commands plus Gaussian noise
(``action_noise``) so that the states next to the rule's path are seen too.
``dagger_rounds`` then adds DAgger (Ross et al. 2011) rounds: the fitted policy
flies (with the same noise), the rule labels the states it reaches, and the
actor is refitted on everything gathered so far.

The rule's commits are rare: on Landing-v1 it allows landing in under 3 % of
the cloning samples (``bc_commit_fraction`` in the result), so an unweighted
least-squares fit is mostly a fit of the hold (``scripts/studies/commit_agreement.py``
counts where a clone's commits and the rule's differ). ``commit_weight`` weighs
the actor's loss on the samples where the rule allows landing
(:meth:`ScriptedPolicy.decide` is 1) by that factor.

A policy with a commit gate (:class:`agents.policies.commit_head.CommitHeadPolicy`)
is fitted by branch instead: its commit logit by cross-entropy to whether the
rule's command is its descent branch (a commit, or the descent under way below
the decision height), its descent head on those samples and its hold head on the
others, each by least squares. The jump between hold and descent is then the
logit's, not a blur of one linear output.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from tqdm import tqdm

from agents.envinfo import EnvFacts
from agents.policies.scripted import ScriptedPolicy
from ship_landing_env.validation import check_number

__all__ = ["ExpertData", "behaviour_clone", "collect_expert"]


class ExpertData(NamedTuple):
    """What :func:`collect_expert` gathers, one row per sample."""

    obs: np.ndarray
    """Raw observations ``(n, obs_dim)``."""
    actions: np.ndarray
    """The rule's actions: decisions ``(n,)`` or velocity commands ``(n, 4)``."""
    returns: np.ndarray
    """Discounted returns of the normalised rewards ``(n,)``."""
    commits: np.ndarray
    """Whether the rule allowed landing (0 or 1) ``(n,)``."""
    descends: np.ndarray
    """Whether the rule's command is its descent branch (0 or 1) ``(n,)``."""


def collect_expert(
    venv: Any,
    facts: EnvFacts,
    rule: str,
    n_steps: int,
    gamma: float,
    progress: bool = True,
    commit_prob: float = 1.0,
    seed: int = 0,
    action_noise: float = 0.1,
    learner: Callable[[np.ndarray], np.ndarray] | None = None,
) -> ExpertData:
    """Step the (VecNormalize-wrapped, decision-wrapped) ``venv`` for ``n_steps``
    agent steps with the scripted ``rule``; return the raw observations, the
    rule's decisions, the discounted returns of the normalised rewards
    (unfinished episodes bootstrapped with 0) and whether the rule allowed landing
    at each sample (its :meth:`~ScriptedPolicy.decide`, 0 or 1; on the Timing ids
    the decisions themselves). VecNormalize's running statistics update on the way.

    With ``commit_prob < 1`` the data are gathered by a hesitant copy of the rule:
    where the rule says 1 it acts 1 only with that probability (seeded), so a
    Timing-v0 episode passes several commit states instead of ending at the
    first. The labels stay the rule's decisions; the returns are those of the
    hesitant copy.

    On a continuous action space (the end-to-end wrapper) the labels are the
    rule's velocity commands ``(n, 4)`` and the commands taken carry Gaussian
    noise of standard deviation ``action_noise`` (clipped to [-1, 1]). With a
    ``learner`` (normalised observations → actions; continuous only) the learner's
    actions are taken instead of the rule's, and the rule only labels (DAgger)."""
    if not 0.0 < commit_prob <= 1.0:
        raise ValueError(f"commit_prob: must be in (0, 1], got {commit_prob!r}")
    if not 0.0 <= action_noise <= 1.0:
        raise ValueError(f"action_noise: must be in [0, 1], got {action_noise!r}")
    expert = ScriptedPolicy(rule, facts)
    continuous = not facts.timing and len(getattr(venv.action_space, "shape", ()) or ()) == 1
    if learner is not None and not continuous:
        raise ValueError("learner: DAgger rounds need a continuous (end-to-end) action space")
    rng = np.random.default_rng(seed)
    venv.reset()
    obs_list, act_list, rew_list, done_list, commit_list, descend_list = [], [], [], [], [], []
    for _ in tqdm(range(n_steps), desc=f"expert {rule}", disable=not progress, leave=False):
        raw = venv.get_original_obs()
        env_obs = venv.get_attr("last_raw_obs")
        obs_list.append(raw.copy())
        triples = [expert.act_decide_descend(r) for r in env_obs]
        commit_list.append(np.array([d for _, d, _ in triples], dtype=np.int64))
        descend_list.append(np.array([b for _, _, b in triples], dtype=np.int64))
        acts: np.ndarray
        if continuous:
            acts = np.stack([a for a, _, _ in triples]).astype(np.float32)
            base = acts if learner is None else np.asarray(learner(venv.normalize_obs(raw)))
            noise = rng.normal(0.0, action_noise, acts.shape) if action_noise > 0 else 0.0
            taken = np.clip(base + noise, -1.0, 1.0).astype(np.float32)
        else:
            acts = commit_list[-1]
            taken = acts * (rng.random(len(acts)) < commit_prob)  # all of them at commit_prob 1
        act_list.append(acts)
        _, _, dones, _ = venv.step(taken)
        rew_list.append(venv.get_original_reward().copy())
        done_list.append(dones.copy())
    rewards = venv.normalize_reward(np.asarray(rew_list))
    returns = np.zeros_like(rewards)
    g = np.zeros(rewards.shape[1])
    for t in range(len(rewards) - 1, -1, -1):
        g = rewards[t] + gamma * (1.0 - np.asarray(done_list[t], dtype=float)) * g
        returns[t] = g
    return ExpertData(
        np.concatenate(obs_list),
        np.concatenate(act_list),
        returns.reshape(-1),
        np.concatenate(commit_list),
        np.concatenate(descend_list),
    )


def behaviour_clone(
    model: Any,
    venv: Any,
    facts: EnvFacts,
    rule: str = "forecast",
    n_steps: int = 2000,
    epochs: int = 30,
    batch_size: int = 256,
    progress: bool = True,
    commit_prob: float = 1.0,
    action_noise: float = 0.1,
    dagger_rounds: int = 0,
    commit_weight: float = 1.0,
) -> dict[str, float]:
    """Fit ``model.policy``'s action distribution to the rule's decisions by
    maximum likelihood (continuous actions: its mean by least squares), and its
    value head to the rule's returns (so PPO's first advantages are not noise);
    returns the final loss and the training accuracy (continuous: the mean squared
    error of the fitted mean). ``commit_prob``, ``action_noise``: see
    :func:`collect_expert`; ``dagger_rounds`` (continuous only): DAgger rounds of
    ``n_steps`` each after the first fit, the actor refitted on all data after each;
    ``commit_weight`` (1 to 1000): the actor loss's weight on the samples where the
    rule allows landing, against 1 elsewhere."""
    import torch as th

    from agents.policies.commit_head import commit_parts

    if dagger_rounds < 0:
        raise ValueError(f"dagger_rounds: must be ≥ 0, got {dagger_rounds!r}")
    commit_weight = check_number("commit_weight", commit_weight, 1.0, 1000.0, lo_open=False)
    seed = int(model.seed or 0)
    data = [
        collect_expert(
            venv, facts, rule, n_steps, model.gamma, progress, commit_prob, seed, action_noise
        )
    ]
    continuous = data[0][1].ndim == 2
    if dagger_rounds and not continuous:
        raise ValueError("dagger_rounds: only for a continuous (end-to-end) action space")
    opt = th.optim.Adam(model.policy.parameters(), lr=1e-3)
    gen = th.Generator().manual_seed(seed)
    for r in range(dagger_rounds + 1):
        if r > 0:

            def learner(obs: np.ndarray) -> np.ndarray:
                return np.asarray(model.predict(obs, deterministic=True)[0])

            data.append(
                collect_expert(
                    venv,
                    facts,
                    rule,
                    n_steps,
                    model.gamma,
                    progress,
                    1.0,
                    seed + r,
                    action_noise,
                    learner,
                )
            )
        raw = np.concatenate([d[0] for d in data])
        x = th.as_tensor(venv.normalize_obs(raw.astype(np.float32)), dtype=th.float32)
        y = th.as_tensor(np.concatenate([d[1] for d in data]))
        g = th.as_tensor(np.concatenate([d[2] for d in data]), dtype=th.float32)
        commits = np.concatenate([d.commits for d in data])
        w = th.as_tensor(np.where(commits == 1, commit_weight, 1.0), dtype=th.float32)
        branch = th.as_tensor(np.concatenate([d.descends for d in data]), dtype=th.float32)
        loss = _fit(model.policy, opt, gen, x, y, g, w, epochs, batch_size, continuous, branch)
    policy = model.policy
    with th.no_grad():
        pred = policy.get_distribution(x).mode()
    if continuous:
        res = {
            "bc_loss": float(loss),
            "bc_mse": float(((pred - y) ** 2).sum(dim=1).mean()),
            "bc_samples": float(len(x)),
            "bc_dagger_rounds": float(dagger_rounds),
            "bc_commit_fraction": float(commits.mean()),
            "bc_commit_weight": commit_weight,
            "bc_descend_fraction": float(branch.mean()),
        }
        with th.no_grad():
            parts = commit_parts(policy, x)
        if parts is not None:  # how often the gate picks the rule's branch
            res["bc_gate_accuracy"] = float(((parts[2] > 0).float() == branch).float().mean())
        return res
    return {
        "bc_loss": float(loss),
        "bc_accuracy": float((pred == y).float().mean()),
        "bc_samples": float(len(x)),
        "bc_commit_fraction": float(y.float().mean()),
    }


def _fit(
    policy: Any,
    opt: Any,
    gen: Any,
    x: Any,
    y: Any,
    g: Any,
    w: Any,
    epochs: int,
    batch_size: int,
    continuous: bool,
    branch: Any = None,
) -> float:
    """Minibatch epochs of the actor (likelihood or least squares, each sample
    weighted by ``w``) + critic loss. A :class:`CommitHead` policy is fitted by
    branch (``branch``: 1 where the label is the descent branch; see the module
    docstring)."""
    import torch as th
    import torch.nn.functional as F

    from agents.policies.commit_head import commit_parts

    policy.set_training_mode(True)
    loss = th.zeros(())
    for _ in range(epochs):
        perm = th.randperm(len(x), generator=gen)
        for i in range(0, len(x), batch_size):
            idx = perm[i : i + batch_size]
            value = policy.predict_values(x[idx]).flatten()
            # actor: maximum likelihood of the expert's decisions (continuous: least
            # squares on the mean, the std left as set); critic: the returns
            parts = commit_parts(policy, x[idx]) if continuous and branch is not None else None
            if parts is not None:
                hold, descend, logit = parts
                b = branch[idx]
                own = th.where(b[:, None] > 0.5, descend, hold)
                per = ((own - y[idx]) ** 2).sum(dim=1)
                per = per + F.binary_cross_entropy_with_logits(logit, b, reduction="none")
            else:
                dist = policy.get_distribution(x[idx])
                if continuous:
                    per = ((dist.distribution.mean - y[idx]) ** 2).sum(dim=1)
                else:
                    per = -dist.log_prob(y[idx])
            wi = w[idx]
            actor = (per * wi).sum() / wi.sum()
            loss = actor + 0.5 * ((value - g[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    policy.set_training_mode(False)
    return float(loss.item())
