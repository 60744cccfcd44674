# Thin steel plate: Experiment 1 of Abe et al., "thin, with an uneven shape, the heaviest such"
# (Abe et al. §4). Modelled on a 4 mm hot-rolled steel plate (7.85 g/cm³) bent into a channel
# 70 x 26 x 26 mm, open at the top, with two embossed ribs along its floor and a welded M6 nut
# near its +x end: thin and uneven (no flat face for a cup to seal on), 0.164 kg.
# Pinched on the outer faces of its two flanges, which are full-length and full-height, as on
# the brass block (see there for why 70 mm long and 26 mm tall with this hand and guide).
# 26 mm wide, not 30: the fingers then close nearly upright (flex -4..-9°) and the pads bear
# evenly. Measured at 30 mm (flex -9..-11°) on a 2 mm version: the pads of 1 and 2 read
# 0.19 mm/N and finger 3's 0.32 mm/N, the eq. (4) regulation (1 and 2 at half of 3) pushed the
# light channel along the belt without end and the close timed out (the heavy brass block, held
# by the belt's friction, stays put). 4 mm, not 2 mm (92 g): at a 1x, 2x or 3x squeeze the
# light channel twisted in the pads against the guide's wall, or jumped on release, and landed
# 1.0-1.9 mm off (1-4 of 5 seated).
name: thin_steel_plate
description: 4 mm steel plate bent into a 70 x 26 x 26 mm channel, ribbed floor, welded nut (0.164 kg); 3-finger pinch across y
grasp_method: pinch_3
mass: 0.164
# Uniform steel: com and inertia omitted, computed from the geometry.
geometry:
  - shape: box            # the floor
    size: [0.070, 0.026, 0.004]
    pose: [0.0, 0.0, 0.002, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
  - shape: box            # flange at +y (a pinched face)
    size: [0.070, 0.004, 0.022]
    pose: [0.0, 0.011, 0.015, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
  - shape: box            # flange at -y (a pinched face)
    size: [0.070, 0.004, 0.022]
    pose: [0.0, -0.011, 0.015, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
  - shape: box            # embossed rib at +y
    size: [0.060, 0.004, 0.002]
    pose: [0.0, 0.005, 0.005, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
  - shape: box            # embossed rib at -y
    size: [0.060, 0.004, 0.002]
    pose: [0.0, -0.005, 0.005, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
  - shape: cylinder       # welded M6 nut (Ø10 x 5 mm, as a cylinder), on the floor
    size: [0.005, 0.005]
    pose: [0.022, 0.0, 0.0065, 0.0, 0.0, 0.0]
    color: [0.55, 0.57, 0.60, 1.0]
# The fingers close across y (yaw 90°) on the flanges, 20 mm up, over the centre.
grasp_point: [0.0, 0.0, 0.020]
grasp_yaw_deg: 90.0
grasp_width: 0.026
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the part.
visual_feature:
  kind: color_blob
  color_rgb: [140, 145, 153]
  tolerance: 35
  min_area_px: 600
  max_area_px: 40000
contact:
  mu_static: 0.45
  mu_dynamic: 0.35
  dissipation: 10.0
