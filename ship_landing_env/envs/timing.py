"""``ShipLanding/Timing-v0``: decide *when* to commit to a fixed descent."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from ship_landing_env.envs import config as cfg
from ship_landing_env.envs.base import ShipLandingBase
from ship_landing_env.envs.docs import fill_docstring
from ship_landing_env.obs import ObservationLayout

__all__ = ["TimingEnv"]

POSITION_GAIN = 1.0
"""Station-keeping and profile-tracking gain (1/s)."""
MAX_STATION_SPEED_MPS = 2.0


class TimingEnv(ShipLandingBase):
    """
    ## Description

    The same world as ``ShipLanding/Landing-v0`` (tilt-rotor, moving frigate
    deck, sensor, forecaster in the observation), with the flying done by a
    built-in controller: it holds station ``hold_height_m`` (default 4 m, centre
    of mass) above the pad, tracking the pad's heave and drift. The agent only
    decides **when to commit** to the descent, the decision the deck forecast
    exists for. On commit the controller flies a fixed profile: the height above
    the pad falls at a constant rate relative to the deck, ``(hold_height_m −
    gear height 0.39 m) / descent_duration_s`` (0.90 m/s by default), so the gear
    reaches the deck about **descent_duration_s (default 4.0 s) after the
    commit** (measured 3.9–4.1 s over 40 random seas); the profile keeps
    descending until contact. A commit is **irreversible** (no wave-off).

    ## Action Space

    ``Discrete(2)``: 0 = hold station, 1 = commit (ignored once committed).
    Python and numpy integers and 0-d integer arrays are accepted; anything
    outside ``Discrete(2)`` (2, -1, NaN, 1.0, ``"1"``) raises ``ValueError``.

    ## Observation Space

    The ``Landing-v0`` observation followed by two phase entries, ``committed``
    and ``descent_elapsed_s``; 81 entries with the default forecaster (horizon 20).
    Named access: :func:`ship_landing_env.obs.unpack_observation` with
    ``env.unwrapped.layout``; forecast row spacing ``env.unwrapped.forecast_dt``.

    The last three entries (the ship's anemometer: the wind over the deck) are
    present only with ``wind`` (the Irregular ids). With ``forecast_spread=True``
    the forecast's standard deviations follow the forecast (before the phase
    entries).

    {observation_table}

    ## Rewards

    ``reward = time + terminal``: ``time = −time_weight · dt`` (default 0) and
    ``terminal = +success_bonus`` on success, ``−failure_penalty`` on any other
    episode end (timeout included). Terms in ``info`` as ``reward_<term>``.

    ## Starting State

    Holding station at ``hold_height_m`` above the pad, within ±1 m of it in x
    and y; sea, phase and sensor history as in ``Landing-v0``.

    ## Episode End

    As ``Landing-v0`` (same outcomes and ``info`` keys): terminated at the first
    contact with the ship, a tilt beyond 60° or leaving the arena; truncated
    only by the time limit (``episode_seconds``, default 300 s): ``timeout``.

    ## Arguments

    All ``LandingEnv`` arguments (including ``sea_options``, ``sensing``,
    ``mixer`` and ``touchdown``) except the shaping weights, plus
    ``hold_height_m`` (in [1.5, 15], default 4.0), ``descent_duration_s``
    (in [1, 20], default 4.0) and ``time_weight`` (≥ 0, default 0).

    ## Version History

    {version_history}
    """

    reward_terms = ("time", "terminal")
    _timing = True

    def __init__(
        self,
        *,
        hold_height_m: float = 4.0,
        descent_duration_s: float = 4.0,
        time_weight: float = 0.0,
        **kwargs: Any,
    ) -> None:
        self.hold_height_m = cfg.check_range("hold_height_m", hold_height_m, 1.5, 15.0, False)
        self.descent_duration_s = cfg.check_range(
            "descent_duration_s", descent_duration_s, 1.0, 20.0, False
        )
        self.time_weight = cfg.check_range("time_weight", time_weight, 0.0, 1e3, False)
        super().__init__(**kwargs)
        EzPickle.__init__(
            self,
            **kwargs,
            hold_height_m=hold_height_m,
            descent_duration_s=descent_duration_s,
            time_weight=time_weight,
        )
        self.action_space = gym.spaces.Discrete(2)
        self.descent_rate_mps = (
            self.hold_height_m - self.params.gear_height_m
        ) / self.descent_duration_s

    def _start_offset(self, rng: np.random.Generator) -> tuple[tuple[float, float, float], float]:
        x, y = rng.uniform(-1.0, 1.0, size=2)
        return (float(x), float(y), self.hold_height_m), 0.0

    def _reset_task(self) -> None:
        self.committed = False
        self.commit_t = 0.0

    def _observe_task(self) -> None:
        lay = self.layout
        self._obs[lay.committed] = 1.0 if self.committed else 0.0
        self._obs[lay.descent_elapsed] = (self.t - self.commit_t) if self.committed else 0.0

    def _command(self, action: Any) -> tuple[tuple[float, float, float], float]:
        if cfg.check_commit_action(action) and not self.committed:
            self.committed, self.commit_t = True, self.t
        x, y, z = self.sensing.rel  # the station keeper flies on sensed signals only
        vx, vy = -POSITION_GAIN * x, -POSITION_GAIN * y
        vh = math.hypot(vx, vy)
        if vh > MAX_STATION_SPEED_MPS:
            vx, vy = vx * MAX_STATION_SPEED_MPS / vh, vy * MAX_STATION_SPEED_MPS / vh
        if self.committed:
            z_ref = self.hold_height_m - self.descent_rate_mps * (self.t - self.commit_t)
            vz = -self.descent_rate_mps + POSITION_GAIN * (z_ref - z)
        else:
            vz = POSITION_GAIN * (self.hold_height_m - z)
        vz = min(max(vz, -MAX_STATION_SPEED_MPS), MAX_STATION_SPEED_MPS)
        return (vx, vy, vz), -1.0 * self.sensing.att[2]

    def _shaped_terms(self) -> dict[str, float]:
        return {"time": -self.time_weight * self.control_dt}


fill_docstring(TimingEnv, ObservationLayout(20, timing=True, wind=True))
