"""What the UAV knows: its sensors and estimators, as one component of the env.

``sensing="ideal"`` (the ``-v0`` behaviour) passes the simulator's truth through:
the controller and observation entries 0–11 read the true relative state and
attitude, and the controller's feed-forward reads the true pad velocity and
heave acceleration. Any other spec (``"realistic"``, the ``-v1`` default, a dict
of overrides or a :class:`~ship_landing_env.sim.sensors.SensorSuite`) runs the
sensors of :mod:`ship_landing_env.sim.sensors`:

* relative navigation (RTK-GNSS class) → a relative-state Kalman filter →
  observation entries 0–5 and the controller's velocity loop;
* the UAV's IMU/AHRS → entries 6–11 and the attitude loop;
* the ship's MRU over the data link → entries 12–17, the forecaster's history
  (:class:`~ship_landing_env.envs.deck_observer.DeckObserver`) and a Kalman
  filter of the pad's vertical motion, whose acceleration is the controller's
  heave feed-forward.

Nothing downstream of this component reads the simulator's truth.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ship_landing_env.envs.truth import Scene
from ship_landing_env.sim.estimators import (
    PadKalmanParams,
    PadVerticalKalman,
    RelativeEstimatorParams,
    RelativeStateEstimator,
)
from ship_landing_env.sim.sensors import Measurement, SensorSuite

__all__ = ["SensingPipeline", "TruthSensing", "make_sensing"]

Vec3 = tuple[float, float, float]
Truth = tuple[Vec3, Vec3, Vec3, Vec3]
"""True (relative position, relative velocity, attitude, body rates) of the UAV."""
ControllerInputs = tuple[Vec3, Vec3, float, Vec3, Vec3]
"""What the inner controller is fed: (relative velocity, pad velocity, pad vertical
acceleration, attitude, body rates)."""


def make_sensing(spec: Any, lever_arm: tuple[float, float]) -> TruthSensing | SensingPipeline:
    """The sensing component of ``sensing=spec``: :class:`TruthSensing` for
    ``"ideal"`` (the ``-v0`` component), :class:`SensingPipeline` for anything else."""
    if isinstance(spec, str) and spec == "ideal":
        return TruthSensing(lever_arm)
    return SensingPipeline(spec, lever_arm)


class TruthSensing:
    """``sensing="ideal"``, the ``-v0`` component: the simulator's truth passed
    through, the deck observed by the MRU stream of
    :class:`~ship_landing_env.envs.deck_observer.DeckObserver`, the controller fed
    the true pad velocity and heave acceleration. Its observer is reset before the
    UAV is placed: the ``-v0`` order of random draws."""

    link_latency_s = 0.0

    def __init__(self, lever_arm: tuple[float, float]) -> None:
        self.lever_arm = lever_arm
        self.rel: Vec3 = (0.0, 0.0, 0.0)
        self.vel_rel: Vec3 = (0.0, 0.0, 0.0)
        self.att: Vec3 = (0.0, 0.0, 0.0)
        self.rates: Vec3 = (0.0, 0.0, 0.0)

    def begin(self, observer: Any, model: Any, t0: float, rng: np.random.Generator) -> None:
        """At a reset, after the sea and its phase are drawn."""
        observer.reset(model, t0, rng)

    def start(self, rng: np.random.Generator, scene: Scene, kin: Any, observer: Any) -> None:
        """At a reset, once the UAV is placed (``scene``: the truth at the start)."""
        self.rel, self.vel_rel, self.att, self.rates = scene.uav
        observer.measure(scene.deck_state)

    def sense(self, scene: Scene, observer: Any) -> None:
        """Every control period: the truth now, the MRU sample of the deck."""
        self.rel, self.vel_rel, self.att, self.rates = scene.uav
        observer.update(scene.ship_time)
        observer.measure(scene.deck_state)

    def controller_inputs(self, scene: Scene, kin: Any) -> ControllerInputs:
        """The truth: the UAV's velocity (world frame) and the true pad motion."""
        acc_z = kin.pad_vertical_acceleration(scene.ship_time, self.lever_arm)
        return scene.vel, scene.deck.velocity, acc_z, scene.att, scene.rates


class SensingPipeline:
    """Sensors and estimators of one environment (see the module docstring)."""

    def __init__(self, spec: Any, lever_arm: tuple[float, float]) -> None:
        self.rel: Vec3 = (0.0, 0.0, 0.0)
        self.vel_rel: Vec3 = (0.0, 0.0, 0.0)
        self.att: Vec3 = (0.0, 0.0, 0.0)
        self.rates: Vec3 = (0.0, 0.0, 0.0)
        self.suite = SensorSuite.from_spec(spec)
        self.nav, self.imu, self.link = self.suite.make()
        self.rel_filter = RelativeStateEstimator(RelativeEstimatorParams.for_nav(self.suite.nav))
        self.pad_filter = PadVerticalKalman(
            PadKalmanParams.for_link(self.suite.ship_link, lever_arm)
        )

    @property
    def link_latency_s(self) -> float:
        """Latency of the ship's data link (s)."""
        return float(self.suite.ship_link.latency_s)

    def begin(self, observer: Any, model: Any, t0: float, rng: np.random.Generator) -> None:
        """At a reset, after the sea and its phase are drawn: nothing yet (the
        observer starts from the link's first delivery, :meth:`start`)."""

    def start(self, rng: np.random.Generator, scene: Scene, kin: Any, observer: Any) -> None:
        """At a reset, once the UAV is placed: every sensor starts at the scene's time
        and the observer from the link's first delivered measurement, with its history."""
        t0 = scene.ship_time
        link = self.reset(rng, t0, scene.uav, kin.state(t0 - self.link_latency_s))
        states = np.asarray(kin.states(observer.history_times(link.stamp_s)))
        observer.reset(kin.model, link.stamp_s, rng, link, states)

    def sense(self, scene: Scene, observer: Any) -> None:
        """Every control period: sample the sensors; the observer gets the link's data."""
        observer.receive(self.update(scene.ship_time, scene.uav, scene.deck_state))

    def controller_inputs(self, scene: Scene, kin: Any) -> ControllerInputs:
        """The estimates: relative velocity, no pad velocity feed-forward, the pad
        filter's acceleration (the scene, the truth, gives only the time)."""
        t = scene.ship_time
        return self.vel_rel, (0.0, 0.0, 0.0), self.pad_acceleration(t), self.att, self.rates

    def reset(
        self, rng: np.random.Generator, t0: float, uav: Truth, deck_before: tuple[float, ...]
    ) -> Measurement:
        """Start every sensor at ``t0``. ``uav`` = true (relative position, relative
        velocity, attitude, body rates); ``deck_before`` = the true deck state at
        ``t0 − link latency`` (what the link delivers first). Returns the link's
        first delivered measurement."""
        rel, vel, att, rates = uav
        m = self.nav.reset(rng, t0, (*rel, *vel))
        self.rel_filter.reset(t0, m)
        self.imu.reset(rng, t0, (*att, *rates))
        link = self.link.reset(rng, t0, deck_before)
        self.pad_filter.reset(t0, link)
        self._read(t0, self.imu.update(t0, (*att, *rates)))
        return link

    def update(self, t: float, uav: Truth, deck: tuple[float, ...]) -> Measurement:
        """Sample every sensor at ``t`` (true UAV quantities ``uav``, true deck state
        ``deck``); returns the link's newest delivered measurement."""
        rel, vel, att, rates = uav
        self.rel_filter.update(t, self.nav.update(t, (*rel, *vel)))
        imu = self.imu.update(t, (*att, *rates))
        link = self.link.update(t, deck)
        self.pad_filter.update(t, link)
        self._read(t, imu)
        return link

    def pad_acceleration(self, t: float) -> float:
        """Estimated vertical acceleration of the pad now (m/s²), for feed-forward."""
        return float(self.pad_filter.estimate(t).acceleration_mps2)

    def _read(self, t: float, imu: Measurement) -> None:
        est = self.rel_filter.estimate(t)
        p, v, a = est.position_m, est.velocity_mps, imu.values
        self.rel = (float(p[0]), float(p[1]), float(p[2]))
        self.vel_rel = (float(v[0]), float(v[1]), float(v[2]))
        self.att = (float(a[0]), float(a[1]), float(a[2]))
        self.rates = (float(a[3]), float(a[4]), float(a[5]))
