# Quad tilt-rotor UAV in VTOL mode: physical parameters (SI units), read by key into
# ship_landing_env.sim.vehicle.VehicleParams. Figures are first-principles estimates
# for a ~7 kg, 2 m span quad tilt-rotor (the class of small ship-borne VTOL UAVs):
# inertia from box and point-mass approximations of fuselage (3 kg, 1.2 m), wing
# (1.5 kg, 2 m) and four 0.4 kg nacelles at the rotor positions; rotor figures from
# static-thrust data of 15-inch propellers (about 40 N at 7,600 rpm, torque/thrust
# ratio about 0.016 m); hobby-grade brushless motor and servo time constants.
mass_kg: 7.0
inertia_kgm2: [1.0, 0.7, 1.6]           # principal moments about body x, y, z
rotor_positions_m:                       # hub positions, body frame (x fwd, y left, z up)
  - [0.45, 0.55, 0.10]                   # front left  (nacelle link 0)
  - [0.45, -0.55, 0.10]                  # front right (nacelle link 1)
  - [-0.45, 0.55, 0.10]                  # rear left   (nacelle link 2)
  - [-0.45, -0.55, 0.10]                 # rear right  (nacelle link 3)
rotor_spin: [1, -1, -1, 1]               # +1 counter-clockwise seen from above
thrust_coefficient: 6.25e-5              # N/(rad/s)^2, T = k_f w^2
torque_to_thrust_m: 0.016                # reaction torque Q = k_q/k_f * T
max_rotor_speed_radps: 800.0
motor_time_constant_s: 0.05
tilt_range_rad: [-0.1745, 1.658]         # -10 deg .. 95 deg (0 = thrust up, + = forward)
tilt_time_constant_s: 0.08
tilt_rate_limit_radps: 1.05              # 60 deg/s
drag_area_m2: [0.05, 0.12, 0.70]         # Cd * A along body x, y, z (z includes the wing)
air_density_kgpm3: 1.225
gear_height_m: 0.39                      # centre of mass above the gear contact points
