# Steel L-bracket: Experiment 1 of Abe et al., "the heaviest, with an off-centre centre of mass"
# (DESIGN.md §2.5). Modelled on a 10 mm-thick zinc-plated steel angle bracket (7.85 g/cm³):
# a 60 x 40 x 10 mm base with a 10 mm upright leg 30 mm tall at its +x end. The leg puts the COM
# 6.25 mm towards +x from the footprint centre, where the fingers close.
name: steel_bracket
description: 60 x 40 x 30 mm steel L-bracket, 10 mm thick (0.25 kg), COM 6 mm off centre; 3-finger pinch across y
grasp_method: pinch_3
mass: 0.251
# Uniform steel: com as computed from the two legs (given to show it); inertia omitted, so it
# is computed from the geometry.
com: [0.00625, 0.0, 0.00875]
geometry:
  - shape: box            # base leg
    size: [0.060, 0.040, 0.010]
    pose: [0.0, 0.0, 0.005, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
  - shape: box            # upright leg, x = 20..30 mm, z = 10..30 mm
    size: [0.010, 0.040, 0.020]
    pose: [0.025, 0.0, 0.020, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
# The fingers close across y (yaw 90°) on the two L-shaped side faces, at the base's
# mid-thickness over the footprint centre (not over the COM).
grasp_point: [0.0, 0.0, 0.005]
grasp_yaw_deg: 90.0
grasp_width: 0.040
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [158, 161, 168]
  tolerance: 35
  min_area_px: 600
  max_area_px: 40000
contact:
  mu_static: 0.45
  mu_dynamic: 0.35
  dissipation: 10.0
