# 1 cm-wide resin part: the Experiment-2 part of Abe et al. whose suction spot is off its centre
# of mass (Abe et al. §4). Modelled on a small moulded lever in black glass-filled PPS
# (PPS-GF40, 1.65 g/cm³): a 40 x 10 x 6 mm bar with a 14 x 10 x 2 mm boss on its +x end that
# carries a brass M3 heat-set insert (Ø5 x 6 mm, 8.5 g/cm³). Boss and insert pull the COM 3.2 mm
# towards +x; the flat for the small pad (Ø6 mm) is at x = -7 mm, 10.2 mm from the COM.
name: resin_part_1cm
description: 40 x 10 x 8 mm PPS-GF40 lever with a brass-insert boss; small-pad suction 10 mm off the COM
grasp_method: small_suction
mass: 0.00523
# Not uniform (the brass insert), so COM and inertia are given: bar + boss in PPS-GF40 plus the
# insert's excess density, about the COM.
com: [0.00315, 0.0, 0.00366]
inertia: [6.089e-08, 7.220e-07, 7.373e-07, 0.0, -3.408e-08, 0.0]
geometry:
  - shape: box            # the bar
    size: [0.040, 0.010, 0.006]
    pose: [0.0, 0.0, 0.003, 0.0, 0.0, 0.0]
    color: [0.08, 0.08, 0.08, 1.0]
  - shape: box            # the boss around the insert, x = 6..20 mm
    size: [0.014, 0.010, 0.002]
    pose: [0.013, 0.0, 0.007, 0.0, 0.0, 0.0]
    color: [0.08, 0.08, 0.08, 1.0]
grasp_point: [-0.007, 0.0, 0.006]
# Finger 3 points along +y of the part (grasp frame x = -y): its large cup, 30 mm further out
# along the finger at the small cup's lip height, then overhangs the open side of the seat, never
# a guide wall (at yaw 0 it lands on the -x wall's top) nor the boss (yaw 180).
grasp_yaw_deg: -90.0
# Pixel areas: default palm camera (f ≈ 156 px) at 0.05..0.25 m from the part.
visual_feature:
  kind: dark_blob
  color_rgb: [20, 20, 20]
  tolerance: 60
  min_area_px: 100
  max_area_px: 8000
contact:
  mu_static: 0.45
  mu_dynamic: 0.35
  dissipation: 10.0
# Placed by the camera on the guide's mark (not pushed against the walls): seated 1 mm clear of
# each side wall, so that the part, which hangs tilted off its small pad, does not catch a
# wall's top edge on the way down.
seat_clearance: 0.001
