# Steel bracket: Experiment 1 of Abe et al., "the heaviest, with an off-centre centre of mass"
# (Abe et al. §4). Modelled on a machined steel mounting block (7.85 g/cm³), 70 x 30 x 26 mm,
# solid in its +x half and pocketed in its -x half (a 35 x 22 x 20 mm pocket open at the top
# and at the -x end, between 4 mm side walls on a 6 mm floor): 0.308 kg, the heaviest part, its
# COM 6.9 mm towards +x from the footprint centre, where the fingers close.
# The pinched side faces are full-length and full-height, as on the brass block (see there for
# why 70 mm long and 26 mm tall with this hand and guide).
name: steel_bracket
description: 70 x 30 x 26 mm steel block, pocketed in one half (0.308 kg), COM 6.9 mm off centre; 3-finger pinch across y
grasp_method: pinch_3
mass: 0.308
# Uniform steel: com and inertia omitted, computed from the geometry (the COM at x = +6.9 mm).
geometry:
  - shape: box            # floor
    size: [0.070, 0.030, 0.006]
    pose: [0.0, 0.0, 0.003, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
  - shape: box            # side wall at +y (a pinched face)
    size: [0.070, 0.004, 0.020]
    pose: [0.0, 0.013, 0.016, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
  - shape: box            # side wall at -y (a pinched face)
    size: [0.070, 0.004, 0.020]
    pose: [0.0, -0.013, 0.016, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
  - shape: box            # the solid +x half between the walls
    size: [0.035, 0.022, 0.020]
    pose: [0.0175, 0.0, 0.016, 0.0, 0.0, 0.0]
    color: [0.62, 0.63, 0.66, 1.0]
# The fingers close across y (yaw 90°) on the side faces, 20 mm up, over the COM (x = 6.9 mm),
# as a fitter would teach it. Measured: closed over the footprint centre, the offset's 21 mN m
# pitched the block 8° in the grip while the slide pushed it on the guide's x wall; the pads'
# changed readings then drove the slide away from the y wall (35 mm off the seat).
grasp_point: [0.0069, 0.0, 0.020]
grasp_yaw_deg: 90.0
grasp_width: 0.030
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
