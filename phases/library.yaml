# The shared control-phase library (Abe et al. §2.3.4): every phase once, by name.
# Tasks (phases/tasks/*.yaml) are ordered lists of these names. Schema and conventions:
# drake_kitting/config/phases.py (class Phase). In short:
#   * 6-vectors and 6x6 gains: [x, y, z, rx, ry, rz], world frame, m, m/s, rad, rad/s.
#     A gain may be a scalar, 6 entries (the diagonal) or a 6x6 matrix.
#   * Finger vectors (q_d, k_fd, k_ff): per finger (spread, flex) [rad], fingers 1, 2, 3.
#     A phase without q_d keeps the finger command it starts with.
#     Positive flex closes a finger; -1.5708 (-90 deg) turns its cups to face down (suction),
#     -2.0944 (-120 deg) stows it out of the way; spread 1.0472 (60 deg) on fingers 1 and 2 makes
#     them parallel, facing finger 3 (three-finger pinch); spread -0.5236 (-30 deg) on fingers 1
#     and 2 makes them face each other (two-finger pinch).
#   * offset: [x, y, z (m), roll, pitch, yaw (deg)] of the target tool frame in the reference
#     frame, whose +z is the approach (down): z -0.04 = 40 mm above. With offset_frame: part the
#     offset is in the given part pose's frame (+z up): z 0.02 = 20 mm above the seat.
#   * k_ff on a flex joint is negative: the finger closes while its pad force is below
#     f_fng_ref and opens while above (eq. 4 with a set-point, see hand_command_generator.py).
#
# A comment says what a value does and why; the measurements behind the tuned values are in
# docs/design_notes.md ("The phase library's values"), by phase.

defaults:
  eps_arm: 0.004
  eps_hnd: 0.05
  min_duration: 0.03
  settle_time: 0.01
  timeout: 3.0
  v_max: 0.8
  w_max: 3.0
  qdot_max: 4.0

phases:
  # ------------------------------------------------------------------ suction, finger 3's cups
  approach_pick_large_cup: &approach_pick_suction
    description: over the given pick pose, 15 mm above, finger 3's cups turned down
    reference: pick
    offset: [0, 0, -0.015, 0, 0, 0]
    tool_point: finger_3_cup_large
    q_d: [0, -2.0944, 0, -2.0944, 0, -1.5708]
    K_xa: [10, 10, 10, 8, 8, 8]
    eps_arm: 0.01
    v_max: 1.0
  approach_pick_small_cup:
    <<: *approach_pick_suction
    tool_point: finger_3_cup_small

  descend_to_part_large_cup: &descend_suction
    description: straight down onto the grasp point as the camera found it, until the pad's
      push-in balances the descent (eq. 1)
    reference: pick_by_view
    view_offset: [0, 0, -0.1, 0, 0, 0]
    tool_point: finger_3_cup_large
    r_d: [0, 0, -0.1, 0, 0, 0]
    K_xa: [10, 10, 0, 8, 8, 8]
    K_fh: [0, 0, 0.1, 0, 0, 0]
    suction: [finger_3_cup_large]
    settle_time: 0.02
    timeout: 2.0
  descend_to_given_part_large_cup:
    # For a cell without a camera (phases/tasks/large_suction_blind.yaml): the given pick pose
    # as it is; the large cup's compliance takes up what of its error it can.
    <<: *descend_suction
    description: lower onto the given grasp point until the pad's push-in balances the descent
    reference: pick
  descend_to_part_small_cup:
    <<: *descend_suction
    description: straight down onto the grasp point as the camera found it, until the pad's
      push-in balances the descent
    reference: pick_by_view
    view_offset: [0, 0, -0.07, 0, 0, -15]  # the view's (view_part_small_cup)
    tool_point: finger_3_cup_small
    K_fh: [0, 0, 0.24, 0, 0, 0]
    K_xa: [10, 10, 0, 16, 16, 16]
    # The valve stays shut until the lip rests on the part (suck_small_cup): opened on the way
    # down, the capture band pulled a light part up off the belt, tipped 5° to meet the lip,
    # and it fell back 0.8 mm aside (docs/design_notes.md, session 17).
    suction: []
    # 0.08 m/s, slower than the large cup: struck 10 mm off its centre of mass, the 1 cm part
    # twists in the cup (docs/design_notes.md).
    r_d: [0, 0, -0.08, 0, 0, 0]

  suck_large_cup: &suck
    description: keep pressing gently until the cup reads sealed
    reference: current
    tool_point: finger_3_cup_large
    r_d: [0, 0, -0.02, 0, 0, 0]
    K_xa: [10, 10, 0, 8, 8, 8]
    K_fh: [0, 0, 0.02, 0, 0, 0]
    suction: [finger_3_cup_large]
    require_vacuum: [finger_3_cup_large]
    finish: arm
    timeout: 0.6
  suck_small_cup:
    <<: *suck
    tool_point: finger_3_cup_small
    K_fh: [0, 0, 0.04, 0, 0, 0]
    suction: [finger_3_cup_small]
    require_vacuum: [finger_3_cup_small]
    # Let the vacuum build (tau_build 30 ms) before the lift pulls: a 5 g part hanging 10 mm
    # off its Ø6 mm spot turns in the cup when lifted on a half-built seal.
    min_duration: 0.08

  lift_large_cup: &lift_suction
    description: lift 30 mm, holding the vacuum; ends once the lift has slowed (the approach
      to the place takes over)
    reference: current
    offset: [0, 0, -0.03, 0, 0, 0]
    tool_point: finger_3_cup_large
    K_xa: [15, 15, 15, 8, 8, 8]
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    eps_arm: 0.05
    v_max: 0.6
  lift_small_cup:
    <<: *lift_suction
    tool_point: finger_3_cup_small
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
    # A gentle start: lifted at full speed the part turns about the cup, a yaw no sensor sees
    # (docs/design_notes.md).
    a_max: 2.0
    v_max: 0.3

  approach_place_large_cup: &approach_place_suction
    description: over the given seat, 24 mm off the guide's walls (more than the pick and place
      errors together), 25 mm above (clear of the 6 mm walls, 12 mm when chosen)
    reference: place
    offset_frame: part
    offset: [0.016, 0.016, 0.025, 0, 0, 0]
    tool_point: finger_3_cup_large
    K_xa: [15, 15, 15, 10, 10, 10]
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    eps_arm: 0.02
    v_max: 1.2
  approach_place_small_cup:
    <<: *approach_place_suction
    tool_point: finger_3_cup_small
    # The 5 g part hangs off its suction spot: a gentle start (≤ 4 m/s²) keeps it from
    # turning on the small cup.
    K_xa: [10, 10, 10, 8, 8, 8]
    a_max: 4.0
    v_max: 0.8
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]

  descend_to_guide_bottom_large_cup: &guide_bottom_suction
    description: lower the held part until it rests on the seat (tared force balances descent)
    reference: place
    offset_frame: part
    offset: [0.016, 0.016, 0, 0, 0, 0]
    tool_point: finger_3_cup_large
    r_d: [0, 0, -0.15, 0, 0, 0]
    K_xa: [10, 10, 0, 8, 8, 8]
    K_fh: [0, 0, 0.3, 0, 0, 0]
    f_hnd_tare: true
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    settle_time: 0.02
    timeout: 2.0
  descend_to_guide_bottom_small_cup:
    <<: *guide_bottom_suction
    tool_point: finger_3_cup_small
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]

  push_to_guide_side_large_cup:
    description: push the part towards the guide's -y wall (the seat's) until it stops there
    reference: place
    tool_point: finger_3_cup_large
    r_d_frame: place
    # One wall at a time, -y first however the place error starts the part: met the -x wall
    # first, a part pushed to both tipped on it and stopped short of -y (docs/design_notes.md,
    # session 21). x force-free; the slide into the corner below carries on from this tare.
    r_d: [0, -0.08, -0.002, 0, 0, 0]
    K_xa: [0, 0, 0, 8, 8, 8]
    K_fh: [0.5, 0.4, 0.05, 0, 0, 0]
    f_hnd_tare: true
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    eps_arm: 0.016
    settle_time: 0.04
    min_duration: 0.15
    timeout: 2.0
  slide_into_guide_corner_large_cup: &guide_corner_suction
    description: push the part towards the guide's corner (-x, -y of the seat) until it stops
    reference: place
    tool_point: finger_3_cup_large
    r_d_frame: place
    # A light press, a firm push, faster towards -y (the push stops at f_hnd = r_d / K_fh: x 0.08,
    # y 0.2): else the case stalls on the floor's friction short of a wall (docs/design_notes.md).
    r_d: [-0.04, -0.08, -0.002, 0, 0, 0]
    K_xa: [0, 0, 0, 8, 8, 8]
    K_fh: [0.5, 0.4, 0.05, 0, 0, 0]
    f_hnd_tare: true
    # The side push's tare: its y stop on the wall (and the press) carry on unchanged.
    f_hnd_tare_carry: true
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    # 16 mm/s: above the cup's creep on the case top in the corner (~12), below the 25-40 mm/s
    # of the case dragged along a wall (docs/design_notes.md).
    eps_arm: 0.016
    settle_time: 0.04
    min_duration: 0.15
    timeout: 2.0
  slide_into_guide_corner_small_cup:
    <<: *guide_corner_suction
    tool_point: finger_3_cup_small
    # The small part's drag on the seat tilts its cup about as much as a wall would the large
    # case's: a lower force gain, so that only a wall stops it.
    r_d: [-0.04, -0.04, -0.002, 0, 0, 0]
    K_fh: [0.3, 0.3, 0.05, 0, 0, 0]
    f_hnd_tare_carry: false
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
  # The risen-slide rule (controller/handling.py): a round part is slid into the corner off the
  # floor, between these two; the slides then hold the height they start at.
  rise_off_guide_bottom_large_cup:
    description: rise 4 mm off the seat's bottom (the cup's touch-down push-in, about 2 mm, and
      2 mm of air under the part, whose sides meet the 6 mm walls below their tops)
    reference: current
    offset: [0, 0, -0.004, 0, 0, 0]
    tool_point: finger_3_cup_large
    K_xa: [10, 10, 30, 8, 8, 8]
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    eps_arm: 0.01
    settle_time: 0.02
    min_duration: 0.04
    finish: arm
  set_down_in_guide_corner_large_cup:
    description: back down by the rise, onto the seat's floor in the corner (the touch-down's
      push-in again), the arm held still across
    reference: current
    # By position, not the touch-down's force loop: in the corner that loop rocked a cylinder
    # on the walls' edges and hopped it on the floor until the phase timed out. No push across:
    # landing levels a part that hangs tilted, which the pads read as a push off the walls
    # against the slides' tare (docs/design_notes.md, session 22).
    offset: [0, 0, 0.004, 0, 0, 0]
    tool_point: finger_3_cup_large
    K_xa: [0, 0, 30, 8, 8, 8]
    suction: [finger_3_cup_large]
    hold_vacuum: [finger_3_cup_large]
    eps_arm: 0.01
    settle_time: 0.02
    min_duration: 0.04
    timeout: 2.0
  seat_in_guide_corner_large_cup:
    <<: *guide_corner_suction
    description: push the part, set down near the corner, into it on the seat's floor (the slide
      into the corner, tared afresh)
    f_hnd_tare_carry: false
    # From a millimetre or two off the corner: the slide's 0.15 s floor is not needed (0.05 s:
    # seed 17000's round parts 14/14 either way, cycle -0.06 s at the median).
    min_duration: 0.05

  release_suction:
    description: valves shut; while the cup vents, the arm holds still across and keeps the pad's push along its axis as at entry (eq. 3's force term)
    reference: current
    # A light part still stuck to the venting cup rises at the cup's side; with the arm held
    # still too, seed 8000's 6 g small-suction box stayed propped 2.8 deg, 0.7 mm up (placed
    # 1.22 mm / 3.3 deg off); with the tared f_hnd z held at zero it lies flat (0.86 / 0.4).
    K_xa: [10, 10, 0, 8, 8, 8]
    K_fh: [0, 0, 0.3, 0, 0, 0]
    f_hnd_tare: true
    min_duration: 0.1
    finish: arm

  retreat:
    description: back 30 mm along the approach, clear of the part (ends once clear and slowing)
    reference: current
    offset: [0, 0, -0.03, 0, 0, 0]
    K_xa: [25, 25, 25, 8, 8, 8]
    eps_arm: 0.06

  # ------------------------------------------------ small part: place on the guide mark (camera)
  # --- Picking by the camera (eq. 5's pick-side Δcam; the paper picked every Experiment-2 part
  # this way): the palm camera over the part's taught feature (kitting/teach.py), visual
  # feedback until the feature is centred, then the given pick corrected by what it found.
  view_part_small_cup:
    description: the palm camera 70 mm above the part's taught feature, finger 3's cups down
    reference: pick_view
    # Turned -15 deg about the optical axis: the 1 cm bar never lies along the pixel rows. The
    # part is taught in this view (kitting/teach.py, view_yaw; docs/design_notes.md).
    # 70 mm, not the large parts' 100: a small blob's yaw jitters half as much (the cup's lip
    # stays 44 mm above the part).
    offset: [0, 0, -0.07, 0, 0, -15]
    # Looking straight down, as the part was taught: the given pick's tilt (1.5 deg) slanted the
    # view of a 10 mm tall box enough to read its yaw 0.7-1 deg off (docs/design_notes.md,
    # session 18). The pick by view then follows the camera, not the given tilt.
    level: true
    tool_point: camera
    q_d: [0, -2.0944, 0, -2.0944, 0, -1.5708]
    K_xa: [15, 15, 15, 10, 10, 10]
    eps_arm: 0.05
    v_max: 1.5
  view_part_large_cup:
    description: the palm camera 100 mm above the part's taught feature, finger 3's cups down
    reference: pick_view
    offset: [0, 0, -0.1, 0, 0, 0]
    tool_point: camera
    q_d: [0, -2.0944, 0, -2.0944, 0, -1.5708]
    K_xa: [15, 15, 15, 10, 10, 10]
    eps_arm: 0.05
    v_max: 1.5
  view_part_pinch_3:
    description: the palm camera 100 mm above the part's taught feature, 1 and 2 parallel facing
      3, open wide
    reference: pick_view
    offset: [0, 0, -0.1, 0, 0, 0]
    tool_point: camera
    q_d: [1.0472, -0.8727, 1.0472, -0.8727, 0, -0.8727]
    # K_xa 30 with a braking limit (d_max): a shorter tail than K_xa 15's (docs/design_notes.md).
    K_xa: [30, 30, 30, 10, 10, 10]
    eps_arm: 0.02
    v_max: 1.5
    d_max: 10.0
  align_to_part:
    description: visual feedback (eq. 5, i_VFB = 1) until the part's feature is centred and at
      its taught yaw; the fingers keep their command
    reference: current
    i_VFB: 1
    camera_feature: part
    tool_point: camera
    # Metres per pixel derived from the view before it (K_cam_from_view: its stand-off / the
    # nominal focal length, e.g. 0.1 m / 156.4 px = 6.39e-4 for the large views, 0.07 m:
    # 4.48e-4 for the small cup's); the yaw's rad per rad.
    K_cam_from_view: true
    K_cam: [0, 0, 0, 0, 0, 1.0]
    K_xa: [12, 12, 0, 0, 0, 4]
    eps_arm: 0.005
    settle_time: 0.04
    min_duration: 0.05
    timeout: 2.0
  approach_pick_by_view_small_cup:
    description: 15 mm straight above the grasp point as the camera found it (the given pick
      corrected by the alignment)
    reference: pick_by_view
    view_offset: [0, 0, -0.07, 0, 0, -15]  # the view's (view_part_small_cup)
    offset: [0, 0, 0.008, 0, 0, 0]
    offset_frame: world
    tool_point: finger_3_cup_small
    # Rotation 20: the view's 15 deg turn is undone here.
    K_xa: [15, 15, 15, 20, 20, 20]
    eps_arm: 0.03
    v_max: 1.0
  approach_pick_by_view_large_cup:
    description: 15 mm straight above the grasp point as the camera found it (so that the cup
      holds the part where its file says; a guide push through an off-centre cup turned a
      case held 9 mm off and jammed it 13 mm short of the corner)
    reference: pick_by_view
    view_offset: [0, 0, -0.1, 0, 0, 0]
    offset: [0, 0, 0.015, 0, 0, 0]
    offset_frame: world
    tool_point: finger_3_cup_large
    K_xa: [15, 15, 15, 10, 10, 10]
    eps_arm: 0.03
    v_max: 1.0
  approach_pick_by_view_pinch_3:
    description: the pinch centre 30 mm straight above the grasp point as the camera found it
    reference: pick_by_view
    view_offset: [0, 0, -0.1, 0, 0, 0]
    offset: [0, 0, 0.03, 0, 0, 0]
    offset_frame: world
    tool_point: pinch_centre
    pinch_weights: [0.25, 0.25, 0.5]
    # K_xa 30 with d_max: the tail of the move, as view_part_pinch_3.
    K_xa: [30, 30, 30, 10, 10, 10]
    eps_arm: 0.01
    v_max: 1.0
    d_max: 10.0

  approach_guide_mark:
    description: the palm camera 80 mm above the given guide mark, looking down
    reference: mark
    mark_grasp_yaw: true
    # In the mark's frame (z up): 80 mm above it, turned over so that the approach axis is down.
    offset: [0, 0, 0.08, 180, 0, 0]
    tool_point: camera
    K_xa: [15, 15, 15, 10, 10, 10]
    a_max: 4.0
    v_max: 1.2
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
    eps_arm: 0.05
  align_to_guide_mark:
    description: visual feedback (eq. 5, i_VFB = 1) until the mark is centred in the image
    reference: current
    i_VFB: 1
    tool_point: camera
    # eq. (5)'s K_cam: metres per pixel derived from approach_guide_mark's 80 mm
    # (K_cam_from_view; focal length ~156.4 px at 320x240, 75 deg fov: 5.12e-4).
    K_cam_from_view: true
    K_cam: [0, 0, 0, 0, 0, 1.0]
    K_xa: [15, 15, 0, 0, 0, 8]
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
    eps_arm: 0.004
    settle_time: 0.05
    min_duration: 0.05
    timeout: 2.0
  approach_seat_by_mark:
    description: over the seat as the camera found it (the given place corrected by the mark),
      15 mm up
    reference: place_by_mark
    level: true  # the camera saw no tilt; the given one is no better than none
    mark_grasp_yaw: true
    mark_offset: [0, 0, 0.08, 180, 0, 0]
    # Straight above in world: a tilt in the given place pose must not move the stand-off
    # sideways (docs/design_notes.md).
    offset_frame: world
    # 5 mm: above the seat's height error at the given poses' worst (Monte Carlo z 3 mm plus
    # a 1.5 deg tilt over the fixture, 1.3 mm), the rest descended at the light press's speed.
    offset: [0, 0, 0.005, 0, 0, 0]
    tool_point: finger_3_cup_small
    K_xa: [15, 15, 15, 10, 10, 10]
    a_max: 4.0
    v_max: 0.8
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
    eps_arm: 0.03
  descend_to_seat_by_mark:
    description: straight down onto the seat as the camera found it, until the part rests on
      it (the tared force balances the descent)
    reference: place_by_mark
    level: true  # the camera saw no tilt; the given one is no better than none
    mark_grasp_yaw: true
    mark_offset: [0, 0, 0.08, 180, 0, 0]
    tool_point: finger_3_cup_small
    # A light press (f = r_d / K_fh, f_hnd the six pads' mean: 0.4 N on the small cup), met at
    # 40 mm/s: pressed at 1 N (r_d 0.1), a 1.5-3 g part was snapped 2-14 deg aside by the pad's
    # springs as the cup let go (docs/design_notes.md, session 18). K_fh no higher: at 1.0 the
    # press loop rings (the pads' 2 ms latency).
    r_d: [0, 0, -0.04, 0, 0, 0]
    K_xa: [12, 12, 0, 8, 8, 8]
    K_fh: [0, 0, 0.6, 0, 0, 0]
    f_hnd_tare: true
    suction: [finger_3_cup_small]
    hold_vacuum: [finger_3_cup_small]
    settle_time: 0.02
    timeout: 2.0

  # ------------------------------------------------------------------- three-finger pinch (2 vs 1)
  approach_pick_pinch_3: &approach_pick_pinch
    description: over the given grasp point, 30 mm above, 1 and 2 parallel facing 3, open wide
    reference: pick
    offset: [0, 0, -0.03, 0, 0, 0]
    tool_point: pinch_centre
    pinch_weights: [0.25, 0.25, 0.5]
    # -50 deg flex: the lips 106 mm apart, 18 mm clear of a 70 mm part's edges (10 mm pose error).
    q_d: [1.0472, -0.8727, 1.0472, -0.8727, 0, -0.8727]
    K_xa: [15, 15, 15, 10, 10, 10]
    eps_arm: 0.02
    v_max: 1.5
  descend_to_pinch_3: &descend_pinch
    description: lower the open fingers until the pads are level with (2 mm above) the grasp point
    reference: pick
    # 2 mm above: closing, the lips drop in the palm (7 mm from -50 to -31 deg) faster than the arm
    # rises to hold them; lips that end below the edge lift it on their rims and tilt it.
    offset: [0, 0, -0.002, 0, 0, 0]
    tool_point: pinch_centre
    pinch_weights: [0.25, 0.25, 0.5]
    K_xa: [20, 20, 20, 10, 10, 10]
    eps_arm: 0.004
    v_max: 0.4
  descend_by_view_to_pinch_3:
    <<: *descend_pinch
    description: lower the open fingers until the pads are 2 mm above the grasp point as the
      camera found it
    reference: pick_by_view
    view_offset: [0, 0, -0.1, 0, 0, 0]
    offset: [0, 0, 0.002, 0, 0, 0]
    offset_frame: world
    # K_xa 30 with d_max 5: a shorter tail than K_xa 20's (docs/design_notes.md).
    K_xa: [30, 30, 30, 10, 10, 10]
    d_max: 5.0
  close_pinch_3: &close_pinch
    description: close until each finger's pads read f_fng_ref; the arm holds the pinch centre
    reference: current
    tool_point: pinch_centre
    pinch_weights: [0.25, 0.25, 0.5]
    # Flex 0 (fingers straight down) is just beyond contact for every part (a 70 mm edge at
    # -31 deg, 30 mm at -11 deg): eq. (4)'s force integral only has to cancel the ramp's overshoot.
    q_d: [1.0472, 0, 1.0472, 0, 0, 0]
    # The lips, not the fingertips, carry the part: hold the pinch centre where it was (is_hv 1,
    # following the tips, lifts the lips and levers the part out of plane; docs/design_notes.md).
    K_xa: [10, 10, 30, 8, 8, 8]
    is_hv: 0
    k_fd: [0, 0.5, 0, 0.5, 0, 0.5]
    k_ff: [0, -3000, 0, -3000, 0, -3000]
    # Fingers 1 and 2 side by side oppose finger 3: each carries half of finger 3's force.
    f_fng_ref: [0.00075, 0.00075, 0.0015]
    # The squeeze and the 1-2 share regulated, not the balance between the sides (the part's):
    # off-scale pads cannot all meet their set-points on a rigid part (docs/design_notes.md).
    grip_sides: [[1, 2], [3]]
    qdot_max: 3.0
    min_duration: 0.1
    eps_arm: 0.01
    eps_hnd: 0.3
    finish: both
    timeout: 2.0
  lift_pinch_3: &lift_pinch
    description: lift 40 mm, still regulating the grip
    reference: current
    offset: [0, 0, -0.04, 0, 0, 0]
    tool_point: pinch_centre
    pinch_weights: [0.25, 0.25, 0.5]
    K_xa: [20, 20, 20, 8, 8, 8]
    k_fd: [0, 0.5, 0, 0.5, 0, 0.5]
    k_ff: [0, -1500, 0, -1500, 0, -1500]
    # Fingers 1 and 2 side by side oppose finger 3: each carries half of finger 3's force.
    f_fng_ref: [0.00075, 0.00075, 0.0015]
    grip_sides: [[1, 2], [3]]
    eps_arm: 0.05
    eps_hnd: 0.3
    finish: arm
    v_max: 0.6
  approach_place_pinch_3: &approach_place_pinch
    <<: *lift_pinch
    description: over the given seat, 14 mm off the guide's walls, 10 mm above
    reference: place
    offset_frame: part
    # 14 mm off the walls: clear of them after the given place and yaw errors and the grasp's
    # offset; each mm costs the slides below 20 ms (docs/design_notes.md).
    offset: [0.014, 0.014, 0.010, 0, 0, 0]
    # Level, not at the given seat's tilt: the upper system's ±1.5° is an error, and a rolled
    # wide part's edge rides over a 6 mm wall in the slides (docs/design_notes.md, session 24).
    level: true
    # K_xa 30: the transfer's tail, as view_part_pinch_3; the braking is d_max's.
    K_xa: [30, 30, 30, 10, 10, 10]
    eps_arm: 0.02
    v_max: 1.5
    a_max: 10.0
    d_max: 8.0
  descend_to_guide_bottom_pinch_3: &guide_bottom_pinch
    <<: *lift_pinch
    description: lower the held part until it rests on the seat's bottom
    reference: place
    offset_frame: part
    # Aim 6.5 mm below the given seat: the touch-down (f_hnd up) stops the descent where
    # K_fh f = K_xa Δx, and a seat lower than given is still reached (docs/design_notes.md).
    offset: [0.014, 0.014, -0.0065, 0, 0, 0]
    level: true  # as the approach
    K_xa: [10, 10, 10, 8, 8, 8]
    K_fh: [0, 0, 0.2, 0, 0, 0]
    f_hnd_tare: true
    # f_hnd z the larger of the readings with and without the tilt term: a tilted cup turning on to
    # its limit read the touch-down of tubes as a push down and the arm pressed on (session 19).
    f_hnd_z_larger: true
    k_fd: 0
    k_ff: 0
    v_max: 0.1
    # Ends at the arm's slowdown (10 mm/s; the free descent runs at K_xa 6.5 mm = 65 mm/s): at
    # 3 mm/s the arm crept on 0.4-0.8 s after the touch-down, the pads slid up the faces, and in
    # the corner the fingers lay on the walls' tops and tall parts' top edges met the small cups
    # (docs/design_notes.md, session 22).
    eps_arm: 0.01
    settle_time: 0.02
    timeout: 2.0
  descend_to_guide_bottom_by_push_pinch_3:
    <<: *guide_bottom_pinch
    description: lower the held part until it rests on the seat's bottom, sensed by the pads'
      push-in only
    # Push-in only (eq. (6) exactly; task pinch_3_wall_by_wall): the tilt term reads the PCB's
    # touch-down as a push down; the heavy parts need it (docs/design_notes.md).
    f_hnd_tilt: false
    # 3 mm/s: the PCB's push-in reads its touch-down (sin|flex| 0.49); at the slowdown's 10 mm/s
    # the wide low-placed parts landed worse (docs/design_notes.md, sessions 20-21).
    eps_arm: 0.003
  descend_to_guide_bottom_by_slowdown_pinch_3:
    <<: *guide_bottom_pinch
    description: lower the held part until it rests on the seat's bottom, the touch-down read as
      the arm's slowdown too (task pinch_3_wall_by_wall, for pads meeting the faces upright)
    # The risen place's descent (the anchor's values) under its own name, for the low place.
    # The larger of the two readings and ε_arm 10 mm/s: the free descent runs at
    # K_xa 6.5 mm = 65 mm/s, so the phase ends as the arm slows at the touch-down even where the
    # pads' push-in reads it only by its vertical share, sin|flex| (0.10-0.16 at 23-29 mm
    # pinches): read by the push-in only, with ε_arm 3 mm/s, the arm drove on and the pads slid
    # 5-8 mm up narrow parts' faces, the fingertips below the walls' tops (docs/design_notes.md,
    # sessions 20-21). The upright-descent rule (controller/handling.py) swaps it in for the
    # push-in-only descent where the pads meet the faces more upright than the PCB's (-29.6°).
    eps_arm: 0.01
  slide_into_guide_corner_pinch_3: &guide_corner_pinch
    <<: *lift_pinch
    description: push towards the guide's corner, 1 mm over the seat's bottom, until it stops
    reference: current
    # 2 mm back down from rise_off_guide_bottom_pinch_3's 3 mm: 1 mm over the floor the part
    # cannot pivot in the pads against the wall across the pinch axis (docs/design_notes.md).
    offset: [0, 0, 0.002, 0, 0, 0]
    r_d_frame: place
    r_d: [-0.05, -0.05, 0, 0, 0, 0]
    K_xa: [0, 0, 10, 8, 8, 8]
    # K_fh f = r_d at about 0.2 N of tared f_hnd (a light part pressed on a wall reads little);
    # v_max bounds the rebound from the contact transient (docs/design_notes.md).
    K_fh: [0.25, 0.25, 0, 0, 0, 0]
    v_max: 0.08
    # The fingers hold their command (no grip regulation): f_hnd x, y then change only with
    # external loads; regulating, the grip's own imbalance (p1 + p2 - p3) swamps a wall's push.
    k_fd: 0
    k_ff: 0
    f_hnd_tare: true
    # 15 mm/s: below the free pushing speed, above the arm's creep at rest against both walls
    # (docs/design_notes.md).
    eps_arm: 0.015
    settle_time: 0.03
    min_duration: 0.1
    timeout: 2.0
  # One wall at a time (task pinch_3_wall_by_wall, the PCB's: the two slides below): pushed into
  # the corner, a light part that meets the wall the pads barely sense (-y) first sticks there;
  # heavy parts keep the corner push (docs/design_notes.md).
  slide_to_guide_side_pinch_3:
    <<: *guide_corner_pinch
    description: push along -x of the seat (the pinch axis, whose wall the pads sense) to the
      guide's side wall, 1 mm over the seat's bottom, its y held
    r_d: [-0.05, 0, 0, 0, 0, 0]
    K_xa: [0, 10, 10, 8, 8, 8]
    K_fh: [0.25, 0, 0, 0, 0, 0]
    # eps_arm, settle_time: the corner push's (15 mm/s: below the free speed, 50 mm/s here).
  slide_along_guide_side_pinch_3:
    <<: *guide_corner_pinch
    description: from the side wall, push along it (-y of the seat) into the guide's corner
      until the part stops, its x held
    # x held on the wall (r_d x 5 mm/s into it at K_xa 10: 0.5 mm); 2 mm lower again, z yielding
    # to the seat's bottom (z-z 0.15: 15 mm of rise per unit of f_hnd z), so the release neither
    # flings nor drops it. At z-z 0.2 the hand rose 11 mm as the wall rolled a part on standoffs
    # (f_hnd z 0.5) and the part climbed the wall; at 0.1 the PCB is pressed down and flung
    # 0.8 mm as the fingers open (docs/design_notes.md, session 18).
    r_d: [-0.005, -0.05, 0, 0, 0, 0]
    K_xa: [10, 0, 10, 8, 8, 8]
    # Row y: y-y 0.25 (the push ends by the arm's creep at the wall), y-z 0.1: the brake of
    # slide_along_guide_side_over_floor_pinch_3 (the wall rolls the part about the pinch axis,
    # which the pads do not sense; the roll lifts its centre and reads as f_hnd z). Tuned on the
    # PCB; the lift-brake rule (controller/handling.py) raises it up to 0.2 for a part whose pads
    # meet its faces more upright, which read a vertical load less. At 0.2 the PCB's free slide
    # read the hold on the x wall as f_hnd z 0.15 and ran below ε_arm, 7 mm short (session 21).
    K_fh:
      - [0, 0, 0, 0, 0, 0]
      - [0, 0.25, 0.1, 0, 0, 0]
      - [0, 0, 0.15, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
    # 30 mm/s ends the push at the y wall (the pads slip there and the arm creeps on); 0.1 s
    # there squares the part on the wall, a yaw the camera does not see (docs/design_notes.md).
    eps_arm: 0.03
    settle_time: 0.1
  rise_off_guide_bottom_pinch_3: &rise_pinch
    <<: *guide_corner_pinch
    # Its own phase, before the slide (which tares f_hnd at entry): rising while sliding, the
    # pads' unloading reads as a push after the tare (docs/design_notes.md).
    description: rise 3 mm off the seat's bottom (the pads' rims clear the walls' tops), the grip held
    offset: [0, 0, -0.003, 0, 0, 0]
    r_d: [0, 0, 0, 0, 0, 0]
    K_fh: 0
    K_xa: [10, 10, 30, 8, 8, 8]
    f_hnd_tare: false
    # |v_arm| < 10 mm/s: within 0.33 mm of the 3 mm (K_xa z 30), 0.1 s.
    eps_arm: 0.01
    settle_time: 0.02
    min_duration: 0.04
    finish: arm
  # Place by guide contact, pinch axis first (task pinch_3). Written for a pinch across the
  # seat's x; for a part pinched across y, controller/handling.py swaps the x and y of every
  # r_d_frame: place phase (Task.with_pinch_axis_along_y). The wall across the pinch axis is
  # read by the pads' push-in, the other only by their tilt: a push along that weakly sensed axis
  # first presses on its wall unchecked, and the friction then stalls the push along it
  # (docs/design_notes.md).
  rise_clear_of_guide_walls_pinch_3:
    <<: *rise_pinch
    description: rise 4 mm off the seat's bottom (the slides run 2 mm over it), so that the part's
      sides meet the 6 mm walls well below their tops and the fingertips pass over them
    # The grasp-height rule puts the fingertips 1.5 mm over the walls with the part on the floor;
    # risen 6 mm, parts met the walls 5.6-5.9 mm up and rode onto them (design_notes.md, session 19).
    offset: [0, 0, -0.004, 0, 0, 0]
  slide_along_guide_side_over_floor_pinch_3:
    <<: *guide_corner_pinch
    description: from the wall across the pinch axis, push along it into the guide's corner at
      the same height (no floor friction to stall a heavy part), pressed lightly on that wall
    offset: [0, 0, 0, 0, 0, 0]
    r_d: [-0.005, -0.05, 0, 0, 0, 0]
    K_xa: [10, 0, 10, 8, 8, 8]
    # Row y: y-y 0.25 as slide_along_guide_side_pinch_3 (the push ends by the arm's creep at
    # the wall), and y-z 0.1: a push up on the hand brakes the push along the wall. The wall
    # meets the part below the pads and rolls it about the pinch axis, which the pads do not
    # sense; the roll lifts the part's centre (f_hnd z 0.05 N sliding, 0.6-0.9 N at the wall).
    # Gains in world axes, as every K_fh here (docs/design_notes.md, session 17).
    K_fh:
      - [0, 0, 0, 0, 0, 0]
      - [0, 0.25, 0.1, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
      - [0, 0, 0, 0, 0, 0]
    eps_arm: 0.03
    settle_time: 0.1
  set_down_in_guide_corner_pinch_3:
    <<: *guide_corner_pinch
    description: in the corner, lower the part 5 mm onto the seat's bottom, pressed lightly into
      both walls, before the fingers open (released 4 mm up, it drops and turns)
    offset: [0, 0, 0.005, 0, 0, 0]
    # 1.5 mm into the wall slid along (y): the braked slide stops at the wall's first touch,
    # and pressed 0.5 mm a 179 g block turned 1.1° on release (docs/design_notes.md, session 17).
    r_d: [-0.005, -0.015, 0, 0, 0, 0]
    K_xa: [10, 10, 10, 8, 8, 8]
    K_fh: [0, 0, 0.2, 0, 0, 0]
    # Eq. (6) without the tilt term: a heavy part's weight tilts the pads (-0.24 rad, 180 g) and,
    # as it meets the floor, they swing to their limit; read as a growing push down, the arm
    # pressed on until the part was squeezed out of the corner (docs/design_notes.md).
    f_hnd_tilt: false
    eps_arm: 0.005
    settle_time: 0.02
    min_duration: 0.05
    timeout: 1.0
  open_pinch_3: &open_pinch
    # Slowly, to -43 deg: opening fast and wide flings the released board off the guide's walls,
    # too little opening drags it on the retreat (docs/design_notes.md).
    description: open the fingers gently, just clear of the part; the arm holds
    reference: current
    tool_point: palm
    q_d: [1.0472, -0.75, 1.0472, -0.75, 0, -0.75]
    qdot_max: 1.0
    K_xa: [10, 10, 10, 8, 8, 8]
    finish: hand
    min_duration: 0.05

  relax_grip_pinch_3:
    <<: *lift_pinch
    description: ease every finger's push-in to nothing, the arm holding, before the fingers open
    # Opened from the grip, fingers 1 and 2 (half of finger 3's push-in each) left the faces
    # first and finger 3 pushed the part 0.8 mm off the walls (docs/design_notes.md, session 24).
    # The palm held, not the pinch centre: that moves as the fingers ease, and the arm
    # following it pressed the pads back on (a 22000 part's push-in rose to 2.3 mm).
    tool_point: palm
    offset: [0, 0, 0, 0, 0, 0]
    K_xa: [10, 10, 10, 8, 8, 8]
    f_fng_ref: [0, 0, 0]
    # Per finger (eq. 4 as written), not by sides: by sides every finger eases at the squeeze's
    # one rate, and the side with the least push-in leaves first (session 24).
    grip_sides: []
    eps_arm: 0.01
    finish: arm
    # 0.05 s, and the release 0.12 s: eased, the pads leave the faces sooner (session 25: seed
    # 23000 46 → 48 of 50, cycle p95 4.02 → 3.96 s; at 0.08 and 0.2 s the cycle p95 was over 4 s).
    min_duration: 0.05
    timeout: 0.5
  release_pinch_3: &release_pinch
    <<: *open_pinch
    # The first 0.12 s of open_pinch_3, the pads off the part's faces whatever its width, the grip
    # eased before (relax_grip_pinch_3); the rest of the opening goes on in retreat_pinch_3's lift
    # (docs/design_notes.md).
    description: open the fingers gently for 0.12 s (the pads off the part's faces); the arm holds
    finish: arm
    min_duration: 0.12
  retreat_pinch_3: &retreat_pinch
    description: back 25 mm along the approach, clear of the part, still opening the fingers
    reference: current
    tool_point: palm
    offset: [0, 0, -0.025, 0, 0, 0]
    q_d: [1.0472, -0.75, 1.0472, -0.75, 0, -0.75]
    qdot_max: 1.0
    K_xa: [15, 15, 15, 10, 10, 10]
    eps_arm: 0.02
    # The arm's retreat ends the cycle; the fingers may still be opening (towards the next part).
    finish: arm

  # ------------------------------------------------------- two-finger pinch (1 and 2 face to face)
  view_part_pinch_2:
    description: the palm camera 100 mm above the part's taught feature, the hand turned as at
      the pick (1 and 2 facing each other, open; 3 stowed)
    reference: pick_view
    offset: [0, 0, -0.1, 0, 0, 90]
    tool_point: camera
    q_d: [-0.5236, -0.6, -0.5236, -0.6, 0, -2.0944]
    K_xa: [30, 30, 30, 10, 10, 10]
    eps_arm: 0.02
    v_max: 1.5
    d_max: 10.0
  approach_pick_by_view_pinch_2:
    description: the pinch centre 30 mm straight above the grasp point as the camera found it
    reference: pick_by_view
    view_offset: [0, 0, -0.1, 0, 0, 90]  # the view's (view_part_pinch_2)
    # Levelled, as the place (the view stays as given: levelled, it read tall hollow parts' yaw
    # worse, session 20): picked at the given tilt, the part hung at that tilt in the pads, met
    # the floor at one end and pivoted 0.5-1.3 mm as it went flat (docs/design_notes.md,
    # session 25). The grasp point placed on the levelled pose (level_given).
    level: true
    level_given: true
    # The closing axis is y_P: the tool frame turned 90 deg so that it lies along the grasp's x_G.
    offset: [0, 0, 0.03, 0, 0, 90]
    offset_frame: world
    tool_point: pinch_centre
    pinch_weights: [0.5, 0.5, 0]
    K_xa: [30, 30, 30, 10, 10, 10]
    eps_arm: 0.01
    v_max: 1.0
    d_max: 10.0
  descend_by_view_to_pinch_2:
    <<: *descend_pinch
    description: lower the open fingers to the grasp point as the camera found it
    reference: pick_by_view
    level: true
    level_given: true
    view_offset: [0, 0, -0.1, 0, 0, 90]
    offset: [0, 0, 0, 0, 0, 90]
    offset_frame: world
    pinch_weights: [0.5, 0.5, 0]
    K_xa: [30, 30, 30, 10, 10, 10]
    d_max: 5.0
  close_pinch_2:
    <<: *close_pinch
    f_fng_ref: [0.0015, 0.0015, 0]
    # 1 and 2 face each other (the balance between them is the part's).
    grip_sides: [[1], [2]]
    pinch_weights: [0.5, 0.5, 0]
    q_d: [-0.5236, 0.15, -0.5236, 0.15, 0, -2.0944]
    k_fd: [0, 0.5, 0, 0.5, 0, 0]
    k_ff: [0, -1500, 0, -1500, 0, 0]
  lift_pinch_2: &lift_pinch_2
    <<: *lift_pinch
    K_xa: [10, 10, 10, 8, 8, 8]
    f_fng_ref: [0.0015, 0.0015, 0]
    grip_sides: [[1], [2]]
    pinch_weights: [0.5, 0.5, 0]
    k_fd: [0, 0.5, 0, 0.5, 0, 0]
    k_ff: [0, -1500, 0, -1500, 0, 0]
  # Placed by the camera on the guide's mark (as the 1 cm part): pushed into the guide's corner,
  # a part held by two pads alone pivots between them, unsensed (docs/design_notes.md).
  approach_guide_mark_pinch_2:
    <<: *lift_pinch_2
    description: the palm camera 130 mm above the given guide mark, the hand turned as at the seat
    reference: mark
    mark_grasp_yaw: true
    # In the mark's frame (z up): turned over, -90° about its vertical (y_P along x_G, as at the
    # seat); 130 mm, not 80: the pinched part hangs far below the palm (docs/design_notes.md).
    offset: [0, 0, 0.13, 180, 0, -90]
    # Levelled (the given pose's roll and pitch dropped): the mark is seen beside the held part,
    # up to 63 mm off the optical axis, and a view tilted by the given 1.5° put it 0.3-0.5 mm off.
    level: true
    tool_point: camera
    K_xa: [15, 15, 15, 10, 10, 10]
    v_max: 1.2
    a_max: 10.0
    d_max: 8.0
    eps_arm: 0.05
    finish: arm
  align_to_guide_mark_pinch_2:
    <<: *lift_pinch_2
    description: visual feedback (eq. 5, i_VFB = 1) until the mark is centred in the image
    reference: current
    offset: [0, 0, 0, 0, 0, 0]
    i_VFB: 1
    tool_point: camera
    # Metres per pixel derived from approach_guide_mark_pinch_2's 130 mm (K_cam_from_view;
    # f ~156.4 px: 8.31e-4).
    K_cam_from_view: true
    K_cam: [0, 0, 0, 0, 0, 1.0]
    K_xa: [15, 15, 0, 0, 0, 8]
    eps_arm: 0.004
    eps_hnd: 0.3
    settle_time: 0.05
    min_duration: 0.05
    timeout: 2.0
    finish: arm
  approach_seat_by_mark_pinch_2:
    <<: *lift_pinch_2
    description: the pinch centre 15 mm straight above the seat as the camera found it
    reference: place_by_mark
    level: true  # the camera saw no tilt; the given one is no better than none
    level_given: true  # the grasp point on the levelled seat, as at the pick
    # Two facing pads cannot feel the floor: the seat's height is the camera's (its depth).
    height_from_camera: true
    mark_grasp_yaw: true
    mark_offset: [0, 0, 0.13, 180, 0, -90]
    offset_frame: world
    offset: [0, 0, 0.015, 0, 0, 90]
    K_xa: [15, 15, 15, 10, 10, 10]
    v_max: 0.8
    # Ramped and braked at the squeeze rule's design acceleration (controller/handling.py):
    # started at once (no ramp), a part held 5 mm over its centre of mass turned 8° about the
    # pads' line and slid 1.7 mm along them (docs/design_notes.md, session 17).
    a_max: 5.0
    d_max: 5.0
    eps_arm: 0.03
    finish: arm
  descend_to_seat_by_mark_pinch_2:
    <<: *lift_pinch_2
    # To the seat's height as the camera's depth saw it, not to a felt touch-down: two facing
    # pads do not sense a vertical load in eq. (6) (docs/design_notes.md).
    description: straight down to 2.6 mm into the seat as the camera found it (the pads slip)
    reference: place_by_mark
    level: true  # the camera saw no tilt; the given one is no better than none
    level_given: true
    height_from_camera: true
    mark_grasp_yaw: true
    mark_offset: [0, 0, 0.13, 180, 0, -90]
    offset_frame: world
    # 2.6 mm into the floor, the part's hold slipping down the pads: the press every later phase
    # was tuned with (before the camera's height, the view's tilt put the seat 3.1 mm low at the
    # Experiment-2 errors; docs/design_notes.md, session 25).
    offset: [0, 0, -0.0026, 0, 0, 90]
    # z converged faster than x-y (12 took 0.39 s to settle within ε_arm): seed 13000's cycle
    # p95 4.08 → 4.00 s, the same error (docs/design_notes.md, session 19).
    K_xa: [12, 12, 20, 8, 8, 8]
    k_fd: 0
    k_ff: 0
    v_max: 0.1
    eps_arm: 0.003
    settle_time: 0.02
    timeout: 2.0
    finish: arm
  unload_pinch_2:
    <<: *lift_pinch_2
    description: up 1 mm, still gripping, to let out the floor's press before the fingers open
    reference: current
    # The descent to the given height presses the part into the floor by the height's error
    # (1-1.5 mm at the Experiment-2 errors), the pads sliding down its faces; the pads' hold keeps
    # that press until it frees, and the floor then flung light parts 0.7-1.8 mm (session 20).
    # Raised 1 mm, the part hangs at its own weight and the opening lowers it onto the floor.
    offset: [0, 0, -0.001, 0, 0, 0]
    K_xa: [12, 12, 30, 8, 8, 8]
    v_max: 0.1
    eps_arm: 0.004
    settle_time: 0.02
    min_duration: 0.03
    timeout: 1.0
    finish: arm
  release_pinch_2:
    <<: *release_pinch
    description: open the fingers gently for 0.2 s (the pads off the part's faces); the arm holds
    # 0.2 s: no eased grip before it here (the unload lets the part hang at its own weight).
    min_duration: 0.2
    q_d: [-0.5236, -0.6, -0.5236, -0.6, 0, -2.0944]
  retreat_pinch_2:
    <<: *retreat_pinch
    q_d: [-0.5236, -0.6, -0.5236, -0.6, 0, -2.0944]
