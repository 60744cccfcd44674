# The default station: the true world of one kitting trial (the controller never reads this).
# Poses are [x, y, z, roll, pitch, yaw] in metres and degrees.
time_step: 0.001
discrete_contact_approximation: sap
# Pick area: the conveyor top frame (z = belt surface).
pick_surface_pose: [0.50, -0.25, 0.0, 0.0, 0.0, 0.0]
# Place fixture: the inner corner of its L-shaped guide, on the seat's bottom face.
fixture_pose: [0.45, 0.20, 0.0, 0.0, 0.0, 0.0]
parts:
  - part: resin_case_10cm
    pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
arm:
  initial_position: [2.872, -1.458, 2.008, -2.121, -1.571, -1.841]
  velocity_limit: [3.1416, 3.1416, 3.1416, 3.1416, 3.1416, 3.1416]
  acceleration_limit: [40.0, 40.0, 40.0, 40.0, 40.0, 40.0]
hand:
  initial_position: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  velocity_limit: 6.0
suction:
  vacuum_kpa: 60.0
  tau_build: 0.030
  tau_vent: 0.015
  seal_gap: 0.0005
  capture_gap: 0.004
  area_ratio: 0.8
  hold_stiffness: 10000.0
  hold_damping_time: 0.01
  hold_friction: 1.0
  hold_replaces_friction: false
pad_sensor:
  push_scale: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  tilt_scale: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
  push_noise: 2.0e-6
  tilt_noise: 2.0e-4
  latency: 0.002
camera:
  width: 320
  height: 240
  fov_y_deg: 75.0
  rate_hz: 60.0
seed: 0
