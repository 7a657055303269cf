"""Carrying a saved PPO agent over to an env whose observation has more entries.

An end-to-end Landing agent trained in still air (``ShipLanding/Landing-v1``)
meets, on a windy id (``ShipLanding/LandingIrregular-v1``), the same observation
with the ship anemometer's three entries added
(:attr:`ship_landing_env.obs.ObservationLayout.wind_over_deck`). :func:`widen_agent`
writes a copy of the agent that takes the longer observation:

* every first layer (the actor's and the critic's) gets zero weights on the new
  entries, so on the new observation the copy acts and values exactly as the
  original did on the old one;
* its ``VecNormalize`` statistics give the new entries the mean and variance of
  sample observations of the new env (a running mean over millions of old
  samples would take as long again to learn them);
* the optimiser's moments start afresh (they were shaped for the old layers).

Training on from the copy (``scripts/train_agent.py --init-from``, which calls
this when the shapes differ) then learns what the new entries are worth.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ship_landing_env.obs import ObservationLayout

__all__ = ["inserted_block", "widen_agent", "widen_policy", "widen_statistics"]


def inserted_block(old_size: int, new_size: int, layout: ObservationLayout) -> slice | None:
    """The entries a longer observation adds to a saved agent's (None: same size).

    Only the anemometer block of a windy env is known: ``new_size`` must be
    ``old_size + 3`` on an env whose layout has wind; anything else is a
    ``ValueError`` naming both sizes."""
    if new_size == old_size:
        return None
    if layout.wind and new_size == old_size + 3:
        return layout.wind_over_deck
    raise ValueError(
        f"init_from: the saved agent takes observations of {old_size} entries and this env "
        f"gives {new_size}; only the wind block (3 more entries on an env with wind) can be "
        "added to a saved agent"
    )


def _widen_columns(weight: Any, block: slice) -> Any:
    """``weight`` (out, in) with zero columns inserted at ``block`` of the new input."""
    import torch as th

    n = block.stop - block.start
    zeros = th.zeros(weight.shape[0], n, dtype=weight.dtype)
    return th.cat([weight[:, : block.start], zeros, weight[:, block.start :]], dim=1)


def widen_policy(model: Any, new_space: Any, block: slice) -> None:
    """Replace ``model``'s actor-critic policy (in place) by one on ``new_space``
    whose first layers carry zero weights on the inserted ``block``; the rest of
    its parameters are copied. PPO (any ``ActorCriticPolicy`` with a flattening
    feature extractor) only."""
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor

    old = model.policy
    if not isinstance(old, ActorCriticPolicy) or not isinstance(
        old.features_extractor, FlattenExtractor
    ):
        raise ValueError(
            f"init_from: widening the observation needs a PPO actor-critic with a flat input, "
            f"got {type(old).__name__}"
        )
    old_size = int(np.prod(old.observation_space.shape or ()))
    new_size = int(np.prod(new_space.shape))
    if new_size - old_size != block.stop - block.start:
        raise ValueError(
            f"init_from: inserting {block.stop - block.start} entries does not take "
            f"{old_size} to {new_size}"
        )
    new = type(old)(
        new_space, model.action_space, model.lr_schedule, use_sde=model.use_sde,
        **model.policy_kwargs,
    )  # fmt: skip
    state = new.state_dict()
    for key, value in old.state_dict().items():
        if state[key].shape == value.shape:
            state[key] = value.clone()
        elif value.ndim == 2 and value.shape[1] == old_size and state[key].shape[1] == new_size:
            state[key] = _widen_columns(value, block)
        else:
            raise ValueError(f"init_from: cannot carry {key} {tuple(value.shape)} over")
    new.load_state_dict(state)
    new.set_training_mode(False)
    model.policy = new.to(model.device)
    model.observation_space = new_space


def widen_statistics(stats: Any, new_space: Any, block: slice, samples: ArrayLike) -> None:
    """Insert the new entries into a ``VecNormalize``'s observation statistics (in
    place): their mean and variance are those of ``samples`` (N, new size), the
    new env's observations; the old entries keep theirs."""
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != int(np.prod(new_space.shape)) or len(x) < 2:
        raise ValueError(f"samples: expected (N >= 2, {new_space.shape[0]}), got {x.shape}")
    rms = stats.obs_rms
    new = x[:, block]
    rms.mean = np.concatenate([rms.mean[: block.start], new.mean(0), rms.mean[block.start :]])
    var = np.maximum(new.var(0), 1e-6)  # a constant entry must not divide by zero
    rms.var = np.concatenate([rms.var[: block.start], var, rms.var[block.start :]])
    stats.observation_space = new_space


def widen_agent(
    model_zip: Path, stats_pkl: Path, new_space: Any, block: slice, samples: ArrayLike, out: Path
) -> tuple[Path, Path]:
    """Write ``out/model.zip`` and ``out/model_vecnormalize.pkl``: the saved PPO agent
    and its statistics on ``new_space`` (:func:`widen_policy`,
    :func:`widen_statistics`). Returns the two paths. Both files are unpickled, which
    can run code: files that are not shipped get the one-line
    :class:`~agents.policies.trust.UntrustedFileWarning` first (once per process)."""
    from stable_baselines3 import PPO

    from agents.policies.trust import check_zip, load_pickle, warn_untrusted

    warn_untrusted([model_zip, stats_pkl])
    check_zip(Path(model_zip))
    model = PPO.load(str(model_zip), device="cpu")
    widen_policy(model, new_space, block)
    stats = load_pickle(Path(stats_pkl))  # the caller's own saved statistics
    widen_statistics(stats, new_space, block, samples)
    out.mkdir(parents=True, exist_ok=True)
    zip_out, stats_out = out / "model.zip", out / "model_vecnormalize.pkl"
    model.save(zip_out)
    # an unpickled VecNormalize lacks what its __getstate__ drops until set_venv
    stats.class_attributes, stats.returns = {}, None
    with open(stats_out, "wb") as f:
        pickle.dump(stats, f)
    return zip_out, stats_out
