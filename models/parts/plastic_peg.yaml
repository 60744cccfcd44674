# Plastic peg: the 2-finger pinch part (the paper had none; we cover all four grasp methods).
# Modelled on a milled POM (acetal, 1.41 g/cm³) square peg, 40 x 26 x 26 mm, lying on a side.
# Fingers 1 and 2, face to face (3 stowed), close on its two 40 x 26 mm side faces, 20 mm up:
# as for the 3-finger pinch parts (models/parts/brass_block.yaml), a face 26 mm tall pinched
# 20 mm up keeps the fingertips 7.5 mm over the seat's floor, above the guide's 6 mm walls.
name: plastic_peg
description: 40 x 26 x 26 mm POM square peg (38 g); 2-finger pinch across its width
grasp_method: pinch_2
mass: 0.038
# Uniform solid: com and inertia omitted, computed from the geometry.
geometry:
  - shape: box
    size: [0.040, 0.026, 0.026]
    pose: [0.0, 0.0, 0.013, 0.0, 0.0, 0.0]
    color: [0.93, 0.92, 0.88, 1.0]
grasp_point: [0.0, 0.0, 0.020]
grasp_yaw_deg: 90.0
grasp_width: 0.026
# Placed by the camera on the guide mark (phases/tasks/pinch_2.yaml), clear of the walls.
seat_clearance: 0.003
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [237, 235, 224]
  tolerance: 25
  min_area_px: 200
  max_area_px: 25000
contact:
  mu_static: 0.3
  mu_dynamic: 0.25
  dissipation: 10.0
