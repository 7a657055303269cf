"""The PyBullet world: one client, the tilt-rotor rigid body and the kinematic ship.

One :class:`World` per environment, built once and reused by every reset
(``reset`` only moves bodies). Physics at 240 Hz. Per substep the world applies
ONE force and ONE torque (the summed rotor wrench plus drag, body frame) and
steps; the deck body is re-posed and given its linear and angular velocity every
substep while the UAV is close to the ship (so contacts feel the moving deck),
and once per control step otherwise (no contact is possible then).

Why a Python substep loop rather than ``setPhysicsEngineParameter(numSubSteps=8)``
and one ``stepSimulation`` per control step: PyBullet applies external forces
only in the first internal substep (measured: 1 N on 1 kg over a stepSimulation
with numSubSteps=8 gives Δv = 1/240 m/s, not 8/240), and the deck must be
re-posed every substep near touchdown. The per-call overhead is ~0.5 µs, so the
loop costs little.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from assets import asset_path
from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.sim.quiet import silenced_fds
from ship_landing_env.sim.vehicle import (
    VehicleParams,
    motor_speeds_after,
    rotor_sums_held,
)

with silenced_fds():  # importing pybullet prints its build-time banner (fd 2)
    import pybullet as pb
    from pybullet_utils import bullet_client

__all__ = ["PHYSICS_HZ", "ContactEvent", "UavState", "World"]

PHYSICS_HZ = 240
GEAR_CONTACT_Z_M = -0.30
"""Contacts on the UAV below this body-frame height are landing-gear contacts."""
SHIP_MASS_KG = 1.0e6


@dataclass(frozen=True)
class UavState:
    """UAV rigid-body state, world frame; ``rotation`` row-major body→world."""

    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    velocity: tuple[float, float, float]
    angular_velocity: tuple[float, float, float]
    rotation: tuple[float, ...]


@dataclass(frozen=True)
class ContactEvent:
    """First contact of the UAV with the ship during a control step."""

    gear_only: bool
    """True when every contact point lies on the landing gear."""
    substep: int
    velocity_before: tuple[float, float, float]
    """UAV world velocity at the start of the contact substep."""


def _load_urdf(client: bullet_client.BulletClient, name: str, **kwargs: object) -> int:
    """``client.loadURDF`` of the shipped ``assets/vehicles/NAME``; ``ValueError``
    naming the file when pybullet cannot load it (pybullet's own error names none)."""
    path = asset_path("vehicles", name)
    try:
        body: int = client.loadURDF(str(path), **kwargs)
    except pb.error as err:
        raise ValueError(
            f"vehicle asset {path}: pybullet cannot load this URDF file ({err}); "
            "reinstall the package if the file is damaged"
        ) from None
    return body


class World:
    """PyBullet client with the UAV and the ship; owns the actuator states."""

    def __init__(self, params: VehicleParams, gui: bool = False) -> None:
        self.params = params
        self.gui = gui
        mode = pb.GUI if gui else pb.DIRECT
        with silenced_fds():  # connecting prints argv[0]= (fd 1)
            self.client = bullet_client.BulletClient(connection_mode=mode)
        self.cid = self.client._client
        c = self.client
        c.setTimeStep(1.0 / PHYSICS_HZ)
        c.setGravity(0.0, 0.0, -9.81)
        c.setPhysicsEngineParameter(numSolverIterations=10, deterministicOverlappingPairs=1)
        try:
            self._load_bodies(c)
        except BaseException:
            c.disconnect()  # no client left behind by a damaged asset
            raise
        n = len(params.rotor_spin)
        self.rotor_speeds = [0.0] * n
        self.tilt = 0.0
        """Collective nacelle tilt (rad), the servo's state."""
        self.dt = 1.0 / PHYSICS_HZ
        self._motor_alpha = 1.0 - math.exp(-self.dt / params.motor_time_constant_s)
        self._pods: list[int] = []
        self._closed = False
        self.contact_log: list[int] = []

    def _load_bodies(self, c: bullet_client.BulletClient) -> None:
        """Load the UAV and the ship; ``ValueError`` naming a URDF pybullet cannot load."""
        params = self.params
        # tiltrotor.urdf's links already merged into one body, as URDF_MERGE_FIXED_LINKS
        # merges them (the same inertial frame and collision shapes: tested), since
        # PyBullet keeps about 90 KB per load of a file it has to merge
        self.uav = _load_urdf(c, "tiltrotor_merged.urdf")
        c.changeDynamics(
            self.uav,
            -1,
            mass=params.mass_kg,
            localInertiaDiagonal=list(params.inertia_kgm2),
            linearDamping=0.0,
            angularDamping=0.0,
            lateralFriction=0.8,
            restitution=0.0,
        )
        # The ship is driven kinematically. Bullet's solver ignores the set velocity
        # of a massless (static) body, so the ship, loaded massless (no gravity is
        # ever attached to it), is then given a huge mass: it keeps the velocity we
        # set, which now enters the contact solver, and the UAV's impulses barely
        # move it. Its pose and velocity are reset every substep.
        self.ship = _load_urdf(c, "ship.urdf", useMaximalCoordinates=True)
        c.changeDynamics(
            self.ship,
            -1,
            mass=SHIP_MASS_KG,
            lateralFriction=0.8,
            restitution=0.0,
            linearDamping=0.0,
            angularDamping=0.0,
            activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
        )

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called; every other method then raises ``RuntimeError``."""
        return self._closed

    def _check_open(self, method: str) -> None:
        if self._closed:
            raise RuntimeError(f"World.{method}: the environment is closed (close() was called)")

    # --- state --------------------------------------------------------------
    def set_gear_compliance(self, stiffness_npm: float, damping_nspm: float) -> None:
        """Soft contacts for the UAV (a spring-damper landing gear)."""
        self._check_open("set_gear_compliance")
        self.client.changeDynamics(
            self.uav, -1, contactStiffness=stiffness_npm, contactDamping=damping_nspm
        )

    def reset_uav(
        self,
        position: tuple[float, float, float],
        yaw: float,
        velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Place the UAV level at ``position`` with rotors at hover speed, tilt 0."""
        self._check_open("reset_uav")
        quat = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
        pb.resetBasePositionAndOrientation(self.uav, position, quat, physicsClientId=self.cid)
        pb.resetBaseVelocity(self.uav, velocity, (0.0, 0.0, 0.0), physicsClientId=self.cid)
        n = len(self.rotor_speeds)
        self.rotor_speeds = [self.params.hover_rotor_speed_radps] * n
        self.tilt = 0.0

    def set_deck(self, pose: DeckPose) -> None:
        """Pose the ship body and set its velocity (kinematic drive)."""
        self._check_open("set_deck")
        cid = self.cid
        pb.resetBasePositionAndOrientation(self.ship, pose.position, pose.quaternion, cid)
        pb.resetBaseVelocity(self.ship, pose.velocity, pose.angular_velocity, cid)

    def uav_state(self) -> UavState:
        self._check_open("uav_state")
        pos, quat = pb.getBasePositionAndOrientation(self.uav, self.cid)
        vel, ang = pb.getBaseVelocity(self.uav, self.cid)
        return UavState(pos, quat, vel, ang, quaternion_to_matrix(quat))

    # --- stepping -------------------------------------------------------------
    def step(
        self,
        rotor_commands: list[float],
        tilt_command: float,
        drag_body: tuple[float, float, float],
        n_substeps: int,
        deck_poses: list[DeckPose] | None,
        stop_on_contact: bool = True,
    ) -> ContactEvent | None:
        """Advance ``n_substeps`` physics steps with held commands.

        ``deck_poses`` (one per substep) drives the deck every substep and turns
        on contact checks; ``None`` means the UAV is far from the ship.
        Returns the first contact, which ends the step early, or ``None``. With
        ``stop_on_contact=False`` (the securing time after a touchdown) every
        substep runs, and :attr:`contact_log` gets one entry per substep: 0 no
        contact, 1 landing gear only, 2 anything else touched the ship.
        """
        self._check_open("step")
        p, cid, uav, dt = self.params, self.cid, self.uav, self.dt
        lo, hi = p.tilt_range_rad
        tau_s, rate_limit = p.tilt_time_constant_s, p.tilt_rate_limit_radps
        alpha = self._motor_alpha
        speeds, tilt = self.rotor_speeds, self.tilt
        dfx, dfy, dfz = drag_body
        # PyBullet's functions with the client id passed by position (its keyword costs
        # a dict per call), and per substep tilt_servo and wrench_from_sums inlined: the
        # same operations in the same order, so the same floats (the frozen digests)
        apply_force, apply_torque, step = (
            pb.applyExternalForce,
            pb.applyExternalTorque,
            pb.stepSimulation,
        )
        link, origin = pb.LINK_FRAME, (0.0, 0.0, 0.0)
        target = lo if tilt_command < lo else hi if tilt_command > hi else tilt_command
        fy = 0.0 + dfy  # wrench_from_sums' Fy is 0
        event, done = None, n_substeps
        sums = rotor_sums_held(speeds, rotor_commands, alpha, n_substeps, p)
        for k in range(n_substeps):
            rate = (target - tilt) / tau_s  # tilt_servo
            rate = -rate_limit if rate < -rate_limit else rate_limit if rate > rate_limit else rate
            tilt += rate * dt
            tilt = lo if tilt < lo else hi if tilt > hi else tilt
            a, b, c, e, d = sums[k]  # wrench_from_sums
            sd, cd = math.sin(tilt), math.cos(tilt)
            apply_force(uav, -1, (a * sd + dfx, fy, a * cd + dfz), origin, link, cid)
            apply_torque(uav, -1, (b * cd + d * sd, e * sd - c * cd, d * cd - b * sd), link, cid)
            if deck_poses is None:
                step(cid)
                continue
            self.set_deck(deck_poses[k])
            vel_before = pb.getBaseVelocity(uav, cid)[0]
            step(cid)
            event = self._contact(k, vel_before)
            if not stop_on_contact:
                self.contact_log.append(0 if event is None else 1 if event.gear_only else 2)
            elif event is not None:
                done = k + 1
                break
        self.rotor_speeds = motor_speeds_after(speeds, rotor_commands, alpha, done)
        self.tilt = tilt
        return event

    def _contact(self, substep: int, vel_before: tuple[float, float, float]) -> ContactEvent | None:
        points = pb.getContactPoints(self.uav, self.ship, physicsClientId=self.cid)
        if not points:
            return None
        s = self.uav_state()
        gear_only = True
        for pt in points:
            wx, wy, wz = (pt[5][i] - s.position[i] for i in range(3))
            r = s.rotation
            z_body = r[2] * wx + r[5] * wy + r[8] * wz  # (Rᵀ·d)_z
            if z_body > GEAR_CONTACT_Z_M:
                gear_only = False
        return ContactEvent(gear_only, substep, vel_before)

    # --- rendering --------------------------------------------------------------
    def update_pods(self) -> None:
        """Draw the nacelle rotor pods at their current tilt (rendering only)."""
        self._check_open("update_pods")
        c = self.client
        if not self._pods:
            shape = c.createVisualShapeArray(
                shapeTypes=[pb.GEOM_CYLINDER, pb.GEOM_CYLINDER],
                radii=[0.045, 0.19],
                lengths=[0.22, 0.008],
                rgbaColors=[[0.35, 0.35, 0.4, 1.0], [0.1, 0.1, 0.1, 0.6]],
                visualFramePositions=[[0, 0, 0], [0, 0, 0.12]],
            )
            self._pods = [c.createMultiBody(0.0, -1, shape) for _ in self.rotor_speeds]
            sea = c.createVisualShape(
                pb.GEOM_BOX, halfExtents=[400, 400, 0.05], rgbaColor=[0.10, 0.25, 0.45, 1.0]
            )
            c.createMultiBody(0.0, -1, sea, [150.0, 0.0, -5.0])  # the sea, 5 m below the deck
        s = self.uav_state()
        tilt = self.tilt
        for body, hub in zip(self._pods, self.params.rotor_positions_m):
            pos, _ = c.multiplyTransforms(s.position, s.quaternion, hub, (0, 0, 0, 1))
            _, quat = c.multiplyTransforms(
                (0, 0, 0),
                s.quaternion,
                (0, 0, 0),
                (0.0, math.sin(tilt / 2), 0.0, math.cos(tilt / 2)),
            )
            c.resetBasePositionAndOrientation(body, pos, quat)

    def close(self) -> None:
        """Disconnect from PyBullet; closing twice is fine."""
        if not self._closed:
            self._closed = True
            try:
                self.client.disconnect()
            except pb.error:  # already gone (e.g. GUI closed by the user)
                pass


def quaternion_to_matrix(q: tuple[float, ...]) -> tuple[float, ...]:
    """Row-major rotation matrix (body→world) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    xx, yy, zz, xy, xz, yz, wx, wy, wz = (
        x * x,
        y * y,
        z * z,
        x * y,
        x * z,
        y * z,
        w * x,
        w * y,
        w * z,
    )
    return (
        1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
        2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
        2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy),
    )  # fmt: skip


def display_available() -> bool:
    """Whether a GUI window can open (an X display is set)."""
    return bool(os.environ.get("DISPLAY"))
