"""The ``-v2`` environments: the same tasks flown by an autopilot-class vehicle in the
wind and sea that a real ship meets.

``-v2`` is a configuration of new components beside the ``-v1`` ones, never a flag
inside them (the ``-v0``/``-v1`` ids keep their code paths and their episode
digests, ``tests/envs/test_v0_frozen.py`` and ``test_v1_frozen.py``):

* **air**: :class:`~ship_landing_env.sim.marine_wind.MarineWind` (surface-layer
  turbulence over the sea from the friction velocity, airwake turbulence with its
  own intensity per component) acting on the tilt-rotor's rotors, fuselage and
  wing (:func:`~ship_landing_env.sim.wing.air_force_tiltrotor`);
* **estimation and control**: :class:`~ship_landing_env.envs.sensing_v2.AutopilotSensing`
  (an IMU-aided relative-navigation filter on delayed RTK fixes) and
  :class:`~ship_landing_env.sim.autopilot.AutopilotController` (PI velocity loops
  with anti-windup and drag feed-forward, PX4's gains as the reference), the
  ``priority`` mixer;
* **touchdown**: the landing gear of :class:`~ship_landing_env.envs.gear.GearDesign`
  (contact compliance and a hard-landing limit derived from its stroke and load
  factor), the sink rate measured at the gear's contact points;
* **sea** (the Irregular ids): :func:`~ship_landing_env.seas.ship_sea.ship_sea_deck`,
  a wind sea aligned with the episode's wind plus swell, the ship on a recovery
  course, with sway and yaw and the pad on the flight deck above the centre of
  gravity (:class:`~ship_landing_env.sim.ship_kinematics.ShipKinematics`).

The random draws of a reset come in this order: the true wind (speed, direction),
the sea (built for that wind), the sea's phase, the start, the sensors, the gusts.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from ship_landing_env import FLIGHT_DECK_LEVER_ARM
from ship_landing_env.deck import deck_model, preset_options
from ship_landing_env.deck.kinematics import DeckKinematics, DeckPose, deck_pose
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs.base import DeckState, ShipLandingBase
from ship_landing_env.envs.docs import V2_VERSION_HISTORY, fill_docstring
from ship_landing_env.envs.gear import GearDesign, gear_sink_rate
from ship_landing_env.envs.judge import TouchdownRecord
from ship_landing_env.envs.landing import LandingEnv
from ship_landing_env.envs.sensing_v2 import AutopilotSensing
from ship_landing_env.envs.timing import MAX_STATION_SPEED_MPS, POSITION_GAIN, TimingEnv
from ship_landing_env.obs import ObservationLayout
from ship_landing_env.seas.ship_sea import ShipSeaDeck
from ship_landing_env.seas.ships import DEFAULT_SHIP, SHIP_CLASSES, ShipClass, ship_class
from ship_landing_env.sim.autopilot import AutopilotController
from ship_landing_env.sim.descent import CappedDescent, CappedDescentParams
from ship_landing_env.sim.marine_wind import MarineWind, MarineWindSpec
from ship_landing_env.sim.ship_kinematics import ShipKinematics
from ship_landing_env.sim.wind import KNOT_MPS, body_air_velocity
from ship_landing_env.sim.wing import WingParams, air_force_tiltrotor
from ship_landing_env.sim.world import ContactEvent, UavState

__all__ = ["LandingEnvV2", "ShipLandingV2", "TimingEnvV2"]

Vec3 = tuple[float, float, float]
_ZERO: Vec3 = (0.0, 0.0, 0.0)

LANDING_ROLL_HEIGHT_M = 1.0
"""Below this estimated gear height over the pad (m) the autopilot limits its roll
demand to :data:`LANDING_ROLL_LIMIT_RAD`, the final phase of the Timing descent."""
LANDING_ROLL_LIMIT_RAD = math.radians(5.0)
"""The landing roll limit (a tilt-rotor rolls for lateral acceleration; forward
acceleration comes from nacelle tilt): the UAV touches down nearly level with the
deck, as PX4's landing tilt limit ``MPC_TILTMAX_LND`` keeps a multicopter. On the
validation seed (313, 60 oracle episodes, ``results/eval/v2/validation/roll_limit.json``)
5°, 8° and no limit landed alike (54, 55 and 54); 5° is kept for the fewest tipped
touchdowns (0, 1 and 2)."""


class ShipLandingV2(ShipLandingBase):
    """The ``-v2`` components on the shared env machinery (see the module docstring).

    Arguments beyond :class:`~ship_landing_env.envs.base.ShipLandingBase`'s:
    ``wind`` is a :class:`~ship_landing_env.sim.marine_wind.MarineWindSpec` or a
    dict of its fields (``None``: still air); ``gear`` a
    :class:`~ship_landing_env.envs.gear.GearDesign` or a dict of its fields;
    ``landing_criteria`` may also name a preset of
    :data:`~ship_landing_env.envs.gear.LANDING_CRITERIA_PRESETS`."""

    kin: Any  # ShipKinematics or _PlanarKinematics
    sensing: AutopilotSensing  # type: ignore[assignment]
    wind: MarineWind  # type: ignore[assignment]

    def __init__(
        self,
        *,
        wind: Any = None,
        gear: Any = None,
        landing_criteria: Any = "gear_limit",
        **kwargs: Any,
    ) -> None:
        self.gear = _gear(gear)
        criteria = _criteria(landing_criteria, self.gear)
        self.ship = _sea_ship(kwargs.get("sea"), kwargs.get("sea_options"))
        if self.ship is not None and self.ship.name != DEFAULT_SHIP:
            # the registered pad (the frigate's flight deck) stands for "the ship's flight deck"
            if tuple(kwargs.get("lever_arm", ())) == FLIGHT_DECK_LEVER_ARM:
                kwargs["lever_arm"] = self.ship.flight_deck_lever_arm_m
        super().__init__(wind=None, landing_criteria=criteria, **kwargs)
        EzPickle.__init__(self, wind=wind, gear=gear, landing_criteria=landing_criteria, **kwargs)
        self.wind = MarineWind(MarineWindSpec.from_spec(wind))
        if self.wind.spec is not None:
            self.layout = ObservationLayout(
                self.forecast_horizon, timing=self._timing, wind=True, spread=self.observer.spread
            )
            self.observation_space = gym.spaces.Box(
                -np.inf, np.inf, (self.layout.size,), np.float32
            )
            self._obs = np.zeros(self.layout.size, dtype=np.float32)
        self.sensing = AutopilotSensing(
            kwargs.get("sensing", "realistic"), self.lever_arm, control_dt=self.control_dt
        )
        self.autopilot = AutopilotController(self.params, mixer=self.controller.mixer)
        self.wing = WingParams()
        if self.touchdown == "flown":
            self.world.set_gear_compliance(*self.gear.contact_params().per_leg())
        # a sea built for the wind (the ship sea: its wind sea comes from the wind's
        # direction) is drawn after the episode's wind, with that direction
        preset = self.sea_source.preset
        takes_wind = preset is not None and "wind_from_deg" in preset_options(preset)
        self._wind_sea = preset if takes_wind else None

    # --- reset -----------------------------------------------------------------
    def _reset_scene(self, rng: np.random.Generator) -> None:
        spec = self.wind.spec
        true_wind = spec.draw(rng) if spec is not None else (0.0, 0.0)
        if self._wind_sea is not None:
            wind_from_deg = math.degrees(true_wind[1])
            self.model = model = deck_model(
                self._wind_sea, rng=rng, wind_from_deg=wind_from_deg, **self.sea_source.options
            )
        else:
            self.model = model = self.sea_source.draw(rng)
        if isinstance(model, ShipSeaDeck):
            hull = SHIP_CLASSES[model.ship.ship if model.ship is not None else DEFAULT_SHIP]
            self.kin = ShipKinematics(model, self.lever_arm, hull.deck_height_above_g_m)
        else:
            self.kin = _PlanarKinematics(model, self.lever_arm)
        self.t0 = float(rng.uniform(0.0, 1000.0))
        self.t = 0.0
        self.steps = 0
        self._move_deck()
        self.world.set_deck(self.deck)
        offset, yaw = self._start_offset(rng)
        pos = tuple(self.deck.position[i] + offset[i] for i in range(3))
        self.world.reset_uav(pos, yaw)  # type: ignore[arg-type]
        self._reset_task()
        self._read_truth(self.world.uav_state())
        sn, obs = self.sensing, self.observer
        before = self.kin.state(self.t0 - sn.link_latency_s)
        link = sn.reset(rng, self.t0, self.scene.uav, before)
        obs.reset(model, link.stamp_s, rng, link, self._history_states(link.stamp_s))
        sea = getattr(model, "sea", None)
        ship_speed = KNOT_MPS * float(sea.speed_kn) if sea is not None else 0.0
        if spec is not None:
            self.wind.reset(rng, ship_speed, true_wind, self.t0)
        self.autopilot.reset()
        self._sensed_at, self._sensed_vel = self.t, self.scene.vel

    def _history_states(self, stamp_s: float) -> NDArray[np.float64]:
        """The true deck states at the observer's history times before ``stamp_s``: the
        observer keeps only their heave, pitch and roll (its noise draw covers all six
        columns), so the rates are left at zero when the kinematics give positions alone."""
        times = self.observer.history_times(stamp_s)
        positions = getattr(self.kin, "positions", None)
        if positions is None:
            return np.asarray(self.kin.states(times))
        states = np.zeros((len(times), 6))
        states[:, :3] = positions(times)
        return states

    # --- deck ------------------------------------------------------------------
    def _deck_at(self, ship_time: float) -> tuple[DeckState, DeckPose]:
        return self.kin.state(ship_time), self.kin.pose(ship_time)

    def _deck_poses(self, ship_times: NDArray[np.float64]) -> list[DeckPose]:
        poses: list[DeckPose] = self.kin.poses(ship_times)
        return poses

    # --- sensing and control ---------------------------------------------------------
    def _sense(self) -> None:
        ts, dt = self.t0 + self.t, self.t - self._sensed_at
        v0, v1 = self._sensed_vel, self.scene.vel
        acc = _ZERO
        if dt > 0.0:
            acc = ((v1[0] - v0[0]) / dt, (v1[1] - v0[1]) / dt, (v1[2] - v0[2]) / dt)
        self._sensed_at, self._sensed_vel = self.t, v1
        link = self.sensing.update(ts, self.scene.uav, self._deck_state, acc)
        self.observer.receive(link)

    def _controller_command(
        self, vel_cmd: tuple[float, float, float], yaw_rate: float
    ) -> tuple[list[float], float]:
        sn, ts = self.sensing, self.t0 + self.t
        low = sn.rel[2] - self.params.gear_height_m <= LANDING_ROLL_HEIGHT_M
        self.autopilot.max_roll_rad = LANDING_ROLL_LIMIT_RAD if low else None
        pad_vel = sn.pad_velocity(ts)
        air = _ZERO
        if self.wind.spec is not None:  # the anemometer's wind over the deck, minus our motion
            speed, frm = self.wind.anemometer(ts)
            v = sn.vel_rel
            air = (
                -speed * math.cos(frm) - v[0] - pad_vel[0],
                -speed * math.sin(frm) - v[1] - pad_vel[1],
                -v[2] - pad_vel[2],
            )
        return self.autopilot.command(
            vel_cmd, yaw_rate, sn.vel_rel, pad_vel, sn.pad_acceleration(ts), sn.att, sn.rates,
            self.world.tilt, air, self.control_dt,
        )  # fmt: skip

    def _air_force(self) -> tuple[float, float, float]:
        air = (
            _ZERO
            if self.wind.spec is None
            else self.wind.velocity_at(self.t0 + self.t, self.scene.rel)
        )
        vel_air = body_air_velocity(self.scene.rotation, self.scene.vel, air)
        return air_force_tiltrotor(
            vel_air, self.world.rotor_speeds, self.world.tilt, self.params, self.wing
        )

    # --- touchdown ---------------------------------------------------------------------
    def _touchdown_record(self, s: UavState, event: ContactEvent) -> TouchdownRecord:
        rec = super()._touchdown_record(s, event)
        rec["sink_rate_mps"] = float(
            gear_sink_rate(s, event.velocity_before, self.deck, self.gear.contact_points_body())
        )
        return rec


class _PlanarKinematics:
    """:class:`DeckKinematics` of a heave–pitch–roll deck with the pose interface of
    :class:`ShipKinematics` (the sine seas: no sway or yaw)."""

    def __init__(self, model: Any, lever_arm: tuple[float, float]) -> None:
        self._kin, self._lever = DeckKinematics(model), lever_arm
        self.state, self.states = self._kin.state, self._kin.states
        self.pad_vertical_acceleration = self._kin.pad_vertical_acceleration

    def pose(self, t: float) -> DeckPose:
        return deck_pose(self._kin.state(t), self._lever)

    def poses(self, times: NDArray[np.float64]) -> list[DeckPose]:
        return [deck_pose(s, self._lever) for s in self._kin.states(times)]


def _sea_ship(sea: Any, options: Any) -> ShipClass | None:
    """The ship class of a ``ship_sea`` preset's options (None for any other sea); a bad
    ``sea_options["ship"]`` raises ``ValueError`` naming the field, at make."""
    if sea != "ship_sea":
        return None
    name = options.get("ship", DEFAULT_SHIP) if isinstance(options, dict) else DEFAULT_SHIP
    try:
        return ship_class(name)
    except ValueError as err:
        raise ValueError(f"sea_options: {err}") from None


def _gear(value: Any) -> GearDesign:
    if value is None:
        return GearDesign()
    if isinstance(value, GearDesign):
        return value
    if isinstance(value, dict):
        return GearDesign(**value)
    raise cfg.ArgumentTypeError(
        f"gear: expected a GearDesign, a dict of its fields or None, got {value!r}"
    )


def _criteria(value: Any, gear: GearDesign) -> cfg.LandingCriteria:
    from ship_landing_env.envs.gear import landing_criteria_preset

    if isinstance(value, str):
        return landing_criteria_preset(value, gear)
    return cfg.check_landing_criteria(value)


class LandingEnvV2(LandingEnv, ShipLandingV2):
    """
    ## Description

    ``ShipLanding/Landing-v2`` and ``LandingIrregular-v2``: the ``Landing-v1``
    task (the agent flies the tilt-rotor down onto the pad with velocity
    commands) with the ``-v2`` components of :mod:`ship_landing_env.envs.v2`:
    the autopilot under the agent's commands, the tilt-rotor's wing, the gear's
    derived hard-landing limit, and on the Irregular id the ship sea in marine
    wind.

    ## Action Space

    As ``Landing-v1``: ``Box(-1, 1, (4,))``, the velocity command relative to the
    pad (x, y, z, scaled by 2, 2 and 1.5 m/s) and the yaw rate.

    ## Observation Space

    As ``Landing-v1``; the wind entries on the Irregular id.

    {observation_table}

    ## Rewards

    As ``Landing-v1`` (the potential-shaped reward).

    ## Episode End

    As ``Landing-v1``; ``hard_landing`` is judged against the gear's limit
    (``landing_criteria="gear_limit"``, 1.97 m/s at the gear's contact points).

    ## Arguments

    Those of :class:`~ship_landing_env.envs.landing.LandingEnv` and
    :class:`ShipLandingV2` (``wind``, ``gear``, ``landing_criteria``).

    ## Version History

    {version_history}
    """


class TimingEnvV2(TimingEnv, ShipLandingV2):
    """``ShipLanding/Timing-v2`` and ``TimingIrregular-v2``: decide when to commit,
    and when to wave off, with the ``-v2`` components (:mod:`ship_landing_env.envs.v2`).

    ## Action Space

    ``Discrete(3)``: 0 hold (station-keeping, or continue the descent once
    committed), 1 commit to the built-in descent, 2 wave off (abort the descent
    and climb back to the station height; counted in ``info["wave_offs"]``). A
    commit after a wave-off is allowed; 1 during a descent and 2 while holding
    change nothing.

    ## Descent

    :class:`~ship_landing_env.sim.descent.CappedDescent`: the gear's height over
    the pad follows a schedule from the commit (1.0 m/s relative to the deck, then
    0.7 m/s in the final metre) with a bounded catch-up; the pad's vertical motion
    is tracked (the autopilot's feed-forward from the filtered data link) and the
    final sink relative to the deck is capped at 1.0 m/s, half the gear's limit. The nominal
    commit-to-contact time is ``descent_duration_s`` (what the scripted rules
    time their commit by); the real one is ``info["descent_s"]`` at touchdown.

    ## Observation Space

    As ``Timing-v1``; the wind entries on the Irregular ids.

    {observation_table}

    ## Rewards

    As ``Timing-v1``: ``time + terminal``.

    ## Episode End

    As ``Timing-v1``; ``hard_landing`` is judged against the gear's limit.

    ## Arguments

    Those of :class:`ShipLandingV2` plus ``hold_height_m`` (in [1.5, 15], default
    4.0), ``descent`` (a :class:`~ship_landing_env.sim.descent.CappedDescentParams`
    or a dict of its fields) and ``time_weight`` (≥ 0, default 0).

    ## Version History

    {version_history}
    """

    _inits_not_called = (TimingEnv,)  # __init__ calls ShipLandingV2's, not TimingEnv's

    def __init__(
        self,
        *,
        hold_height_m: float = 4.0,
        descent: Any = None,
        time_weight: float = 0.0,
        **kwargs: Any,
    ) -> None:
        self.hold_height_m = cfg.check_range("hold_height_m", hold_height_m, 1.5, 15.0, False)
        self.time_weight = cfg.check_range("time_weight", time_weight, 0.0, 1e3, False)
        params = _descent_params(descent, self.hold_height_m)
        ShipLandingV2.__init__(self, **kwargs)
        EzPickle.__init__(
            self, **kwargs, hold_height_m=hold_height_m, descent=descent, time_weight=time_weight
        )
        self.action_space = gym.spaces.Discrete(3)
        self.descent = CappedDescent(params)
        self.descent_duration_s = float(self.descent.expected_duration_s())
        self.wave_offs = 0

    def _reset_task(self) -> None:
        super()._reset_task()
        self.wave_offs = 0
        self.descent.reset()

    def _command(self, action: Any) -> tuple[tuple[float, float, float], float]:
        a = check_timing_v2_action(action)
        if a == 1 and not self.committed:
            self.committed, self.commit_t = True, self.t
            self.descent.start()
        elif a == 2 and self.committed:
            self.committed = False
            self.wave_offs += 1
            self.descent.wave_off()
        x, y, z = self.sensing.rel  # the station keeper flies on sensed signals only
        vx, vy = -POSITION_GAIN * x, -POSITION_GAIN * y
        vh = math.hypot(vx, vy)
        if vh > MAX_STATION_SPEED_MPS:
            vx, vy = vx * MAX_STATION_SPEED_MPS / vh, vy * MAX_STATION_SPEED_MPS / vh
        pad_vz = self.sensing.pad_velocity(self.t0 + self.t)[2]
        vz = self.descent.command(z, pad_vz, self.t - self.commit_t)
        return (vx, vy, vz), -1.0 * self.sensing.att[2]

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(action)
        info["wave_offs"] = self.wave_offs
        rec = info.get("touchdown")
        if rec is not None and self.committed:
            info["descent_s"] = float(rec["time_s"]) - self.commit_t
        return obs, reward, terminated, truncated, info


def check_timing_v2_action(action: Any) -> int:
    """A Timing-v2 action: 0 hold, 1 commit, 2 wave off (what ``Discrete(3)``
    contains: Python and numpy integers and 0-d integer arrays)."""
    allowed = "Discrete(3) (0 hold, 1 commit, 2 wave off)"
    if isinstance(action, (int, np.integer)) and not isinstance(action, (bool, np.bool_)):
        value = int(action)
    elif isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu":
        value = int(action)
    else:
        raise cfg.ArgumentTypeError(f"action: must be in {allowed}, got {action!r}")
    if value not in (0, 1, 2):
        raise ValueError(f"action: must be in {allowed}, got {action!r}")
    return value


def _descent_params(value: Any, hold_height_m: float) -> CappedDescentParams:
    if value is None:
        return CappedDescentParams(hold_height_m=hold_height_m)
    if isinstance(value, CappedDescentParams):
        return value
    if isinstance(value, dict):
        return CappedDescentParams(**{"hold_height_m": hold_height_m, **value})
    raise cfg.ArgumentTypeError(
        f"descent: expected a CappedDescentParams, a dict of its fields or None, got {value!r}"
    )


fill_docstring(LandingEnvV2, ObservationLayout(20, wind=True), V2_VERSION_HISTORY)
fill_docstring(TimingEnvV2, ObservationLayout(20, timing=True, wind=True), V2_VERSION_HISTORY)
