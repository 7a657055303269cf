<?xml version="1.0"?>
<!-- tiltrotor.urdf with its fixed links merged into one rigid body, as PyBullet's
     URDF_MERGE_FIXED_LINKS merges them (ship-landing-env). The simulator loads this file;
     tiltrotor.urdf is the source (one link per part). PyBullet 3.2.7 keeps about 90 KB
     per load of a file it has to merge, so every env make/close grew the process by that
     much; this file needs no merging. tests/sim/test_vehicle_asset.py checks that the
     body loaded from it is the merged source's: the same inertial frame (the combined
     centre of mass, which is why its origin is not round), the same collision shapes in
     the same order at the same places. Mass and inertia are placeholders here too (the
     merged source's values): the YAML's are applied at load time. -->
<robot name="tiltrotor">
  <material name="white"><color rgba="0.9 0.9 0.92 1"/></material>
  <material name="grey"><color rgba="0.35 0.35 0.4 1"/></material>
  <material name="rotor"><color rgba="0.1 0.1 0.1 0.6"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 1.717547996016641e-19 0.0007920792079207922"/><mass value="5.049999999999999"/><inertia ixx="1.7970206166666658" iyy="0.7183406166666665" izz="2.2947233666666658" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="1.2 0.22 0.22"/></geometry><material name="white"/></visual>
    <visual><origin xyz="0.0 0 0.10"/><geometry><box size="0.30 2.0 0.04"/></geometry><material name="white"/></visual>
    <visual><origin xyz="-0.70 0 0.14"/><geometry><box size="0.25 0.04 0.30"/></geometry><material name="white"/></visual>
    <visual><origin xyz="0.45 0.55 0.07"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0.45 -0.55 0.07"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.45 0.55 0.07"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="-0.45 -0.55 0.07"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
    <visual><origin xyz="0 0.30 -0.36"/><geometry><box size="0.80 0.03 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="0 -0.30 -0.36"/><geometry><box size="0.80 0.03 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="0.25 0 -0.24"/><geometry><box size="0.03 0.60 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="-0.25 0 -0.24"/><geometry><box size="0.03 0.60 0.03"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="1.2 0.22 0.22"/></geometry></collision>
    <collision><origin xyz="0.0 0 0.10"/><geometry><box size="0.30 2.0 0.04"/></geometry></collision>
    <collision><origin xyz="0.35 0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.35 -0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="-0.35 0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="-0.35 -0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
</robot>
