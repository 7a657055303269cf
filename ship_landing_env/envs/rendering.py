"""Rendering of a ShipLanding scene: the chase camera of ``render_mode="rgb_array"``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from ship_landing_env.deck.kinematics import DeckPose
from ship_landing_env.sim.world import World, display_available

__all__ = ["RenderMixin", "chase_camera_image", "open_world", "render_frame"]


def open_world(params: Any, render_mode: str | None) -> World:
    """The env's PyBullet world: with a GUI for ``render_mode="human"`` when a
    display is found (else headless, with a warning)."""
    gui = render_mode == "human" and display_available()
    if render_mode == "human" and not gui:
        gym.logger.warn("render_mode='human': no display found, running headless")
    return World(params, gui=gui)


class RenderMixin:
    """``render()`` and ``close()`` of a ShipLanding env."""

    world: World
    deck: DeckPose
    render_mode: str | None

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render: no render_mode was given to the constructor")
            return None
        return render_frame(self.world, self.render_mode, self.deck.position)

    def close(self) -> None:
        if hasattr(self, "world"):
            self.world.close()


def chase_camera_image(
    world: World, pad: Sequence[float], width: int = 480, height: int = 360
) -> NDArray[np.uint8]:
    """An RGB frame ``(height, width, 3)`` looking at the UAV and the pad from
    astern and above, pulled back as they separate (PyBullet's tiny renderer,
    which needs no display)."""
    c = world.client
    uav = world.uav_state().position
    target = [0.5 * (uav[i] + pad[i]) for i in range(3)]
    sep = math.dist(uav, pad)
    view = c.computeViewMatrixFromYawPitchRoll(target, max(9.0, 1.6 * sep), -140.0, -18.0, 0.0, 2)
    proj = c.computeProjectionMatrixFOV(50.0, width / height, 0.1, 300.0)
    _, _, rgba, _, _ = c.getCameraImage(width, height, view, proj, renderer=c.ER_TINY_RENDERER)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def render_frame(world: World, mode: str, pad: Sequence[float]) -> NDArray[np.uint8] | None:
    """``env.render()``: the chase-camera frame for ``"rgb_array"``; for ``"human"``
    the GUI camera follows the UAV (nothing is returned)."""
    world.update_pods()
    if mode == "human":
        if world.gui:
            uav = world.uav_state().position
            world.client.resetDebugVisualizerCamera(12.0, -60.0, -22.0, uav)
        return None
    return chase_camera_image(world, pad)
