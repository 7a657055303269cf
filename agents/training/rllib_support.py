"""The pieces of an RLlib run that execute on Ray's workers: the env creator and the
success-rate callback (``scripts/train_rllib.py`` trains RLlib PPO with them;
``docs/rllib.md`` is the guide).

They live in this installed package, not in the script, because RLlib's
EnvRunners on other processes and machines import them by name: every node of a
cluster needs ``pip install 'ship-landing-env[rllib]'``, and nothing else.

* :func:`make_env` makes the env from ``env_config`` by the ``ship_landing_env:``
  id (``gym.make("ship_landing_env:ShipLanding/Timing-v1")``), which imports the
  package, and so registers its ids, in whichever worker runs it: Gymnasium's
  registry does not travel with a Ray actor. A decision wrapper
  (:mod:`agents.features.decisions`) can be named, as in ``scripts/train_agent.py``.
* :func:`log_success_rate` is an ``on_episode_end`` callback: RLlib reports returns
  and lengths but never reads ``info["is_success"]``; this logs the final step's
  ``is_success`` into the EnvRunner's metrics logger, so that every training
  result in which an episode ended has ``result["env_runners"]["success_rate"]``,
  reduced as RLlib reduces ``episode_return_mean``: in Ray 2.61 the mean over the
  episodes that ended in that iteration (at most the last
  ``metrics_num_episodes_for_smoothing``; with several EnvRunners the mean of
  their means), plus exact lifetime counts of successes and episodes.
* :func:`iteration_summary` picks the numbers a progress line needs from a result,
  with ``success_rate_lifetime`` (successes / episodes since the start).

Nothing here imports Ray or RLlib at import time (``ray.rllib`` does not import
under ``python -OO``, and this package must); the callback uses only the
episode's and metrics logger's methods.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

__all__ = [
    "ENV_NAME",
    "ENV_PREFIX",
    "NUM_EPISODES_JUDGED",
    "NUM_EPISODES_WITHOUT_IS_SUCCESS",
    "NUM_SUCCESSES",
    "SUCCESS_RATE",
    "iteration_summary",
    "log_success_rate",
    "make_env",
    "qualified_env_id",
    "register",
]

ENV_NAME = "ship_landing_env"
"""The name :func:`register` gives :func:`make_env` in Ray Tune's registry."""
ENV_PREFIX = "ship_landing_env:"
"""Gymnasium's ``module:id`` prefix: ``gym.make`` imports the module before the lookup."""
SUCCESS_RATE = "success_rate"
"""Metric key: the mean of the final ``is_success`` over the recent episodes."""
NUM_SUCCESSES = "num_successes_lifetime"
"""Metric key: episodes that ended with ``is_success`` true, since the start."""
NUM_EPISODES_JUDGED = "num_episodes_judged_lifetime"
"""Metric key: episodes whose final ``info`` had ``is_success``, since the start."""
NUM_EPISODES_WITHOUT_IS_SUCCESS = "num_episodes_without_is_success_lifetime"
"""Metric key: episodes whose final ``info`` had no ``is_success`` (logged only if any)."""


def qualified_env_id(env_id: str) -> str:
    """``env_id`` with the ``ship_landing_env:`` prefix (kept if already there)."""
    if not env_id or not env_id.strip():
        raise ValueError("env_id: empty")
    if ":" in env_id:
        if not env_id.startswith(ENV_PREFIX):
            raise ValueError(f"env_id: {env_id!r} names another module than ship_landing_env")
        return env_id
    return ENV_PREFIX + env_id


def make_env(env_config: Mapping[str, Any]) -> Any:
    """One env from RLlib's ``env_config`` (an ``EnvContext``, a ``dict``).

    Keys: ``env_id`` (default ``ShipLanding/Timing-v1``), optional ``wrapper``
    (``none``, ``auto``, ``timing_decisions``, ``landing_decisions``, or a pilot design
    of :mod:`agents.features.pilot`, ``vertical`` or ``residual``; default ``none``),
    ``decision_interval_s`` and ``features`` (decision wrappers), ``pilot`` (a dict of
    the pilot wrapper's keyword arguments: ``decision_hz``, ``stack``,
    ``max_sink_mps``, ``authority``, ``rule``, ``window_leads``); every other key is a ``gym.make``
    keyword argument (``episode_seconds``, ``sea``, ...).
    """
    import gymnasium as gym

    kwargs = dict(env_config)  # an EnvContext's worker/vector indices are attributes
    env_id = qualified_env_id(str(kwargs.pop("env_id", "ShipLanding/Timing-v1")))
    wrapper = str(kwargs.pop("wrapper", "none"))
    interval = float(kwargs.pop("decision_interval_s", 0.5))
    features = str(kwargs.pop("features", "touchdown_margins"))
    pilot = dict(kwargs.pop("pilot", None) or {})
    env = gym.make(env_id, **kwargs)
    if wrapper in ("vertical", "residual"):
        from agents.features.pilot import PILOT_WRAPPERS

        return PILOT_WRAPPERS[wrapper](env, **pilot)
    if wrapper != "none":
        from agents.features.decisions import resolve_wrapper

        wrap = resolve_wrapper(wrapper, env_id)
        if wrap is not None:
            env = wrap(env, decision_interval_s=interval, features=features)
    return env


def register(name: str = ENV_NAME) -> str:
    """Register :func:`make_env` under ``name`` in Ray Tune's registry (which Ray
    keeps in its cluster store, so EnvRunners anywhere find it); returns ``name``.
    Call after ``ray.init``."""
    from ray.tune.registry import register_env

    register_env(name, make_env)
    return name


def log_success_rate(
    *, episode: Any, metrics_logger: Any = None, env_runner: Any = None, **kwargs: Any
) -> None:
    """RLlib ``on_episode_end`` callback: log the final ``info["is_success"]``.

    Pass it as ``config.callbacks(on_episode_end=log_success_rate)``; in an
    ``RLlibCallback`` subclass, call it from ``on_episode_end(self, **kwargs)``.
    ``episode`` is the episode's last chunk (a ``SingleAgentEpisode``); its last
    info is the one of the step that ended it. Logs :data:`SUCCESS_RATE` (0 or 1,
    reduced by a mean over RLlib's episode window), :data:`NUM_SUCCESSES` and
    :data:`NUM_EPISODES_JUDGED`; an episode without ``is_success`` (a wrapper that
    drops ``info``) only counts in :data:`NUM_EPISODES_WITHOUT_IS_SUCCESS`, so it
    cannot pass for a failure.
    """
    if metrics_logger is None:  # the old API stack: not supported
        return
    info = episode.get_infos(-1)
    if not isinstance(info, Mapping) or "is_success" not in info:
        metrics_logger.log_value(NUM_EPISODES_WITHOUT_IS_SUCCESS, 1, reduce="lifetime_sum")
        return
    success = float(bool(info["is_success"]))
    metrics_logger.log_value(SUCCESS_RATE, success, window=_window(env_runner))
    metrics_logger.log_value(NUM_SUCCESSES, success, reduce="lifetime_sum")
    metrics_logger.log_value(NUM_EPISODES_JUDGED, 1, reduce="lifetime_sum")


def _window(env_runner: Any) -> int:
    """RLlib's own window for episode means: ``metrics_num_episodes_for_smoothing``
    shared among the EnvRunners (their windows are merged on the driver)."""
    config = getattr(env_runner, "config", None)
    episodes = int(getattr(config, "metrics_num_episodes_for_smoothing", 100) or 100)
    runners = int(getattr(config, "num_env_runners", 0) or 1)
    return max(1, math.ceil(episodes / runners))


def _number(value: Any) -> float | None:
    """A finite float, or None (a metric not logged yet, NaN)."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        return None
    return out if math.isfinite(out) else None


def iteration_summary(result: Mapping[str, Any]) -> dict[str, Any]:
    """The progress numbers of one ``algo.train()`` result: iteration, env steps
    (lifetime), episodes (this iteration and lifetime), ``episode_return_mean``,
    ``success_rate`` (this iteration's), ``success_rate_lifetime`` and the lifetime
    counts behind it (the rates are None until an episode ended)."""
    runners = result.get("env_runners", {}) or {}
    successes = int(_number(runners.get(NUM_SUCCESSES)) or 0)
    judged = int(_number(runners.get(NUM_EPISODES_JUDGED)) or 0)
    steps = _number(runners.get("num_env_steps_sampled_lifetime"))
    if steps is None:
        steps = _number(result.get("num_env_steps_sampled_lifetime"))
    return {
        "iteration": int(result.get("training_iteration", 0)),
        "env_steps": int(steps or 0),
        "episodes": int(_number(runners.get("num_episodes")) or 0),
        "episodes_lifetime": int(_number(runners.get("num_episodes_lifetime")) or 0),
        "episode_return_mean": _number(runners.get("episode_return_mean")),
        "episode_len_mean": _number(runners.get("episode_len_mean")),
        SUCCESS_RATE: _number(runners.get(SUCCESS_RATE)),
        "success_rate_lifetime": successes / judged if judged else None,
        NUM_SUCCESSES: successes,
        NUM_EPISODES_JUDGED: judged,
        NUM_EPISODES_WITHOUT_IS_SUCCESS: int(
            _number(runners.get(NUM_EPISODES_WITHOUT_IS_SUCCESS)) or 0
        ),
        "time_total_s": _number(result.get("time_total_s")),
    }
