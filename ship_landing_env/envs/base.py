"""The reset and step loop shared by the ShipLanding environments, over their
components: sea (:mod:`.sea`), deck observer and forecaster (:mod:`.deck_observer`),
sensing (:mod:`.sensing`: the ``-v0`` truth or the ``-v1`` sensors), controller,
wind, world; with the truth (:mod:`.truth`), the episode end (:mod:`.episode`), the
task's hooks (:mod:`.task`) and rendering (:mod:`.rendering`). The public classes
and their documentation are in :mod:`.landing`, :mod:`.timing` and :mod:`.v2`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from ship_landing_env.deck import CompositeSineDeck
from ship_landing_env.deck.kinematics import DeckKinematics, deck_pose
from ship_landing_env.envs import config as cfg
from ship_landing_env.envs import securing
from ship_landing_env.envs.deck_observer import (
    DeckObserver,
    ObserverAttributes,
    resolve_forecaster,
)
from ship_landing_env.envs.episode import EpisodeEndMixin
from ship_landing_env.envs.rendering import RenderMixin, open_world
from ship_landing_env.envs.sea import SeaSource
from ship_landing_env.envs.sensing import make_sensing
from ship_landing_env.envs.task import TaskHooks
from ship_landing_env.envs.truth import DeckState, TruthMixin
from ship_landing_env.obs import BASE_SIZE, ObservationLayout
from ship_landing_env.sim.controller import MIXERS, InnerController
from ship_landing_env.sim.vehicle import body_drag, load_vehicle_params
from ship_landing_env.sim.wind import KNOT_MPS, Wind, WindSpec, air_force, body_air_velocity
from ship_landing_env.sim.world import PHYSICS_HZ, ContactEvent

__all__ = ["DeckState", "ShipLandingBase"]


class ShipLandingBase(
    RenderMixin,  # before gym.Env: its render() and close()
    TaskHooks,
    gym.Env[NDArray[np.float32], Any],
    ObserverAttributes,
    TruthMixin,
    EpisodeEndMixin,
    EzPickle,
):
    """Base class; see ``Landing-v0`` / ``Timing-v0`` for the documentation."""

    metadata: dict[str, Any] = {"render_modes": cfg.RENDER_MODES, "render_fps": 30}
    reward_terms: tuple[str, ...] = ("terminal",)
    _timing = False
    _inits_not_called: tuple[type, ...] = ()
    """Bases whose ``__init__`` a subclass skips: their keywords are not accepted."""
    RESET_OPTIONS: tuple[str, ...] = ()
    """The keys ``reset(options=...)`` takes on this id; any other raises."""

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
        self.sensing = make_sensing(sensing, self.lever_arm)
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
        self.world = open_world(self.params, render_mode)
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
        return cfg.keyword_parameters(cls, ShipLandingBase, cls._inits_not_called)

    # --- reset -----------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        cfg.check_reset_options(options, self.RESET_OPTIONS)
        super().reset(seed=cfg.check_seed(seed))
        self._reset_scene(self.np_random)
        self._observe()
        self._ready = True
        return self._obs.copy(), {"t": 0.0}

    def _reset_scene(self, rng: np.random.Generator) -> None:
        """Draw the episode (sea, phase, start, sensors, wind) from ``rng``."""
        self.model = model = self.sea_source.draw(rng)
        self.kin = DeckKinematics(model)
        self.t0 = float(rng.uniform(0.0, 1000.0))  # random phase of the sea
        self.t = 0.0
        self.steps = 0
        self.sensing.begin(self.observer, model, self.t0, rng)
        self._deck_state = self.kin.state(self.t0)
        self.deck = deck_pose(self._deck_state, self.lever_arm)
        self.world.set_deck(self.deck)
        offset, yaw = self._start_offset(rng)
        pos = tuple(self.deck.position[i] + offset[i] for i in range(3))
        self.world.reset_uav(pos, yaw)  # type: ignore[arg-type]
        self._reset_task()
        self._read_truth(self.world.uav_state())
        self.sensing.start(rng, self.scene, self.kin, self.observer)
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
        self.sensing.sense(self.scene, self.observer)

    def _controller_command(
        self, vel_cmd: tuple[float, float, float], yaw_rate: float
    ) -> tuple[list[float], float]:
        """Rotor speeds and tilt from the controller, fed what the sensing provides."""
        vel, pad_vel, acc_z, att, rates = self.sensing.controller_inputs(self.scene, self.kin)
        return self.controller.command(
            vel_cmd, yaw_rate, vel, pad_vel, acc_z, att, rates, self.world.tilt
        )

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
            return body_drag(self.scene.vel_body, self.params)
        sc = self.scene
        air = self.wind.velocity_at(self.t0 + self.t, sc.rel)
        vel_air = body_air_velocity(sc.rotation, sc.vel, air)
        return air_force(vel_air, self.world.rotor_speeds, self.world.tilt, self.params)

    def _observe(self) -> None:
        """Write the observation from the sensed signals only."""
        sn = self.sensing
        deck, age = self.observer.measured, self.observer.age(self.t0 + self.t)
        self._obs[:BASE_SIZE] = (*sn.rel, *sn.vel_rel, *sn.att, *sn.rates, *deck, age)
        self._obs[self.layout.forecast] = self.observer.forecast.ravel()
        if self.layout.spread:
            self._obs[self.layout.forecast_std] = self.observer.forecast_std.ravel()
        self._observe_task()
        if self.layout.wind:
            speed, frm = self.wind.anemometer(self.t0 + self.t)
            self._obs[self.layout.wind_over_deck] = (speed, math.cos(frm), math.sin(frm))
