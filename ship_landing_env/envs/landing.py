"""``ShipLanding/Landing-v0``: fly the tilt-rotor down onto the moving deck."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from ship_landing_env.deck.rest import rest_ratios
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs.base import ShipLandingBase
from ship_landing_env.envs.deck_observer import fill_forecaster_names
from ship_landing_env.envs.docs import fill_docstring
from ship_landing_env.obs import ObservationLayout

__all__ = ["LandingEnv"]

MAX_HORIZONTAL_SPEED_MPS = 3.0
MAX_VERTICAL_SPEED_MPS = 2.0
MAX_YAW_RATE_RADPS = 0.5
START_STATION_M = 3.0
"""Height above the pad that ``reset(options={"start_scale": 0})`` starts at (m)."""


class LandingEnv(ShipLandingBase):
    """
    ## Description

    A quad tilt-rotor UAV in VTOL mode (7 kg, 2 m span; PyBullet rigid body at
    240 Hz) hovers over the flight deck of a frigate that heaves, pitches and
    rolls by a composite-sine deck model. The agent must put the landing gear on
    the pad during a deck **rest period**. The deck forecast of a forecaster
    (default ``"lstm"``, the shipped multi-horizon LSTM; ``"oracle"`` for the upper
    bound) is part of the observation. A built-in inner controller turns the
    action, a deck-relative velocity command, into nacelle tilt and rotor speeds;
    forward/backward acceleration comes from nacelle tilt (the fuselage stays
    level), lateral from roll.

    ## Action Space

    ``Box(-1, 1, (4,), float32)``, scaled linearly:

    | Index | Action | Scale (at ±1) | Unit | Frame |
    |---|---|---|---|---|
    | 0 | velocity rel. pad, x (forward) | 3.0 | m/s | level pad-heading |
    | 1 | velocity rel. pad, y (port) | 3.0 | m/s | level pad-heading |
    | 2 | velocity rel. pad, z (up) | 2.0 | m/s | level pad-heading |
    | 3 | yaw rate | 0.5 | rad/s | world z |

    A zero action holds station relative to the pad (the UAV follows the deck's
    heave). Invalid actions: NaN entries are replaced by 0, everything is then
    clipped to [-1, 1] (±inf becomes ±1); another shape than ``(4,)``, or entries
    that are not numbers, raise ``ValueError``.

    ## Observation Space

    ``Box(-inf, inf, (19 + 3·horizon,), float32)``; with the default forecaster
    (horizon 20) 79 entries. Named access: :func:`ship_landing_env.obs.unpack_observation`
    with ``env.unwrapped.layout``; forecast row spacing ``env.unwrapped.forecast_dt``.
    Deck channels are measured by the ship's motion sensor (``sensor_noise``,
    MRU-class by default: heave 5 cm, pitch/roll 0.02°; rates get the same
    standard deviations per second).

    The last three entries (the ship's anemometer: the wind over the deck) are
    present only with ``wind`` (the Irregular ids). With ``forecast_spread=True``
    the forecast's standard deviations (``3·horizon`` more entries, same rows and
    scaling) follow the forecast.

    {observation_table}

    ## Rewards

    Two reward functions, chosen by ``reward``; every term is in ``info`` as
    ``reward_<term>``, and the terms add up to the reward.

    ``reward="v0"`` (the ``-v0`` ids): ``reward = distance + speed + terminal`` with
    ``distance = −distance_weight · |pos_rel_pad| · dt``,
    ``speed = −speed_weight · |vel_rel_pad| · dt`` (dt = 1/control_hz) and
    ``terminal = +success_bonus`` on success, ``−failure_penalty`` on any other
    episode end (timeout included), 0 otherwise.

    ``reward="shaped"`` (the ``-v1`` ids; LunarLander-style, for RL from scratch):
    ``reward = horizontal + height + speed + terminal``, where the first three are
    the step's change of a potential (potential-based shaping, Ng et al. 1999, with
    γ = 1: over an episode they add up to Φ(end) − Φ(start), so they change how
    fast an agent learns, not which landing is best),
    ``Φ = −(horizontal_weight · |xy_rel_pad| + height_weight · max(z_rel_pad −
    gear_height, 0) + approach_speed_weight · |vel_rel_pad|)``, each term the change
    of its own part: ``horizontal`` (pad offset, level; weight 2.0 per m),
    ``height`` (gear height above the pad; 1.0 per m), ``speed`` (speed relative
    to the pad; 1.0 per m/s). ``terminal`` as for ``"v0"``, except that a touchdown
    on the gear that fails a landing limit (outcomes ``hard_landing``, ``tipped``,
    ``off_pad``, ``outside_rest_period``) is penalised by how far outside the
    limits it was: ``−failure_penalty · clip(excess / rest_excess_scale, 0.1, 1)``,
    where ``excess`` is the sum, over the touchdown's ratios to their limits, of
    ``max(ratio − 1, 0)``: sink rate / ``max_sink_rate_mps``, miss distance /
    ``max_miss_distance_m``, tilt / ``max_tilt_rad``, and the largest rest ratio
    (|roll|, |pitch| and |pad vertical speed| as fractions of their limits) over the
    touchdown and securing time (``rest_excess_scale`` 1.0: a touchdown at twice a
    limit is a full failure). Every limit missed adds to it, so getting any one of
    them right pays.
    A near miss thus costs less than a crash, a bounce or a timeout, which gives an
    agent a gradient towards soft, centred landings in the rest periods. With
    ``rest_weight`` > 0 (default 0, off) a fifth term, ``rest``, is the change of
    ``Φ_rest = −rest_weight · clip(1 − height / rest_zone_m, 0, 1) · clip(r − 1, 0, 1)``,
    where ``r`` is the deck's largest rest ratio now (|roll|, |pitch| and |pad
    vertical speed| over their limits): being low over a deck that is not at rest
    costs at once, not only at touchdown, and climbing away pays it back. A landing
    in a rest period collects 0 from it in all. The terms use the
    simulator's truth (the reward is the designer's, not the agent's), at the end
    of the step (after the securing time when one was flown). Starting 8–12 m
    above the pad and up to 4.2 m off it, a landing on the pad collects about
    +8 to +20 of shaping in all; success is +100, any other end −50.

    ## Starting State

    Hovering (rotors at hover speed, nacelles level, at rest in the world) 8–12 m
    above the pad, within ±3 m of it in x and y, yaw within ±15°. A new random
    ``sea_state_5`` sea (Table 1 of the source paper) each episode, or the named
    preset, at a random phase (ship time uniform in [0, 1000) s); the sensor
    history is prefilled with samples from before the start.

    ``reset(options={"start_scale": s})`` (``s`` in [0, 1], default 1; a training
    aid for start-state curricula) draws the same start and shrinks it towards
    the station 3 m above the pad: the x, y offsets and the yaw times ``s``, the
    height ``3 + s · (z − 3)`` m. ``s = 0`` starts centred 3 m above the pad.

    ## Episode End

    *Terminated* at the first contact with the ship (judged as a touchdown, see
    outcomes), when the UAV tilts beyond 60° (``crash``), or when it leaves the
    arena (more than 40 m from the pad horizontally, 40 m above it, or 3 m
    below it: ``out_of_bounds``). *Truncated* only by the time limit
    (``episode_seconds``, default 300 s = 9,000 steps at 30 Hz; the env counts
    it itself, it is not registered with ``max_episode_steps``): ``timeout``.
    The final ``info`` holds ``is_success`` (bool), ``outcome`` and
    ``touchdown`` (dict, or None without a touchdown).

    Outcomes at a touchdown, first failing check wins: ``crash`` (anything but
    the landing gear touched the ship), ``hard_landing`` (sink rate relative to
    the deck > 1.5 m/s), ``tipped`` (UAV tilt relative to the deck > 10°),
    ``off_pad`` (touchdown point > 1.0 m from the pad centre), ``outside_rest_period``
    (the deck not at rest at touchdown or during the 2-s securing time after it:
    |roll| ≤ 3°, |pitch| ≤ 2°, |pad vertical speed| ≤ 1.0 m/s by default), else
    ``success``.

    ## Arguments

    ``gym.make("ShipLanding/Landing-v0", **kwargs)``:

    - ``sea``: the name of a sea of :mod:`ship_landing_env.deck.registry` (default
      ``"sea_state_5"``) or a ``CompositeSineDeck``:

      {seas}

    - ``forecaster``: a name of ``predictors.forecaster_names()``, ``"oracle"``, an
      instance (``dt``, ``window``, ``horizon``, ``predict``) or ``None`` (no forecast
      block). The names:
      {forecaster_names}.
    - ``forecast_spread``: ``False`` (default) or ``True``: add the forecast's standard
      deviations to the observation (a forecaster with ``predict_distribution``:
      {spread_forecasters}; zeros for ``"oracle"``).
    - ``sensor_noise``: ``"mru"`` (default), ``"none"`` or three standard deviations.
    - ``rest_criteria``: ``RestCriteria`` or a dict of its fields; ``landing_criteria``:
      ``LandingCriteria``.
    - ``lever_arm``: pad position (x fwd, y port) from the ship's centre of rotation,
      m, x in [−70, 70], y in [−7, 7]; default (0, 0).
    - ``control_hz``: a divisor of 240 from 10 to 240 (default 30).
    - ``episode_seconds`` (default 300), ``render_mode`` (``None``, ``"rgb_array"``, ``"human"``).
    - ``reward``: ``"v0"`` (default, the ``-v0`` ids) or ``"shaped"`` (the ``-v1`` ids).
    - ``distance_weight`` (0.05), ``speed_weight`` (0.02) (``"v0"`` only),
      ``horizontal_weight`` (2.0), ``height_weight`` (1.0), ``approach_speed_weight``
      (1.0), ``rest_excess_scale`` (1.0), ``rest_weight`` (0.0, 0–1000), ``rest_zone_m``
      (2.0, 0.1–20) (``"shaped"`` only), ``success_bonus`` (100),
      ``failure_penalty`` (50).

    Read-only attributes for policies and evaluators (on ``env.unwrapped``):
    ``layout`` (:class:`~ship_landing_env.obs.ObservationLayout`), ``forecast_dt``,
    ``forecast_horizon``, ``control_dt``, ``rest``, ``limits``, ``lever_arm``,
    ``episode_seconds``, ``params`` (vehicle), and per episode ``model`` (the deck
    model), ``t0`` (ship time at reset) and ``t`` (seconds since reset).
    - ``sea_options``: forwarded to ``deck_model`` for every draw (for
      ``"irregular"``: ``sea_state``, ``heading_deg``, ``speed_kn``, …; a range or
      ``None`` is drawn per episode).
    - ``sensing``: ``"ideal"`` (v0: the truth passes through), ``"realistic"``
      (v1), a dict of per-sensor overrides or a ``SensorSuite``
      (:mod:`ship_landing_env.envs.sensing`).
    - ``wind``: ``None`` (still air, v0 and the sine v1 ids) or
      ``{"speed_kn": ..., "direction_deg": ..., "turbulence": ..., "airwake": ...}``
      (:class:`ship_landing_env.sim.wind.WindSpec`; ranges drawn per episode): the
      wind over the deck (true wind + the ship's speed), Dryden turbulence, the
      hangar's airwake, air-relative drag and rotor inflow, also on the deck during
      the securing time, and three anemometer entries at the end of the observation.
    - ``mixer``: ``"clip"`` (v0) or ``"priority"`` (v1); ``touchdown``:
      ``"first_contact"`` (v0) or ``"flown"`` (v1, :mod:`ship_landing_env.envs.securing`).

    ## Version History

    {version_history}
    """

    reward_terms: tuple[str, ...] = ("distance", "speed", "terminal")
    REWARDS = ("v0", "shaped")
    SHAPED_TERMS = ("horizontal", "height", "speed", "terminal")
    POTENTIAL_TERMS = ("horizontal", "height", "speed", "rest")
    """The parts of Φ, in order (``rest`` only with ``rest_weight`` > 0)."""
    GRADED = ("hard_landing", "tipped", "off_pad", "outside_rest_period")
    """Touchdown outcomes whose shaped terminal penalty is graded by the excess."""

    def __init__(
        self,
        *,
        distance_weight: float = 0.05,
        speed_weight: float = 0.02,
        reward: str = "v0",
        horizontal_weight: float = 2.0,
        height_weight: float = 1.0,
        approach_speed_weight: float = 1.0,
        rest_excess_scale: float = 1.0,
        rest_weight: float = 0.0,
        rest_zone_m: float = 2.0,
        **kwargs: Any,
    ) -> None:
        self.distance_weight = cfg.check_range("distance_weight", distance_weight, 0.0, 1e3, False)
        self.speed_weight = cfg.check_range("speed_weight", speed_weight, 0.0, 1e3, False)
        self.reward = cfg.check_choice("reward", reward, list(self.REWARDS))
        self.potential_weights = tuple(
            cfg.check_range(name, value, 0.0, 1e3, False)
            for name, value in (
                ("horizontal_weight", horizontal_weight),
                ("height_weight", height_weight),
                ("approach_speed_weight", approach_speed_weight),
            )
        )
        self.rest_excess_scale = cfg.check_range("rest_excess_scale", rest_excess_scale, 0.01, 1e3)
        self.rest_weight = cfg.check_range("rest_weight", rest_weight, 0.0, 1e3, False)
        self.rest_zone_m = cfg.check_range("rest_zone_m", rest_zone_m, 0.1, 20.0, False)
        if self.rest_weight and self.reward != "shaped":
            raise ValueError(
                f"rest_weight: needs reward='shaped' (got reward={self.reward!r}); "
                "leave it at 0 for the 'v0' reward"
            )
        self._rest_excess: float | None = None
        if self.reward == "shaped":
            self.reward_terms = self.SHAPED_TERMS
            if self.rest_weight:
                self.reward_terms = (*self.POTENTIAL_TERMS, "terminal")
        super().__init__(**kwargs)
        extra: dict[str, Any] = {}
        if reward != "v0":  # the -v0 ids keep their pickled keywords exactly
            extra = dict(
                reward=reward,
                horizontal_weight=horizontal_weight,
                height_weight=height_weight,
                approach_speed_weight=approach_speed_weight,
                rest_excess_scale=rest_excess_scale,
            )
            if rest_weight:  # the v1 ids keep their pickled keywords too
                extra.update(rest_weight=rest_weight, rest_zone_m=rest_zone_m)
        EzPickle.__init__(
            self, distance_weight=distance_weight, speed_weight=speed_weight, **extra, **kwargs
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._potential_parts: tuple[float, ...] = (0.0,) * (4 if self.rest_weight else 3)
        self._start_scale = 1.0

    RESET_OPTIONS = ("start_scale",)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        scale = cfg.check_reset_options(options, self.RESET_OPTIONS).get("start_scale", 1.0)
        self._start_scale = cfg.check_range("options['start_scale']", scale, 0.0, 1.0, False)
        obs, info = super().reset(seed=seed, options=options)
        self._potential_parts = self._potential()
        return obs, info

    def _start_offset(self, rng: np.random.Generator) -> tuple[tuple[float, float, float], float]:
        x, y = rng.uniform(-3.0, 3.0, size=2)
        z = rng.uniform(8.0, 12.0)
        yaw = rng.uniform(-math.radians(15.0), math.radians(15.0))
        s = self._start_scale
        if s != 1.0:  # a start-state curriculum: the same draw, nearer the station
            x, y, yaw = s * x, s * y, s * yaw
            z = START_STATION_M + s * (z - START_STATION_M)
        return (float(x), float(y), float(z)), float(yaw)

    def _command(self, action: Any) -> tuple[tuple[float, float, float], float]:
        a = cfg.check_landing_action(action)
        # NaN → 0, then clip (±inf → ±1); plain floats are faster than numpy here
        vx, vy, vz, wz = (0.0 if v != v else -1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in a)
        h, v = MAX_HORIZONTAL_SPEED_MPS, MAX_VERTICAL_SPEED_MPS
        return (vx * h, vy * h, vz * v), wz * MAX_YAW_RATE_RADPS

    def _shaped_terms(self) -> dict[str, float]:
        if self.reward == "shaped":
            return self._potential_terms()
        dist = math.sqrt(sum(v * v for v in self.scene.rel))
        speed = math.sqrt(sum(v * v for v in self.scene.vel_rel))
        return {
            "distance": -self.distance_weight * dist * self.control_dt,
            "speed": -self.speed_weight * speed * self.control_dt,
        }

    def _episode_end(self, s: Any, event: Any) -> tuple[str | None, Any]:
        outcome, rec = super()._episode_end(s, event)
        self._rest_excess = None
        if self.reward == "shaped" and outcome in self.GRADED and rec is not None:
            lim = self.limits
            ratios = (
                max(float(rec["sink_rate_mps"]), 0.0) / lim.max_sink_rate_mps,
                float(rec["miss_distance_m"]) / lim.max_miss_distance_m,
                math.radians(float(rec["tilt_rel_deck_deg"])) / lim.max_tilt_rad,
                self._touchdown_rest_excess(float(rec["time_s"])) + 1.0,
            )
            self._rest_excess = sum(max(r - 1.0, 0.0) for r in ratios)
        return outcome, rec

    def touchdown_rest_ratios(self, time_s: float) -> tuple[float, float, float]:
        """Largest (roll, pitch, pad vertical speed) rest ratios of the true deck over
        a touchdown at ``time_s`` (s into the episode) and the securing time after it;
        the deck is at rest there where all three are ≤ 1."""
        ts = self.t0 + time_s + np.linspace(0.0, self.rest.securing_time_s, 101)
        motion = np.asarray(self.model.motion(ts))
        vz = self.model.pad_vertical_velocity(ts, self.lever_arm)
        roll, pitch, pad = rest_ratios(motion[:, 2], motion[:, 1], vz, self.rest)
        return float(np.max(roll)), float(np.max(pitch)), float(np.max(pad))

    def _touchdown_rest_excess(self, time_s: float) -> float:
        """Largest rest ratio over the touchdown and securing time, minus 1 (true model)."""
        return max(self.touchdown_rest_ratios(time_s)) - 1.0

    def _terminal_reward(self, outcome: str | None) -> float:
        if self._rest_excess is not None and outcome in self.GRADED:
            graded = min(max(self._rest_excess / self.rest_excess_scale, 0.1), 1.0)
            return -self.failure_penalty * graded
        return super()._terminal_reward(outcome)

    def _potential(self) -> tuple[float, ...]:
        """The parts of Φ (horizontal, height, speed, and with ``rest_weight`` rest) at
        the current truth."""
        (dx, dy, dz), v = self.scene.rel, self.scene.vel_rel
        wh, wz, wv = self.potential_weights
        height = max(dz - self.params.gear_height_m, 0.0)
        speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        parts = (-wh * math.hypot(dx, dy), -wz * height, -wv * speed)
        if not self.rest_weight:
            return parts
        near = 1.0 - height / self.rest_zone_m
        if near <= 0.0:
            return (*parts, 0.0)
        excess = min(max(self.deck_rest_ratio() - 1.0, 0.0), 1.0)
        return (*parts, -self.rest_weight * near * excess)

    def deck_rest_ratio(self) -> float:
        """The true deck's largest rest ratio now (|roll|, |pitch| and |pad vertical
        speed| over their limits, :func:`~ship_landing_env.deck.rest.rest_ratios`)."""
        c, s = self.rest, self._deck_state
        return max(
            abs(s[2]) / c.max_roll_rad,
            abs(s[1]) / c.max_pitch_rad,
            abs(self.deck.velocity[2]) / c.max_pad_vertical_speed_mps,
        )

    def _potential_terms(self) -> dict[str, float]:
        """Potential-based shaping: each term is the step's change of its part of Φ."""
        now, before = self._potential(), self._potential_parts
        self._potential_parts = now
        return {k: now[i] - before[i] for i, k in enumerate(self.POTENTIAL_TERMS[: len(now)])}


fill_docstring(LandingEnv, ObservationLayout(20, wind=True))
fill_forecaster_names(LandingEnv)
