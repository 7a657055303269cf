"""Shared machinery of the ShipLanding environments (world, deck, sensor, forecast,
episode end, reward bookkeeping, rendering). The public classes and their
documentation are in :mod:`ship_landing_env.envs.landing` and
:mod:`ship_landing_env.envs.timing`."""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import DeckKinematics, DeckPose, deck_pose
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs import securing
from ship_landing_env.envs.deck_observer import (
    DeckObserver,
    ObserverAttributes,
    resolve_forecaster,
)
from ship_landing_env.envs.geometry import (
    attitude_from_rotation,
    flight_outcome,
    near_ship,
    transpose_times,
)
from ship_landing_env.envs.judge import TouchdownRecord, judge_touchdown, touchdown_record
from ship_landing_env.envs.rendering import render_frame
from ship_landing_env.envs.sea import SeaSource
from ship_landing_env.envs.sensing import SensingPipeline
from ship_landing_env.obs import BASE_SIZE, ObservationLayout
from ship_landing_env.sim.controller import MIXERS, InnerController
from ship_landing_env.sim.vehicle import body_drag, load_vehicle_params
from ship_landing_env.sim.wind import KNOT_MPS, Wind, WindSpec, air_force, body_air_velocity
from ship_landing_env.sim.world import PHYSICS_HZ, ContactEvent, UavState, World, display_available

__all__ = ["ShipLandingBase"]

DeckState = tuple[float, float, float, float, float, float]
"""``(h, θ, φ, ḣ, θ̇, φ̇)`` of the deck model (m, rad, m/s, rad/s)."""


class ShipLandingBase(gym.Env[NDArray[np.float32], Any], ObserverAttributes, EzPickle):
    """Base class; see ``Landing-v0`` / ``Timing-v0`` for the documentation."""

    metadata: dict[str, Any] = {"render_modes": cfg.RENDER_MODES, "render_fps": 30}
    reward_terms: tuple[str, ...] = ("terminal",)
    _timing = False
    _inits_not_called: tuple[type, ...] = ()
    """Bases whose ``__init__`` a subclass's constructor skips (it calls another
    base's directly), so their keywords are not accepted (:meth:`accepted_keywords`)."""

    def __init__(
        self,
        *,
        sea: str | CompositeSineDeck = "sea_state_5",
        sea_options: dict[str, Any] | None = None,
        forecaster: Any = cfg.DEFAULT_FORECASTER,
        forecast_spread: bool = False,
        sensor_noise: str | Sequence[float] | None = "mru",
        rest_criteria: Any = None,
        landing_criteria: cfg.LandingCriteria | dict[str, float] | None = None,
        lever_arm: Sequence[float] = (0.0, 0.0),
        sensing: Any = "ideal",
        mixer: str = "clip",
        touchdown: str = "first_contact",
        wind: Any = None,
        control_hz: int = 30,
        episode_seconds: float = 300.0,
        success_bonus: float = 100.0,
        failure_penalty: float = 50.0,
        render_mode: str | None = None,
        **unknown: Any,
    ) -> None:
        if unknown:  # a keyword no constructor of the chain took
            cls = type(self)
            raise cfg.unknown_keyword_error(cls.__name__, list(unknown), cls.accepted_keywords())
        kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__", "unknown")}
        EzPickle.__init__(self, **kwargs)
        self.sea_source = SeaSource(sea, sea_options)
        self.sea = sea
        self.noise_std = cfg.check_sensor_noise(sensor_noise)
        self.rest = cfg.check_rest_criteria(rest_criteria)
        self.limits = cfg.check_landing_criteria(landing_criteria)
        self.lever_arm = cfg.check_lever_arm(lever_arm)
        self.control_hz = cfg.check_control_hz(control_hz)
        self.episode_seconds = cfg.check_range("episode_seconds", episode_seconds, 0.0, 86_400.0)
        self.success_bonus = cfg.check_range("success_bonus", success_bonus, 0.0, 1e6, False)
        self.failure_penalty = cfg.check_range("failure_penalty", failure_penalty, 0.0, 1e6, False)
        self.render_mode = cfg.check_render_mode(render_mode)
        self.metadata = {**self.metadata, "render_fps": self.control_hz}
        self.observer = DeckObserver(
            resolve_forecaster(forecaster),
            self.noise_std,
            forecast_spread,
            name=forecaster if isinstance(forecaster, str) else None,
        )
        self.sensing = SensingPipeline(sensing, self.lever_arm)
        self.wind = Wind(WindSpec.from_spec(wind))
        has_wind = self.wind.spec is not None
        self.layout = ObservationLayout(
            self.forecast_horizon, timing=self._timing, wind=has_wind, spread=self.observer.spread
        )
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.layout.size,), np.float32)
        self.substeps = PHYSICS_HZ // self.control_hz
        self.control_dt = 1.0 / self.control_hz
        self._substep_offsets = np.arange(self.substeps) / PHYSICS_HZ
        self.max_steps = int(round(self.episode_seconds * self.control_hz))
        self.params = load_vehicle_params()
        mixer = cfg.check_choice("mixer", mixer, MIXERS)
        self.controller = InnerController(self.params, mixer=mixer)
        self.touchdown = cfg.check_choice("touchdown", touchdown, ["first_contact", "flown"])
        gui = render_mode == "human" and display_available()
        if render_mode == "human" and not gui:
            gym.logger.warn("render_mode='human': no display found, running headless")
        self.world = World(self.params, gui=gui)
        if self.touchdown == "flown":
            gear = securing.GearParams()
            self.world.set_gear_compliance(*gear.per_leg())
        self._secured: securing.SecuringReport | None = None
        self._obs = np.zeros(self.layout.size, dtype=np.float32)
        self._ready = False

    @classmethod
    def accepted_keywords(cls) -> tuple[str, ...]:
        """The keyword arguments the constructor takes (``gym.make``'s keywords): the
        keyword parameters of every ``__init__`` along the class's MRO down to this
        base's (each passes the others on), the subclass's first."""
        names: list[str] = []
        for k in cls.__mro__:
            if not issubclass(k, ShipLandingBase) or k in cls._inits_not_called:
                continue
            init = vars(k).get("__init__")
            if init is None:
                continue
            params = inspect.signature(init).parameters.values()
            kw = inspect.Parameter.KEYWORD_ONLY
            names += [p.name for p in params if p.kind is kw and p.name not in names]
        return tuple(names)

    # --- reset -----------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        super().reset(seed=seed)
        self._reset_scene(self.np_random)
        self._observe()
        self._ready = True
        return self._obs.copy(), {"t": 0.0}

    def _reset_scene(self, rng: np.random.Generator) -> None:
        """Draw the episode (sea, phase, start, sensors, wind) from ``rng`` and read
        the first truth; the ``-v0``/``-v1`` order of random draws."""
        self.model = model = self.sea_source.draw(rng)
        self.kin = DeckKinematics(model)
        self.t0 = float(rng.uniform(0.0, 1000.0))  # random phase of the sea
        self.t = 0.0
        self.steps = 0
        obs, ideal = self.observer, self.sensing.ideal
        if ideal:  # the -v0 order of random draws
            obs.reset(model, self.t0, rng)
        self._deck_state = self.kin.state(self.t0)
        self.deck = deck_pose(self._deck_state, self.lever_arm)
        self.world.set_deck(self.deck)
        offset, yaw = self._start_offset(rng)
        pos = tuple(self.deck.position[i] + offset[i] for i in range(3))
        self.world.reset_uav(pos, yaw)  # type: ignore[arg-type]
        self._reset_task()
        self._read_truth(self.world.uav_state())
        before = self.kin.state(self.t0 - self.sensing.link_latency_s)
        link = self.sensing.reset(rng, self.t0, self._truth_tuple(), before)
        if link is not None:
            states = np.asarray(self.kin.states(obs.history_times(link.stamp_s)))
            obs.reset(model, link.stamp_s, rng, link, states)
        else:
            obs.measure(self._deck_state)
        sea = getattr(model, "sea", None)  # irregular seas carry the ship's speed
        ship_speed = KNOT_MPS * float(sea.speed_kn) if sea is not None else 0.0
        self.wind.reset(rng, ship_speed, 0.0, t0=self.t0)

    # --- step ------------------------------------------------------------------
    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        if not self._ready:
            raise RuntimeError("step: call reset() first")
        vel_cmd, yaw_rate = self._command(action)
        event = self._advance(vel_cmd, yaw_rate)
        state = self.world.uav_state()
        self.steps += 1
        self._read_truth(state)
        self._sense()
        self._observe()
        self._secured = None
        outcome, touchdown = self._episode_end(state, event)
        if self._secured is not None:  # the securing time was flown: observe its end
            self._read_truth(self.world.uav_state())
            self._sense()
            self._observe()
        terminated = outcome is not None and outcome != "timeout"
        truncated = outcome == "timeout"
        terms = self._shaped_terms()
        terms["terminal"] = self._terminal_reward(outcome)
        reward = float(sum(terms.values()))
        info: dict[str, Any] = {"t": self.t, **{f"reward_{k}": v for k, v in terms.items()}}
        if outcome is not None:
            self._ready = False
            info.update(is_success=outcome == "success", outcome=outcome, touchdown=touchdown)
            if self._secured is not None:
                info["securing"] = asdict(self._secured)
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), reward, terminated, truncated, info

    def _sense(self) -> None:
        """Sample the sensors at the current time; the observer gets the ship's data."""
        ts = self.t0 + self.t
        link = self.sensing.update(ts, self._truth_tuple(), self._deck_state)
        if link is None:  # ideal sensing: the first release's MRU stream
            self.observer.update(ts)
            self.observer.measure(self._deck_state)
        else:
            self.observer.receive(link)

    def _controller_command(
        self, vel_cmd: tuple[float, float, float], yaw_rate: float
    ) -> tuple[list[float], float]:
        """Rotor speeds and tilt from the controller, fed only what the sensing
        component provides (with ideal sensing: the truth, as in ``-v0``)."""
        sn, ts = self.sensing, self.t0 + self.t
        if sn.ideal:
            acc_z = self.kin.pad_vertical_acceleration(ts, self.lever_arm)
            return self.controller.command(
                vel_cmd, yaw_rate, self._vel, self.deck.velocity, acc_z, self._att,
                self._rates, self.world.tilt,
            )  # fmt: skip
        return self.controller.command(
            vel_cmd, yaw_rate, sn.vel_rel, (0.0, 0.0, 0.0), sn.pad_acceleration(ts),
            sn.att, sn.rates, self.world.tilt,
        )  # fmt: skip

    def _advance(self, vel_cmd: tuple[float, float, float], yaw_rate: float) -> ContactEvent | None:
        """Controller + physics substeps for one control period."""
        ts = self.t0 + self.t
        rotor, tilt_cmd = self._controller_command(vel_cmd, yaw_rate)
        drag = self._air_force()
        poses = self._deck_poses(ts + self._substep_offsets) if self._near_ship() else None
        event = self.world.step(rotor, tilt_cmd, drag, self.substeps, poses)
        done = self.substeps if event is None else event.substep + 1
        self.t += done / PHYSICS_HZ
        self._move_deck()
        if event is None:
            self.world.set_deck(self.deck)
        return event

    def _air_force(self) -> tuple[float, float, float]:
        """Body-frame air force on the UAV: drag in still air, or with ``wind`` the
        drag and rotor-inflow thrust change from the velocity relative to the air."""
        if self.wind.spec is None:
            return body_drag(self._vel_body, self.params)
        air = self.wind.velocity_at(self.t0 + self.t, self._rel)
        vel_air = body_air_velocity(self._rotation, self._vel, air)
        return air_force(vel_air, self.world.rotor_speeds, self.world.tilt, self.params)

    def _deck_poses(self, ship_times: NDArray[np.float64]) -> list[DeckPose]:
        """The pad frame at each of ``ship_times`` (the substeps of a control period)."""
        return [deck_pose(s, self.lever_arm) for s in self.kin.states(ship_times)]

    def _deck_at(self, ship_time: float) -> tuple[DeckState, DeckPose]:
        """The deck state ``(h, θ, φ, ḣ, θ̇, φ̇)`` and the pad frame at ``ship_time``."""
        state = self.kin.state(ship_time)
        return state, deck_pose(state, self.lever_arm)

    def _move_deck(self) -> None:
        """The deck state and pad frame at the env's current time."""
        self._deck_state, self.deck = self._deck_at(self.t0 + self.t)

    def _near_ship(self) -> bool:
        """Whether contact with the ship is possible within this control period."""
        return near_ship(self.deck.rotation, self._rel, self._vel_rel, self.control_dt)

    # --- observation ---------------------------------------------------------------
    def _read_truth(self, s: UavState) -> None:
        """The simulator's truth of the UAV (for physics, judging and sensors)."""
        r, d = s.rotation, self.deck
        self._rel = tuple(s.position[i] - d.position[i] for i in range(3))
        self._vel = s.velocity
        self._vel_rel = tuple(s.velocity[i] - d.velocity[i] for i in range(3))
        self._rotation = r
        self._att = attitude_from_rotation(r)
        self._rates = transpose_times(r, s.angular_velocity)
        self._vel_body = transpose_times(r, s.velocity)
        self._cos_tilt = r[8]

    def _truth_tuple(self) -> tuple[Any, Any, Any, Any]:
        return self._rel, self._vel_rel, self._att, self._rates

    def _observe(self, s: UavState | None = None) -> None:
        """Write the observation from the sensed signals only (``s``: re-read the
        truth from this UAV state first, which ideal sensing passes through)."""
        sn = self.sensing
        if s is not None:
            self._read_truth(s)
            if sn.ideal:
                sn.update(self.t0 + self.t, self._truth_tuple(), self._deck_state)
        deck, age = self.observer.measured, self.observer.age(self.t0 + self.t)
        self._obs[:BASE_SIZE] = (*sn.rel, *sn.vel_rel, *sn.att, *sn.rates, *deck, age)
        self._obs[self.layout.forecast] = self.observer.forecast.ravel()
        if self.layout.spread:
            self._obs[self.layout.forecast_std] = self.observer.forecast_std.ravel()
        self._observe_task()
        if self.layout.wind:
            speed, frm = self.wind.anemometer(self.t0 + self.t)
            self._obs[self.layout.wind_over_deck] = (speed, math.cos(frm), math.sin(frm))

    def true_relative_state(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Noise-free ``(position, velocity)`` of the UAV relative to the pad (m, m/s,
        level pad-heading frame, as observation entries 0–5 are meant).

        For evaluation, plots and tests only: no policy or wrapper of this project
        reads it, and a policy that did would be reading the simulator's truth."""
        if not self._ready and not hasattr(self, "_rel"):
            raise RuntimeError("true_relative_state: call reset() first")
        return tuple(self._rel), tuple(self._vel_rel)

    # --- episode end and reward -------------------------------------------------------
    def _episode_end(
        self, s: UavState, event: ContactEvent | None
    ) -> tuple[str | None, TouchdownRecord | None]:
        if event is not None:
            rec = self._touchdown_record(s, event)
            outcome = judge_touchdown(rec, event.gear_only, self.limits)
            if self.touchdown == "flown" and outcome in ("success", "outside_rest_period"):
                self._secured = self._fly_securing()
                outcome = securing.judge_securing(self._secured, self.limits) or outcome
            return outcome, rec
        return flight_outcome(self._cos_tilt, self._rel, self.steps >= self.max_steps), None

    def _touchdown_record(self, s: UavState, event: ContactEvent) -> TouchdownRecord:
        """The record of the contact ``event`` (``s``: the UAV after it)."""
        return touchdown_record(
            s, event.velocity_before, self.deck, self.model, self.t0 + self.t, self.t,
            self.lever_arm, self.rest,
        )  # fmt: skip

    def _fly_securing(self) -> securing.SecuringReport:
        """Physics through the securing time with the motors cut (see
        :mod:`~ship_landing_env.envs.securing`). The sensors keep sampling every
        control period, so the last observation is of the UAV on the deck, not
        the pre-touchdown estimate extrapolated over the securing time."""
        t_touch = self.t

        def sense(elapsed_s: float) -> None:
            self.t = t_touch + elapsed_s
            self._move_deck()
            self._read_truth(self.world.uav_state())
            self._sense()

        rep, elapsed = securing.fly(
            self.world, self.kin, self.lever_arm, self.t0 + t_touch,
            self.rest.securing_time_s, self.substeps, sense, self._air_force,
            poses=self._deck_poses, final_pose=lambda t: self._deck_at(t)[1],
        )  # fmt: skip
        self.t = t_touch + elapsed
        self._move_deck()
        return rep

    def _terminal_reward(self, outcome: str | None) -> float:
        if outcome is None:
            return 0.0
        return self.success_bonus if outcome == "success" else -self.failure_penalty

    # --- task hooks (subclasses) -------------------------------------------------------
    def _start_offset(self, rng: np.random.Generator) -> tuple[tuple[float, float, float], float]:
        raise NotImplementedError

    def _reset_task(self) -> None:
        """Reset task state (before the first observation)."""

    def _observe_task(self) -> None:
        """Write task entries after the forecast block."""

    def _command(self, action: Any) -> tuple[tuple[float, float, float], float]:
        raise NotImplementedError

    def _shaped_terms(self) -> dict[str, float]:
        return {}

    # --- rendering -------------------------------------------------------------------
    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render: no render_mode was given to the constructor")
            return None
        return render_frame(self.world, self.render_mode, self.deck.position)

    def close(self) -> None:
        if hasattr(self, "world"):
            self.world.close()
