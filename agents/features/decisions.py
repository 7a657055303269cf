"""Wrappers for training agents on the ShipLanding environments.

At 30 Hz a Timing-v0 episode can last 9,000 steps with one sparse outcome at the
end. The decision wrappers make one agent step a ``decision_interval_s`` of
simulated time (default 0.5 s, the forecaster's sample interval), and append
**rest features** to the observation: for every forecast row ``k`` and each
rest criterion (roll, pitch, pad vertical speed) the worst normalised margin
over the securing window that starts there (``≤ 1`` means the forecast has that
quantity inside its limit from row ``k`` through the securing time; see
:func:`rest_window_features`). The raw observation stays in front.

* :class:`TimingDecisions` — Timing-v0: 0 hold for one interval, 1 commit (then
  the env's fixed descent runs to its end inside the same agent step).
* :class:`LandingDecisions` — Landing-v0 as a decision problem: 0 hold station
  (or climb back to it: a wave-off), 1 descend; the flying (pad tracking,
  station height, descent rate) is the scripted policies' :class:`LandingFlight`.

Both can be named in an rl-zoo3 hyperparameter file's ``env_wrapper``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from agents.envinfo import EnvFacts, env_facts
from agents.policies.rest_forecast import rest_channel_profiles, window_maxima
from agents.policies.scripted import LandingFlight, descent_touchdown_in_s, landing_command
from ship_landing_env.obs import unpack_observation

__all__ = [
    "WRAPPERS",
    "LandingDecisions",
    "TimingDecisions",
    "FEATURE_ALIASES",
    "FEATURE_SETS",
    "feature_observation",
    "feature_set",
    "feature_size",
    "resolve_wrapper",
    "rest_window_features",
    "touchdown_window_features",
]

FEATURE_CLIP = 5.0
FEATURE_SETS: dict[str, int] = {
    "age_row_margins": 3,
    "touchdown_margins": 3,
    "obs_row_margins": 3,
    "obs_row_max_margin": 1,
}
"""Rest-feature sets, named by what they contain, and their values per forecast row:

* ``obs_row_margins``: the raw observation, then per forecast row the roll, pitch
  and pad-vertical-speed margins over the securing window starting there;
* ``obs_row_max_margin``: the raw observation, then per row the largest of the three;
* ``age_row_margins``: the forecast age alone instead of the raw observation (the
  features carry the rest; fewer inputs to over-fit), then the per-row margins;
* ``touchdown_margins``: ``age_row_margins`` plus the three margins over the
  securing window of a descent commanded *now* (:func:`touchdown_window_features`)
  and, on the Landing ids, the pad offset and the height above touchdown.

The first release's names (:data:`FEATURE_ALIASES`) are still accepted."""
FEATURE_ALIASES: dict[str, str] = {
    "channels": "obs_row_margins",
    "combined": "obs_row_max_margin",
    "compact": "age_row_margins",
    "touchdown": "touchdown_margins",
}
"""The first release's feature-set names (shipped policies and rl-zoo3 YAML use them)."""
FEATURE_TOLERANCE_S: dict[str, float] = {
    "age_row_margins": 0.25,
    "touchdown_margins": 0.25,
    "obs_row_margins": 0.25,
    "obs_row_max_margin": 0.0,
}
"""Timing tolerance of each feature set: the securing window of row ``k`` is widened
by this much on both sides (the touchdown time of a descent is not exact)."""


def feature_set(name: str) -> str:
    """The feature set's current name (an old name from :data:`FEATURE_ALIASES` is
    mapped); ``ValueError`` naming the allowed names otherwise."""
    name = FEATURE_ALIASES.get(name, name)
    if name not in FEATURE_SETS:
        allowed = ", ".join([*FEATURE_SETS, *FEATURE_ALIASES])
        raise ValueError(f"features: unknown {name!r}; allowed: {allowed}")
    return name


def rest_window_features(
    forecast: NDArray[np.float64],
    facts: EnvFacts,
    features: str = "obs_row_margins",
    profiles: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> NDArray[np.float32]:
    """Rest features of one forecast. Entry k (per channel with three values per row:
    roll, pitch, pad vertical speed, ``3 × horizon`` values; their maximum with
    ``"obs_row_max_margin"``: ``horizon`` values) = the maximum normalised margin along the
    forecast spline over the securing window that starts at row ``k``; windows
    reaching past the horizon count as :data:`FEATURE_CLIP`. Clipped to
    ``[0, FEATURE_CLIP]``. Each window is widened by the feature set's
    :data:`FEATURE_TOLERANCE_S` on both sides. ``profiles``: the forecast's
    :func:`rest_channel_profiles`, when the caller has them already."""
    features = feature_set(features)
    t, prof = profiles or rest_channel_profiles(
        forecast, facts.forecast_dt_s, facts.criteria, facts.lever_arm
    )
    return _row_features(t, prof, facts, features)


def _row_features(
    t: NDArray[np.float64], prof: NDArray[np.float64], facts: EnvFacts, features: str
) -> NDArray[np.float32]:
    """Entry k: :func:`window_maxima` over row k's securing window (widened by the
    feature set's tolerance; its start held at the first forecast sample)."""
    if FEATURE_SETS[features] == 1:
        prof = np.max(prof, axis=0, keepdims=True)
    h, tol = facts.layout.horizon, FEATURE_TOLERANCE_S[features]
    start = (np.arange(h) + 1) * facts.forecast_dt_s
    worst = window_maxima(
        t, prof, np.maximum(start - tol, t[0]), start + facts.criteria.securing_time_s + tol
    )  # (h, C); +inf where the window runs past the horizon
    return np.minimum(worst.T, FEATURE_CLIP).astype(np.float32).reshape(-1)


def touchdown_window_features(
    o: Any,
    facts: EnvFacts,
    tolerance_s: float = FEATURE_TOLERANCE_S["touchdown_margins"],
    profiles: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> NDArray[np.float32]:
    """Worst normalised roll, pitch and pad-vertical-speed margins (3 values) along
    the forecast spline over ``[td − tol, td + securing + tol]`` seconds from now,
    where ``td`` = :func:`agents.policies.scripted.descent_touchdown_in_s` (default flight)
    and the forecast's age is accounted for:
    the window the ``forecast`` scripted rule checks before it commits. A window
    reaching outside the forecast gives :data:`FEATURE_CLIP`; clipped to
    ``[0, FEATURE_CLIP]``. ``o`` is an unpacked observation."""
    t, prof = profiles or rest_channel_profiles(
        o.forecast, facts.forecast_dt_s, facts.criteria, facts.lever_arm
    )
    td = descent_touchdown_in_s(o, facts)
    secure = facts.criteria.securing_time_s
    worst = window_maxima(
        t - float(o.forecast_age_s), prof, td - tolerance_s, td + secure + tolerance_s
    )[0]
    return np.minimum(worst, FEATURE_CLIP).astype(np.float32)


def feature_observation(
    obs: NDArray[np.floating], facts: EnvFacts, features: str = "obs_row_margins"
) -> NDArray[np.float32]:
    """Raw observation (``age_row_margins`` and ``touchdown_margins``: the forecast
    age only; ``touchdown_margins`` then the three :func:`touchdown_window_features`, and on
    Landing-v0 the horizontal pad offset and the height above touchdown, m)
    followed by :func:`rest_window_features` (one observation)."""
    features = feature_set(features)
    o = unpack_observation(np.asarray(obs), facts.layout)
    t, prof = rest_channel_profiles(
        o.forecast, facts.forecast_dt_s, facts.criteria, facts.lever_arm
    )
    extra = _row_features(t, prof, facts, features)
    if features in ("age_row_margins", "touchdown_margins"):
        head = np.array([o.forecast_age_s], np.float32)
        if features == "touchdown_margins":
            parts = [head, touchdown_window_features(o, facts, profiles=(t, prof))]
            if not facts.timing:
                dx, dy, dz = (float(v) for v in o.pos_rel_pad_m)
                parts.append(np.array([math.hypot(dx, dy), dz - facts.touchdown_height_m]))
            head = np.concatenate(parts)
    else:
        head = np.asarray(obs, np.float32)
    return np.concatenate([head, extra]).astype(np.float32)


def feature_size(facts: EnvFacts, features: str) -> int:
    """Length of :func:`feature_observation` for an env and a feature set."""
    features = feature_set(features)
    sizes = {"age_row_margins": 1, "touchdown_margins": 4 if facts.timing else 6}
    head = sizes.get(features, facts.layout.size)
    return head + FEATURE_SETS[features] * facts.layout.horizon


class _DecisionWrapper(gym.Wrapper):
    """Shared machinery: decision interval, feature observation, summed rewards."""

    def __init__(
        self, env: gym.Env, decision_interval_s: float = 0.5, features: str = "obs_row_margins"
    ) -> None:
        super().__init__(env)
        self.features = features = feature_set(features)
        self.facts = env_facts(env)
        if self.facts.layout.horizon == 0:
            raise ValueError("forecaster: the decision wrappers need a forecast (not None)")
        if not (decision_interval_s > 0 and math.isfinite(decision_interval_s)):
            raise ValueError(f"decision_interval_s: must be > 0 s, got {decision_interval_s!r}")
        self.decision_interval_s = float(decision_interval_s)
        self.steps_per_decision = max(1, round(decision_interval_s / self.facts.control_dt_s))
        n = feature_size(self.facts, features)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n,), np.float32)
        self.action_space = gym.spaces.Discrete(2)
        self._obs: NDArray[np.floating] = np.zeros(self.facts.layout.size)
        self.last_raw_obs: NDArray[np.floating] = self._obs
        """The last raw (unwrapped) observation, for scripted experts."""

    def reset(self, **kwargs: Any) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        self.last_raw_obs = obs
        return feature_observation(obs, self.facts, self.features), info

    def _run(
        self, action_of: Callable[[NDArray[np.floating]], Any], n_steps: int | None
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        total, k = 0.0, 0
        terminated = truncated = False
        info: dict[str, Any] = {}
        while n_steps is None or k < n_steps:
            self._obs, r, terminated, truncated, info = self.env.step(action_of(self._obs))
            self.last_raw_obs = self._obs
            total += float(r)
            k += 1
            if terminated or truncated:
                break
        obs = feature_observation(self._obs, self.facts, self.features)
        return obs, total, terminated, truncated, info


class TimingDecisions(_DecisionWrapper):
    """Timing-v0 with one decision per ``decision_interval_s`` and rest features."""

    def __init__(
        self, env: gym.Env, decision_interval_s: float = 0.5, features: str = "obs_row_margins"
    ) -> None:
        super().__init__(env, decision_interval_s, features)
        if not self.facts.timing:
            raise ValueError("TimingDecisions: wraps ShipLanding/Timing-v0 only")

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        if int(np.asarray(action).reshape(())) == 1:
            return self._run(lambda _: 1, None)  # the commit is irreversible: fly it out
        return self._run(lambda _: 0, self.steps_per_decision)


class LandingDecisions(_DecisionWrapper):
    """Landing-v0 as hold-or-descend decisions flown by the scripted flight rules."""

    def __init__(
        self,
        env: gym.Env,
        decision_interval_s: float = 0.5,
        features: str = "obs_row_margins",
        flight: LandingFlight | None = None,
    ) -> None:
        super().__init__(env, decision_interval_s, features)
        if self.facts.timing:
            raise ValueError("LandingDecisions: wraps ShipLanding/Landing-v0 only")
        self.flight = flight or LandingFlight()

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        descend = int(np.asarray(action).reshape(())) == 1
        return self._run(lambda o: self.pilot(o, descend), self.steps_per_decision)

    def pilot(self, obs: NDArray[np.floating], descend: bool) -> NDArray[np.float32]:
        """The Landing-v0 action for one raw observation and one decision."""
        o = unpack_observation(np.asarray(obs), self.facts.layout)
        return landing_command(o, self.facts, self.flight, descend)


WRAPPERS: dict[str, type[_DecisionWrapper] | None] = {
    "timing_decisions": TimingDecisions,
    "landing_decisions": LandingDecisions,
    "none": None,
}


def resolve_wrapper(name: str, env_id: str) -> type[_DecisionWrapper] | None:
    """Wrapper class by name; ``auto`` picks by environment id."""
    if name == "auto":
        name = "timing_decisions" if "Timing" in env_id else "landing_decisions"
    if name not in WRAPPERS:
        raise ValueError(f"wrapper: unknown {name!r}; allowed: auto, {', '.join(WRAPPERS)}")
    return WRAPPERS[name]
