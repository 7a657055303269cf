"""An SB3 actor-critic policy whose action mean has a commit gate.

A landing is a sharp decision: hold at the station, or descend now. A single
linear output fitted by least squares to a rule that jumps between the two
blurs the jump into slow or late descents (``docs/rl/README.md``, "How far
short, and why"). :class:`CommitHead` keeps two linear command heads, one for
the hold and one for the descent, and a logit that chooses between them:

    mean = hold + σ(logit) · (descend − hold)

so a confident logit gives one branch's command exactly. ``commit_bias`` (0 unless
set; not a parameter, so not trained or saved) shifts the logit the gate reads,
``σ(logit − commit_bias)``: a positive bias asks for more confidence before a
descent. ``SB3Policy`` sets it from a sidecar's ``commit_bias``. The policy is still an
ordinary diagonal-Gaussian ``ActorCriticPolicy`` (PPO fine-tunes it, SB3 saves
and loads it); behaviour cloning can fit the logit by cross-entropy to the
rule's branch and each head only on its own branch's samples
(:func:`agents.training.behaviour_cloning.behaviour_clone`).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import get_action_dim
from torch import nn

__all__ = ["CommitHead", "CommitHeadPolicy", "commit_parts"]


class CommitHead(nn.Module):
    """Latent → action mean: two linear command heads blended by a commit logit."""

    def __init__(self, latent_dim: int, action_dim: int) -> None:
        super().__init__()
        self.hold = nn.Linear(latent_dim, action_dim)
        self.descend = nn.Linear(latent_dim, action_dim)
        self.commit = nn.Linear(latent_dim, 1)
        self.commit_bias = 0.0

    def parts(self, latent: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """The hold command, the descent command ``(B, A)`` and the commit logit ``(B,)``."""
        return self.hold(latent), self.descend(latent), self.commit(latent)[:, 0]

    def forward(self, latent: th.Tensor) -> th.Tensor:
        hold, descend, logit = self.parts(latent)
        return hold + th.sigmoid(logit - self.commit_bias)[:, None] * (descend - hold)


class CommitHeadPolicy(ActorCriticPolicy):
    """``MlpPolicy`` with :class:`CommitHead` as its action net (Box actions only)."""

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        self.action_net = CommitHead(
            self.mlp_extractor.latent_dim_pi, get_action_dim(self.action_space)
        )
        if self.ortho_init:  # SB3's small output gain, as for its own action net
            self.action_net.apply(partial(self.init_weights, gain=0.01))
        self.optimizer = self.optimizer_class(  # type: ignore[call-arg]
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )


def commit_parts(policy: Any, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor] | None:
    """The :meth:`CommitHead.parts` of a policy on (normalised) observations, or None
    when its action net is not a :class:`CommitHead`."""
    head = getattr(policy, "action_net", None)
    if not isinstance(head, CommitHead):
        return None
    features = policy.extract_features(obs, policy.pi_features_extractor)
    return head.parts(policy.mlp_extractor.forward_actor(features))
