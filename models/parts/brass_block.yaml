# Brass block: Experiment 1 of Abe et al., "the densest and heavy" part (Abe et al. §4).
# Modelled on a machined free-cutting brass (CuZn39Pb3, 8.5 g/cm³) rectangular hollow block,
# 70 x 30 x 26 mm with 5 mm walls (0.274 kg): the densest material and heavy.
# Why this shape (measured, on the hand of models/hand/three_finger_hand.sdf):
#  * 70 mm long: fingers 1 and 2, parallel and side by side, sit 26 mm either side of finger 3,
#    their Ø20 cups covering 16..36 mm: on a shorter block (52, 60 mm) they bore with part of
#    their faces only, read less than their share of finger 3's force, and the grip regulation
#    (eq. 4) drifted the block along the belt without ever coming to rest.
#  * 26 mm tall, pinched 20 mm up: the fingertips reach 12.5 mm below the large cups' centres,
#    so at 20 mm they are 7.5 mm above the seat's floor, over the guide's 6 mm walls, when the
#    part touches down beside them (pinched lower, a finger landed on a wall).
name: brass_block
description: 70 x 30 x 26 mm hollow brass block, 5 mm walls (0.274 kg, 8.5 g/cm³); 3-finger pinch across y
grasp_method: pinch_3
mass: 0.274
# Uniform brass: com and inertia omitted, computed from the four walls.
geometry:
  - shape: box            # bottom wall
    size: [0.070, 0.030, 0.005]
    pose: [0.0, 0.0, 0.0025, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
  - shape: box            # top wall
    size: [0.070, 0.030, 0.005]
    pose: [0.0, 0.0, 0.0235, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
  - shape: box            # side wall at +y (a pinched face)
    size: [0.070, 0.005, 0.016]
    pose: [0.0, 0.0125, 0.013, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
  - shape: box            # side wall at -y (a pinched face)
    size: [0.070, 0.005, 0.016]
    pose: [0.0, -0.0125, 0.013, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
# The fingers close across y (yaw 90°, on the 70 x 26 mm side faces), over the centre, 20 mm up.
grasp_point: [0.0, 0.0, 0.020]
grasp_yaw_deg: 90.0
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
