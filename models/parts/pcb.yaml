# Printed circuit board: the Experiment-2 part of Abe et al. with surface-mount parts and no
# suction face, picked by a 3-finger pinch, two parallel fingers opposing one (Abe et al. §4).
# Modelled on a 70 x 60 mm, 1.6 mm FR-4 board (1.85 g/cm³, green solder mask) kitted with four
# nylon M3 hex standoffs (Ø5.5 x 18 mm, 0.3 g each) fitted under its corners, so the board sits
# 18 mm above the surface and the fingers, whose tips reach 15 mm beyond the large cups' centres,
# can close on its edges. Populated with a QFP-64, an SOIC-8, an SOT-223 regulator, a 12 mm power
# inductor, two aluminium electrolytic capacitors, an HC-49 crystal, a 2 x 10 pin header, a
# micro-USB socket and 0805 capacitors. All parts stay 5 mm inside the board's edges, the tall
# ones 10 mm inside its x edges, so the fingers close on the bare board edges along x
# (grasp_width = the board's length along x). The board is 70 mm along x rather than 80 mm: at
# 80 mm the fingers meet the edges at about -36° flex, and their cup faces, tilted by the flex,
# would squeeze the board out downwards (tan 36° exceeds the cup-board friction); at 70 mm the
# contact flex is about -31°.
name: pcb
description: 70 x 60 x 1.6 mm FR-4 board with SMD parts on 18 mm standoffs (22 g); 3-finger pinch on its x edges
grasp_method: pinch_3
# No task named: the 3-finger place rule (controller/handling.py) places a board whose pinched
# edges begin above the guide's walls low, one wall at a time (phases/tasks/pinch_3_wall_by_wall.yaml).
mass: 0.022
# com and inertia omitted: computed from the primitives as one uniform solid of 22 g (an
# approximation: the standoffs and the parts are lighter than their share of the volume).
geometry:
  - shape: box            # the board, on the standoffs
    size: [0.070, 0.060, 0.0016]
    pose: [0.0, 0.0, 0.0188, 0.0, 0.0, 0.0]
    color: [0.05, 0.35, 0.15, 1.0]
  - shape: cylinder       # nylon M3 hex standoff, Ø5.5 x 18 mm (as a cylinder)
    size: [0.00275, 0.018]
    pose: [0.03225, 0.02725, 0.009, 0.0, 0.0, 0.0]
    color: [0.92, 0.92, 0.88, 1.0]
  - shape: cylinder       # standoff
    size: [0.00275, 0.018]
    pose: [-0.03225, 0.02725, 0.009, 0.0, 0.0, 0.0]
    color: [0.92, 0.92, 0.88, 1.0]
  - shape: cylinder       # standoff
    size: [0.00275, 0.018]
    pose: [0.03225, -0.02725, 0.009, 0.0, 0.0, 0.0]
    color: [0.92, 0.92, 0.88, 1.0]
  - shape: cylinder       # standoff
    size: [0.00275, 0.018]
    pose: [-0.03225, -0.02725, 0.009, 0.0, 0.0, 0.0]
    color: [0.92, 0.92, 0.88, 1.0]
  - shape: box            # QFP-64, 12 x 12 mm over the leads
    size: [0.012, 0.012, 0.0014]
    pose: [-0.012, 0.010, 0.0203, 0.0, 0.0, 0.0]
    color: [0.06, 0.06, 0.07, 1.0]
  - shape: box            # SOIC-8
    size: [0.005, 0.004, 0.0015]
    pose: [0.008, 0.012, 0.02035, 0.0, 0.0, 0.0]
    color: [0.06, 0.06, 0.07, 1.0]
  - shape: box            # SOT-223 regulator
    size: [0.0065, 0.007, 0.0018]
    pose: [0.004, -0.006, 0.0205, 0.0, 0.0, 0.0]
    color: [0.06, 0.06, 0.07, 1.0]
  - shape: box            # 12 x 12 x 6 mm shielded power inductor
    size: [0.012, 0.012, 0.006]
    pose: [0.018, -0.012, 0.0226, 0.0, 0.0, 0.0]
    color: [0.20, 0.20, 0.22, 1.0]
  - shape: cylinder       # electrolytic capacitor Ø8 x 10.5 mm
    size: [0.004, 0.0105]
    pose: [0.016, 0.016, 0.02485, 0.0, 0.0, 0.0]
    color: [0.75, 0.75, 0.78, 1.0]
  - shape: cylinder       # electrolytic capacitor Ø6.3 x 7.7 mm
    size: [0.00315, 0.0077]
    pose: [-0.021, -0.008, 0.02345, 0.0, 0.0, 0.0]
    color: [0.75, 0.75, 0.78, 1.0]
  - shape: box            # HC-49/SMD crystal
    size: [0.0114, 0.0047, 0.0036]
    pose: [0.000, 0.021, 0.0214, 0.0, 0.0, 0.0]
    color: [0.75, 0.75, 0.78, 1.0]
  - shape: box            # 2 x 10 pin header, 2.54 mm pitch
    size: [0.0254, 0.0051, 0.0085]
    pose: [-0.006, -0.020, 0.02385, 0.0, 0.0, 0.0]
    color: [0.06, 0.06, 0.07, 1.0]
  - shape: box            # micro-USB socket
    size: [0.0075, 0.0055, 0.0028]
    pose: [-0.026, 0.018, 0.021, 0.0, 0.0, 0.0]
    color: [0.75, 0.75, 0.78, 1.0]
  - shape: box            # 0805 capacitor
    size: [0.002, 0.00125, 0.0009]
    pose: [-0.004, -0.011, 0.02005, 0.0, 0.0, 0.0]
    color: [0.55, 0.45, 0.30, 1.0]
  - shape: box            # 0805 capacitor
    size: [0.002, 0.00125, 0.0009]
    pose: [0.010, -0.022, 0.02005, 0.0, 0.0, 0.0]
    color: [0.55, 0.45, 0.30, 1.0]
# The point between the fingers: the board's centre at mid-thickness.
grasp_point: [0.0, 0.0, 0.0188]
grasp_yaw_deg: 0.0
grasp_width: 0.070
# Pixel areas: default palm camera (f ≈ 156 px) at 0.06..0.25 m from the board.
visual_feature:
  kind: color_blob
  color_rgb: [13, 89, 38]
  tolerance: 40
  min_area_px: 1000
  max_area_px: 60000
contact:
  mu_static: 0.5
  mu_dynamic: 0.4
  dissipation: 10.0
