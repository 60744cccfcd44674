# Obstacle block: the default obstacle of the `blocked_guide` fault (station/faults.py), not a
# part to kit. A 30 x 30 x 20 mm brass block (0.153 kg, 8.5 g/cm³): low enough that a part
# carried over the guide (25 mm above the seat) clears it, heavy enough to stay put. It keeps
# the part-file format (it is loaded as one) and so has a grasp method, which nothing uses.
name: obstacle_block
description: 30 x 30 x 20 mm brass block (0.153 kg), the blocked-guide fault's obstacle
grasp_method: pinch_3
mass: 0.153
# Uniform solid: com and inertia omitted, computed from the geometry.
geometry:
  - shape: box
    size: [0.030, 0.030, 0.020]
    pose: [0.0, 0.0, 0.010, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
grasp_point: [0.0, 0.0, 0.010]
grasp_yaw_deg: 0.0
grasp_width: 0.030
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [199, 158, 77]
  tolerance: 40
  min_area_px: 300
  max_area_px: 25000
contact:
  mu_static: 0.4
  mu_dynamic: 0.3
  dissipation: 10.0
