# Thin steel plate: Experiment 1 of Abe et al., the "thin, uneven" pinch part (DESIGN.md §2.5).
# Modelled on a black-oxide steel mounting plate (7.85 g/cm³), 70 x 50 mm and 4 mm thick, with
# two 6 x 5 mm stiffening ribs along its length and a Ø12 x 6 mm boss near the +x end, so its
# top is uneven and its COM slightly off centre. The fingers close on its 4 mm end faces.
name: thin_steel_plate
description: 70 x 50 x 4 mm steel plate with ribs and a boss (0.148 kg); 3-finger pinch on its thin ends
grasp_method: pinch_3
mass: 0.148
# Uniform steel: com and inertia omitted, computed from the geometry.
geometry:
  - shape: box            # the plate
    size: [0.070, 0.050, 0.004]
    pose: [0.0, 0.0, 0.002, 0.0, 0.0, 0.0]
    color: [0.30, 0.31, 0.33, 1.0]
  - shape: box            # rib at +y
    size: [0.070, 0.006, 0.005]
    pose: [0.0, 0.017, 0.0065, 0.0, 0.0, 0.0]
    color: [0.30, 0.31, 0.33, 1.0]
  - shape: box            # rib at -y
    size: [0.070, 0.006, 0.005]
    pose: [0.0, -0.017, 0.0065, 0.0, 0.0, 0.0]
    color: [0.30, 0.31, 0.33, 1.0]
  - shape: cylinder       # boss
    size: [0.006, 0.006]
    pose: [0.020, 0.0, 0.007, 0.0, 0.0, 0.0]
    color: [0.30, 0.31, 0.33, 1.0]
# The point between the fingers: the plate's centre at mid-thickness; they close along x.
grasp_point: [0.0, 0.0, 0.002]
grasp_yaw_deg: 0.0
grasp_width: 0.070
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [77, 79, 84]
  tolerance: 30
  min_area_px: 1000
  max_area_px: 50000
contact:
  mu_static: 0.45
  mu_dynamic: 0.35
  dissipation: 10.0
