"""A critic warm-up for PPO that goes on from a warm start.

A behaviour-cloned actor (or a saved agent trained on another reward) comes with a
critic that does not yet value the policy's returns on this task. PPO's first
updates then follow advantages from that critic and can undo the warm start before
the critic has caught up. :class:`CriticWarmup` keeps the actor's parameters
(its network, its action head and its log-std) fixed for the first ``steps``
agent steps of ``learn``, so only the value function learns there; then it
releases them and PPO trains both as usual. The ``VecNormalize`` statistics of the
training envs are held too (their ``training`` flag is off), since a drifting
observation normalisation would change what a fixed actor does.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from ship_landing_env.validation import check_integer

__all__ = ["CriticWarmup", "actor_parameters"]


def actor_parameters(policy: Any) -> list[Any]:
    """The parameters that only the actor uses: ``mlp_extractor.policy_net``,
    ``action_net`` and ``log_std`` of an SB3 ``ActorCriticPolicy`` (whose feature
    extractor, a flatten layer for Box observations, has none)."""
    params = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
    if getattr(policy, "log_std", None) is not None:
        params.append(policy.log_std)
    if any(True for _ in policy.features_extractor.parameters()):
        raise ValueError(
            "critic_warmup_steps: the policy's feature extractor has parameters that the "
            "critic shares with the actor; a warm-up needs separate networks"
        )
    return params


class CriticWarmup(BaseCallback):
    """Freeze the actor for the first ``steps`` agent steps of ``learn`` (summed
    over envs), then release it. ``released`` tells which phase it is in."""

    def __init__(self, steps: int, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.steps = check_integer("critic_warmup_steps", steps, 1)
        self.released = False
        self._start = 0
        self._params: list[Any] = []
        self._normalizer: Any = None

    def _on_training_start(self) -> None:
        self._start = self.model.num_timesteps
        self._params = actor_parameters(self.model.policy)
        for p in self._params:
            p.requires_grad_(False)
        from stable_baselines3.common.vec_env import VecNormalize

        norm = self.model.get_env()
        self._normalizer = norm if isinstance(norm, VecNormalize) and norm.training else None
        if self._normalizer is not None:
            self._normalizer.training = False
        self.released = False

    def _on_rollout_end(self) -> None:
        # released before the update that follows the rollout which passed the mark
        if not self.released and self.model.num_timesteps - self._start >= self.steps:
            self._release()

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if not self.released:
            self._release()

    def _release(self) -> None:
        for p in self._params:
            p.requires_grad_(True)
        if self._normalizer is not None:
            self._normalizer.training = True
        self.released = True
        if self.verbose:
            print(f"[critic warm-up] actor released at {self.model.num_timesteps} steps")
