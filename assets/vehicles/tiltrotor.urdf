<?xml version="1.0"?>
<!-- Quad tilt-rotor UAV in VTOL mode (ship-landing-env).
     Geometry only: mass, inertia, rotor and servo parameters live in tiltrotor.yaml
     and are applied at load time (the link masses below are placeholders).
     Nacelles fl, fr, rl, rr tilt about body y (tilt 0 = thrust up, positive =
     thrust forward, range and servo dynamics in the YAML). The tilt is actuator
     state integrated by ship_landing_env/sim/vehicle.py, so the nacelle mounts are
     fixed joints here: merged with URDF_MERGE_FIXED_LINKS into ONE rigid body (nacelle
     inertia, under 6 % of the mass, is lumped into the airframe), which the simulator
     loads as tiltrotor_merged.urdf (that body, already merged: tested), and the
     renderer draws the rotor pods at their current tilt. Edit both together.
     Contact geometry: four landing-gear spheres at z = -0.36 m (bottom -0.39 m);
     fuselage and wing boxes. -->
<robot name="tiltrotor">
  <material name="white"><color rgba="0.9 0.9 0.92 1"/></material>
  <material name="grey"><color rgba="0.35 0.35 0.4 1"/></material>
  <material name="rotor"><color rgba="0.1 0.1 0.1 0.6"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="5.0"/><inertia ixx="1.0" iyy="0.7" izz="1.6" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="1.2 0.22 0.22"/></geometry><material name="white"/></visual>
    <visual><origin xyz="0.0 0 0.10"/><geometry><box size="0.30 2.0 0.04"/></geometry><material name="white"/></visual>
    <visual><origin xyz="-0.70 0 0.14"/><geometry><box size="0.25 0.04 0.30"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="1.2 0.22 0.22"/></geometry></collision>
    <collision><origin xyz="0.0 0 0.10"/><geometry><box size="0.30 2.0 0.04"/></geometry></collision>
  </link>
  <link name="nacelle_fl">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="tilt_fl" type="fixed">
    <parent link="base_link"/><child link="nacelle_fl"/>
    <origin xyz="0.45 0.55 0.10"/>
  </joint>
  <link name="nacelle_fr">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="tilt_fr" type="fixed">
    <parent link="base_link"/><child link="nacelle_fr"/>
    <origin xyz="0.45 -0.55 0.10"/>
  </joint>
  <link name="nacelle_rl">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="tilt_rl" type="fixed">
    <parent link="base_link"/><child link="nacelle_rl"/>
    <origin xyz="-0.45 0.55 0.10"/>
  </joint>
  <link name="nacelle_rr">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.03"/><geometry><box size="0.08 0.06 0.06"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="tilt_rr" type="fixed">
    <parent link="base_link"/><child link="nacelle_rr"/>
    <origin xyz="-0.45 -0.55 0.10"/>
  </joint>
  <link name="landing_gear">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.30 -0.36"/><geometry><box size="0.80 0.03 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="0 -0.30 -0.36"/><geometry><box size="0.80 0.03 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="0.25 0 -0.24"/><geometry><box size="0.03 0.60 0.03"/></geometry><material name="black"/></visual>
    <visual><origin xyz="-0.25 0 -0.24"/><geometry><box size="0.03 0.60 0.03"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0.35 0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.35 -0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="-0.35 0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="-0.35 -0.30 -0.36"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="gear_mount" type="fixed">
    <parent link="base_link"/><child link="landing_gear"/><origin xyz="0 0 0"/>
  </joint>
</robot>
