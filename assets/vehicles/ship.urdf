<?xml version="1.0"?>
<!-- Frigate-class ship (ship-landing-env). Frame origin = landing-pad centre on the
     flight-deck surface; x forward, y to port, z up. Sizes after a Knox-class frigate
     (length 134 m, beam 14.3 m): hull 130 m x 14 m, flight deck aft 22 m long,
     hangar 12 m forward of the pad. Massless: the environment moves it kinematically. -->
<robot name="ship">
  <material name="hull"><color rgba="0.45 0.48 0.52 1"/></material>
  <material name="deck"><color rgba="0.25 0.27 0.28 1"/></material>
  <material name="pad"><color rgba="0.95 0.8 0.1 1"/></material>
  <material name="padin"><color rgba="0.2 0.3 0.2 1"/></material>
  <link name="hull">
    <inertial><origin xyz="0 0 0"/><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="55 0 -4"/><geometry><box size="130 14 8"/></geometry><material name="hull"/></visual>
    <visual><origin xyz="1 0 0.001"/><geometry><box size="22 13.6 0.002"/></geometry><material name="deck"/></visual>
    <visual><origin xyz="0 0 0.003"/><geometry><cylinder radius="1.0" length="0.002"/></geometry><material name="pad"/></visual>
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.85" length="0.002"/></geometry><material name="padin"/></visual>
    <visual><origin xyz="18 0 3"/><geometry><box size="12 12 6"/></geometry><material name="hull"/></visual>
    <visual><origin xyz="40 0 7"/><geometry><box size="20 10 14"/></geometry><material name="hull"/></visual>
    <collision><origin xyz="55 0 -4"/><geometry><box size="130 14 8"/></geometry></collision>
    <collision><origin xyz="18 0 3"/><geometry><box size="12 12 6"/></geometry></collision>
  </link>
</robot>
