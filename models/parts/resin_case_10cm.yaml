# 10 cm resin case: the bulky Experiment-2 part of Abe et al. (Abe et al. §4), whose inertia
# loads the suction pad. Modelled on a moulded instrument-enclosure half in light-grey ABS
# (RAL 7035, 1.05 g/cm³), 100 x 60 x 30 mm, 2.5 mm walls, open side down, with internal ribs and
# screw bosses: 0.10 kg instead of the 0.19 kg of a solid block. Picked with the large pad on the
# centre of its flat top face.
name: resin_case_10cm
description: 100 x 60 x 30 mm ABS enclosure half, hollow (0.10 kg); large-pad suction on the top centre
grasp_method: large_suction
mass: 0.10
# A hollow case is not a uniform solid, so COM and inertia are given: those of a five-sided
# 2.5 mm shell (top + four walls, open bottom) scaled to 0.10 kg (ribs and bosses follow the
# walls). A solid block would sit its COM at 15 mm and have about 70 % of these moments.
com: [0.0, 0.0, 0.0199]
inertia: [5.814e-05, 1.247e-04, 1.644e-04, 0.0, 0.0, 0.0]
geometry:
  # The collision box is the outer envelope: every contact (pad, conveyor, guide) is outside.
  - shape: box
    size: [0.100, 0.060, 0.030]
    pose: [0.0, 0.0, 0.015, 0.0, 0.0, 0.0]
    color: [0.80, 0.82, 0.80, 1.0]
grasp_point: [0.0, 0.0, 0.030]
grasp_yaw_deg: 0.0
# Pixel areas below assume the default palm camera (320 x 240, 75° vertical field of view,
# f ≈ 156 px) at 0.06..0.25 m from the feature.
visual_feature:
  kind: color_blob
  color_rgb: [204, 209, 204]
  tolerance: 40
  min_area_px: 1500
  max_area_px: 60000
contact:
  mu_static: 0.5
  mu_dynamic: 0.4
  dissipation: 10.0
