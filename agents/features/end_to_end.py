"""End-to-end control of the Landing ids at a decision rate: no scripted flight.

:class:`EndToEnd` wraps ``ShipLanding/Landing-v1`` (any Landing id): the agent's
action *is* the env's 4-D velocity command (vx, vy, vz, yaw rate in [-1, 1],
scaled by the env), held for ``control_hz / decision_hz`` control steps
(default 5 Hz: 6 steps at 30 Hz). The rewards of those steps are summed (and so
are their ``info["reward_<term>"]``, so the terms still add up to the reward);
the episode ends inside a decision as soon as the env's does. ``time_cost``
(default 0) subtracts that much per simulated second of the decision (as
``info["reward_time"]``): a training-only term against hovering until the
timeout, which the env's own reward, shaped for γ = 1, does not price.
``action_scale`` (four factors in (0, 1], default all 1) multiplies the agent's
clipped action before it reaches the env: the agent then commands a fraction of
the env's velocity range (e.g. ±1 m/s of the ±3 m/s horizontal range), which
keeps a Gaussian policy's exploration from tilting the UAV hard near the deck.

The observation is a fixed function of the env's own observation, chosen by
``features`` (:data:`E2E_FEATURES`):

* ``"obs"``: the raw observation (forecast block included) as it is;
* ``"obs_row_margins"``: the raw observation followed by, per forecast row, the
  roll, pitch and pad-vertical-speed margins over the securing window that starts
  there (:func:`agents.features.decisions.rest_window_features`: ``≤ 1`` means the
  forecast has that quantity inside its rest limit). These are computed from the
  forecast block only; nothing of the scripted rules' flight or decisions enters.
* ``"obs_touchdown_margins"``: ``"obs_row_margins"`` followed by the three margins
  over the securing window of a descent started *now* at the nominal 1-m/s sink
  rate (:func:`agents.features.decisions.touchdown_window_features`: the touchdown
  time from the observed height and sink rate, the forecast's age accounted for).
  It answers "would the deck be at rest if I went down now?" from the observation;
  the agent still flies every command itself and may descend at any speed.

Named in an rl-zoo3 ``env_wrapper`` as ``agents.features.end_to_end.EndToEnd``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts, env_facts
from agents.features.decisions import rest_window_features, touchdown_window_features
from agents.policies.rest_forecast import rest_channel_profiles
from ship_landing_env.obs import unpack_observation
from ship_landing_env.validation import check_number, check_vector

__all__ = [
    "DEFAULT_DECISION_HZ",
    "E2E_FEATURES",
    "EndToEnd",
    "check_action_scale",
    "end_to_end_observation",
    "end_to_end_size",
    "step_decision",
    "steps_per_decision",
]

DEFAULT_DECISION_HZ = 5.0
"""Agent decisions per simulated second (5 Hz: the action is held 0.2 s)."""
E2E_FEATURES: tuple[str, ...] = ("obs", "obs_row_margins", "obs_touchdown_margins")
"""Observation sets of :class:`EndToEnd` (see the module docstring)."""


def _check_features(features: str) -> str:
    if features not in E2E_FEATURES:
        raise ValueError(f"features: unknown {features!r}; allowed: {', '.join(E2E_FEATURES)}")
    return features


def check_action_scale(scale: Any) -> NDArray[np.float32]:
    """Four factors in (0, 1] (vx, vy, vz, yaw rate) as a float32 array; errors name
    the field and the range."""
    labels = ("vx", "vy", "vz", "yaw rate")
    values = check_vector("action_scale", scale, [(lab, 0.0, 1.0) for lab in labels])
    for lab, v in zip(labels, values):
        check_number(f"action_scale ({lab})", v, 0.0, 1.0, lo_open=True)
    return np.asarray(values, dtype=np.float32)


def steps_per_decision(control_hz: float, decision_hz: float) -> int:
    """Control steps per decision; ``ValueError`` unless ``decision_hz`` divides
    ``control_hz`` (so every decision lasts exactly the same time)."""
    if not (decision_hz > 0 and math.isfinite(decision_hz)) or decision_hz > control_hz:
        raise ValueError(
            f"decision_hz: must be in (0, {control_hz:g}] Hz (the control rate), "
            f"got {decision_hz!r}"
        )
    n = round(control_hz / decision_hz)
    if abs(n * decision_hz - control_hz) > 1e-9 * control_hz:
        raise ValueError(
            f"decision_hz: must divide the control rate {control_hz:g} Hz, got {decision_hz!r}"
        )
    return int(n)


def end_to_end_size(facts: EnvFacts, features: str) -> int:
    """Length of :func:`end_to_end_observation` for an env and a feature set."""
    rows = 3 * facts.layout.horizon  # roll, pitch and pad-vz margins per forecast row
    extra = {"obs": 0, "obs_row_margins": rows, "obs_touchdown_margins": rows + 3}
    return facts.layout.size + extra[_check_features(features)]


def end_to_end_observation(
    obs: NDArray[np.floating], facts: EnvFacts, features: str = "obs"
) -> NDArray[np.float32]:
    """The agent's observation for one raw env observation."""
    raw = np.asarray(obs, np.float32)
    if _check_features(features) == "obs":
        return raw.copy()
    o = unpack_observation(np.asarray(obs), facts.layout)
    prof = rest_channel_profiles(o.forecast, facts.forecast_dt_s, facts.criteria, facts.lever_arm)
    parts = [raw, rest_window_features(o.forecast, facts, "obs_row_margins", profiles=prof)]
    if features == "obs_touchdown_margins":
        parts.append(touchdown_window_features(o, facts, profiles=prof))
    return np.concatenate(parts).astype(np.float32)


class EndToEnd(gym.Wrapper):
    """A Landing env flown by the agent's own velocity commands at ``decision_hz``."""

    def __init__(
        self,
        env: gym.Env,
        decision_hz: float = DEFAULT_DECISION_HZ,
        features: str = "obs",
        time_cost: float = 0.0,
        action_scale: Any = (1.0, 1.0, 1.0, 1.0),
    ) -> None:
        super().__init__(env)
        self.action_scale = check_action_scale(action_scale)
        self.time_cost = check_number("time_cost", time_cost, 0.0, 100.0)
        self.facts = env_facts(env)
        if self.facts.timing:
            raise ValueError("EndToEnd: wraps the Landing ids only (Timing has no velocity action)")
        self.features = _check_features(features)
        if features != "obs" and self.facts.layout.horizon == 0:
            raise ValueError(f"features={features!r}: needs a forecast (forecaster not None)")
        self.decision_hz = float(decision_hz)
        self.steps_per_decision = steps_per_decision(1.0 / self.facts.control_dt_s, decision_hz)
        n = end_to_end_size(self.facts, self.features)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)

    def reset(self, **kwargs: Any) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.last_raw_obs: NDArray[np.floating] = obs
        return end_to_end_observation(obs, self.facts, self.features), info

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        act = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0) * self.action_scale
        obs, total, terminated, truncated, info = step_decision(
            self.env, lambda _: act, self.last_raw_obs, self.steps_per_decision,
            self.time_cost, self.facts.control_dt_s,
        )  # fmt: skip
        self.last_raw_obs = obs
        return (
            end_to_end_observation(obs, self.facts, self.features),
            total,
            terminated,
            truncated,
            info,
        )


def step_decision(
    env: gym.Env,
    command: Callable[[Any], Any],
    obs: Any,
    steps: int,
    time_cost: float = 0.0,
    dt: float = 0.0,
) -> tuple[Any, float, bool, bool, dict[str, Any]]:
    """One decision of a wrapper that holds it for ``steps`` control steps: the env
    stepped with ``command(last raw observation)`` until the decision or the episode
    ends; the rewards summed, and so are the ``info["reward_<term>"]`` (so the terms
    still add up), less ``time_cost`` per simulated second, ``dt`` per step taken
    (``info["reward_time"]``, when > 0). Returns the last raw observation, the sum,
    the flags and the info."""
    total, taken = 0.0, 0
    terms: dict[str, float] = {}
    terminated = truncated = False
    info: dict[str, Any] = {}
    for _ in range(steps):
        obs, r, terminated, truncated, info = env.step(command(obs))
        taken += 1
        total += float(r)
        for k, v in info.items():
            if k.startswith("reward_"):
                terms[k] = terms.get(k, 0.0) + float(v)
        if terminated or truncated:
            break
    if time_cost > 0.0:
        terms["reward_time"] = -time_cost * taken * dt
        total += terms["reward_time"]
    return obs, total, terminated, truncated, {**info, **terms}
