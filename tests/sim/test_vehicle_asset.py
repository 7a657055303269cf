"""The UAV's URDF as the simulator loads it (``tiltrotor_merged.urdf``) is the body that
PyBullet's ``URDF_MERGE_FIXED_LINKS`` makes of the source ``tiltrotor.urdf``, and
loading it keeps no memory per load (the merged load kept about 90 KB)."""

from __future__ import annotations

import gc
from typing import Any

import pybullet as pb

from assets import asset_path
from scripts.studies.make_close_memory import rss_mb
from ship_landing_env.sim.quiet import silenced_fds
from ship_landing_env.sim.vehicle import load_vehicle_params
from ship_landing_env.sim.world import World


def _body(name: str, flags: int) -> dict[str, Any]:
    cid = pb.connect(pb.DIRECT)
    try:
        with silenced_fds((1,)):  # the merger prints every merged link
            uav = pb.loadURDF(str(asset_path("vehicles", name)), flags=flags, physicsClientId=cid)
        dyn = pb.getDynamicsInfo(uav, -1, physicsClientId=cid)
        return {
            "joints": pb.getNumJoints(uav, physicsClientId=cid),
            "inertial_frame": (dyn[3], dyn[4]),
            "placeholder_mass": dyn[0],
            "friction_restitution": (dyn[1], dyn[5]),
            # geometry type, dimensions, local position and orientation, in order
            "shapes": [
                (s[2], s[3], s[5], s[6])
                for s in pb.getCollisionShapeData(uav, -1, physicsClientId=cid)
            ],
            "base_pose": pb.getBasePositionAndOrientation(uav, physicsClientId=cid),
            "visuals": len(pb.getVisualShapeData(uav, physicsClientId=cid)),
        }
    finally:
        pb.disconnect(cid)


def test_the_shipped_body_is_the_merged_source_exactly() -> None:
    merged = _body("tiltrotor.urdf", pb.URDF_MERGE_FIXED_LINKS)
    shipped = _body("tiltrotor_merged.urdf", 0)
    assert shipped == merged  # exact float equality, field by field
    assert shipped["joints"] == 0 and len(shipped["shapes"]) == 6
    assert shipped["inertial_frame"][0][2] == 0.0007920792079207922  # the lumped nacelles


def test_worlds_made_and_closed_keep_no_memory() -> None:
    params = load_vehicle_params()
    for _ in range(20):
        World(params).close()
    gc.collect()
    before = rss_mb()
    for _ in range(200):
        World(params).close()
    gc.collect()
    assert rss_mb() - before < 3.0  # before the pre-merged asset: +18 MB (90 KB each)
