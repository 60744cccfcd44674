# Brass block: Experiment 1 of Abe et al., "the densest and heavy" part (DESIGN.md §2.5).
# Modelled on a machined free-cutting brass (CuZn39Pb3, 8.5 g/cm³) block of 52 x 30 x 18 mm
# (0.239 kg: the densest part and heavy, just lighter than the steel bracket).
# Why not 30 x 30 x 20 mm (the first version): fingers 1 and 2, parallel and side by side, sit
# 26 mm either side of finger 3 (hinges 52 mm apart, three_finger_hand.sdf), so their Ø20 cups
# cover 16..36 mm either side of finger 3 and missed a 30 mm-wide block (15 mm either side): finger 3 pushed it away. At
# 52 mm the cups of fingers 1 and 2 bear with half their faces (10 mm) on the block's side
# faces (at 44 mm, with 6 mm, the block rolled in the closing grip). 18 mm tall: see grasp_point.
name: brass_block
description: 52 x 30 x 18 mm brass block (0.239 kg, 8.5 g/cm³); 3-finger pinch across y
grasp_method: pinch_3
mass: 0.314
# Uniform solid: com and inertia omitted, computed from the geometry.
geometry:
  - shape: box
    size: [0.070, 0.030, 0.026]
    pose: [0.0, 0.0, 0.013, 0.0, 0.0, 0.0]
    color: [0.78, 0.62, 0.30, 1.0]
# The fingers close across y (yaw 90°, on the 52 x 18 mm faces), over the centre, 17 mm up (not
# at mid-height): closed on a 30 mm part the large cups' lower rims reach 9.8 mm and the
# fingertips 12.5 mm below the cups' centres, so centred at 17 mm, with the part lifted 3.5 mm
# in the slide phase, they pass 2 mm over the guide's 6 mm walls (place_fixture.sdf), and they
# bear on the faces from 7 mm up to the top (18 mm).
grasp_point: [0.0, 0.0, 0.020]
grasp_yaw_deg: 90.0
grasp_width: 0.030
# 0.24 kg, against the PCB's 0.05 kg the pinch phases were tuned on: twice their squeeze
# (3 N from finger 3, 1.5 N from each of 1 and 2, held 3 N by friction; 6 N holds the block
# through the transfer's accelerations).
grip_scale: 3.0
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
