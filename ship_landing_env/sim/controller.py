"""Inner controller: deck-relative velocity command + yaw rate → tilt and rotor speeds.

A cascaded VTOL tilt-rotor law run at the control rate, in plain floats:

1. velocity loop: ``a = a_deck + k_v (v_deck + v_cmd − v)`` (world, with the pad's
   velocity and heave acceleration as feed-forward, so a zero command tracks the deck);
2. horizontal force allocation: forward acceleration is produced by **nacelle
   tilt** ``δ = atan(a_fwd / (g + a_z))`` within the VTOL tilt band, and only the
   remainder by fuselage pitch; lateral acceleration by roll (a tilt-rotor cannot
   tilt sideways);
3. attitude PD → body torques; 4. a tilt-aware mixer solves the four rotor thrusts
   for total thrust and the three torques at the servos' *measured* tilt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ship_landing_env.sim.vehicle import VehicleParams

__all__ = ["ControllerGains", "InnerController"]

GRAVITY = 9.81


@dataclass(frozen=True)
class ControllerGains:
    """Gains and limits of the inner controller (SI)."""

    velocity_gain: float = 1.5
    """k_v (1/s): horizontal and vertical velocity-error gain."""
    max_horizontal_accel_mps2: float = 4.0
    max_climb_accel_mps2: float = 6.0
    max_sink_accel_mps2: float = 5.0
    vtol_tilt_band_rad: tuple[float, float] = (math.radians(-10.0), math.radians(30.0))
    """Tilt the controller uses in VTOL mode (inside the servo's range)."""
    max_attitude_rad: float = math.radians(20.0)
    attitude_kp: float = 25.0
    """Attitude stiffness (1/s²), per unit inertia."""
    attitude_kd: float = 10.0
    """Attitude damping (1/s), per unit inertia."""
    yaw_rate_gain: float = 4.0


class InnerController:
    """Velocity/yaw-rate tracking for the tilt-rotor (stateless between steps)."""

    def __init__(self, params: VehicleParams, gains: ControllerGains | None = None) -> None:
        self.params = params
        self.gains = gains or ControllerGains()
        kappa = params.torque_to_thrust_m
        # rows: Σ T, Σ T·y, Σ T·x, Σ −s·κ·T  (see rotor_wrench)
        alloc = np.array(
            [
                [1.0] * len(params.rotor_spin),
                [r[1] for r in params.rotor_positions_m],
                [r[0] for r in params.rotor_positions_m],
                [-s * kappa for s in params.rotor_spin],
            ]
        )
        inv = np.linalg.pinv(alloc)
        self._mix = tuple(tuple(float(v) for v in row) for row in inv)
        self._z0 = float(np.mean([r[2] for r in params.rotor_positions_m]))

    def command(
        self,
        vel_cmd: tuple[float, float, float],
        yaw_rate_cmd: float,
        vel: tuple[float, float, float],
        deck_vel: tuple[float, float, float],
        deck_accel_z: float,
        attitude: tuple[float, float, float],
        rates: tuple[float, float, float],
        tilt: float,
    ) -> tuple[list[float], float]:
        """Rotor speed commands (rad/s) and the nacelle tilt command (rad).

        ``vel_cmd`` is the UAV velocity wanted relative to the pad point, world
        axes; ``vel`` and ``deck_vel`` are world velocities; ``attitude`` is
        (roll, pitch, yaw) ZYX Euler; ``rates`` body rates; ``tilt`` the
        servos' current mean tilt.
        """
        g = self.gains
        k = g.velocity_gain
        ax = k * (deck_vel[0] + vel_cmd[0] - vel[0])
        ay = k * (deck_vel[1] + vel_cmd[1] - vel[1])
        az = deck_accel_z + k * (deck_vel[2] + vel_cmd[2] - vel[2])
        ah = math.hypot(ax, ay)
        if ah > g.max_horizontal_accel_mps2:
            ax, ay = ax * g.max_horizontal_accel_mps2 / ah, ay * g.max_horizontal_accel_mps2 / ah
        az = min(max(az, -g.max_sink_accel_mps2), g.max_climb_accel_mps2)
        roll, pitch, yaw = attitude
        cy, sy = math.cos(yaw), math.sin(yaw)
        a_fwd, a_left = cy * ax + sy * ay, -sy * ax + cy * ay
        lift = GRAVITY + az
        tilt_cmd = min(
            max(math.atan2(a_fwd, lift), g.vtol_tilt_band_rad[0]), g.vtol_tilt_band_rad[1]
        )
        lim = g.max_attitude_rad
        pitch_des = min(max(math.atan2(a_fwd - lift * math.tan(tilt_cmd), lift), -lim), lim)
        roll_des = min(max(-math.atan2(a_left, lift), -lim), lim)
        # vertical thrust component at the *actual* attitude and tilt carries m·(g + a_z)
        tilt_gain = max(math.cos(roll) * math.cos(pitch + tilt), 0.5)
        force = self.params.mass_kg * lift / tilt_gain
        ixx, iyy, izz = self.params.inertia_kgm2
        p, q, r = rates
        tau_x = ixx * (g.attitude_kp * (roll_des - roll) - g.attitude_kd * p)
        tau_y = iyy * (g.attitude_kp * (pitch_des - pitch) - g.attitude_kd * q)
        tau_z = izz * g.yaw_rate_gain * (yaw_rate_cmd - r)
        return self._mix_rotors(force, tau_x, tau_y, tau_z, tilt), tilt_cmd

    def _mix_rotors(
        self, force: float, tx: float, ty: float, tz: float, tilt: float
    ) -> list[float]:
        """Invert the tilted wrench map: total thrust A and torques → rotor speeds."""
        c, s = math.cos(tilt), math.sin(tilt)
        b = tx * c - tz * s
        d = tx * s + tz * c
        cx = (force * self._z0 * s - ty) / max(c, 0.2)
        kf, t_max = self.params.thrust_coefficient, self.params.max_thrust_n
        out = []
        for m0, m1, m2, m3 in self._mix:
            thrust = m0 * force + m1 * b + m2 * cx + m3 * d
            thrust = 0.0 if thrust < 0.0 else t_max if thrust > t_max else thrust
            out.append(math.sqrt(thrust / kf))
        return out
