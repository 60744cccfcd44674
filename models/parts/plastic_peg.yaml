# Plastic peg: the 2-finger pinch part (the paper had none; we cover all four grasp methods).
# Modelled on a turned POM (acetal, 1.41 g/cm³) dowel pin, Ø14 x 40 mm, lying on its side along
# x. Two fingers close on its flat end faces (40 mm apart; across the 14 mm diameter would be
# below the hand's 20 mm minimum). It can roll about x if pushed sideways.
name: plastic_peg
description: Ø14 x 40 mm POM peg lying along x (8.7 g); 2-finger pinch on its end faces
grasp_method: pinch_2
mass: 0.0087
# Uniform solid: com and inertia omitted, computed from the geometry.
geometry:
  - shape: cylinder       # axis turned from z onto x by pitch 90°
    size: [0.007, 0.040]
    pose: [0.0, 0.0, 0.007, 0.0, 90.0, 0.0]
    color: [0.93, 0.92, 0.88, 1.0]
grasp_point: [0.0, 0.0, 0.007]
grasp_yaw_deg: 0.0
grasp_width: 0.040
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [237, 235, 224]
  tolerance: 25
  min_area_px: 200
  max_area_px: 15000
contact:
  mu_static: 0.3
  mu_dynamic: 0.25
  dissipation: 10.0
