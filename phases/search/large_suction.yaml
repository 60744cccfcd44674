# What `drake-kitting tune --task large_suction` may move (issue 16; schema: config/search.py).
# The seat_in_guide_corner phase and the risen_* ones enter the task by the risen-slide rule.
# The paper's own lever (§4.2): the place's speeds and goal tolerances. Ranges: from half to
# about twice the library's values; the library's values are the search's first point.
task: large_suction
parameters:
  - {name: view_speed, phases: [view_part_large_cup, approach_pick_by_view_large_cup], field: v_max, scale: true, low: 0.5, high: 1.5, log: true}
  - {name: align_eps_arm, phases: [align_to_part], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: lift_v_max, phases: [lift_large_cup], field: v_max, low: 0.3, high: 1.2}
  - {name: transfer_v_max, phases: [approach_place_large_cup], field: v_max, low: 0.6, high: 2.0}
  - {name: transfer_eps_arm, phases: [approach_place_large_cup], field: eps_arm, low: 0.005, high: 0.05, log: true}
  - {name: descend_speed, phases: [descend_to_part_large_cup, descend_to_guide_bottom_large_cup], field: r_d, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: slide_speed, phases: [push_to_guide_side_large_cup, slide_into_guide_corner_large_cup, seat_in_guide_corner_large_cup], field: r_d, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: slide_force_gain, phases: [push_to_guide_side_large_cup, slide_into_guide_corner_large_cup, seat_in_guide_corner_large_cup], field: K_fh, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: slide_eps_arm, phases: [push_to_guide_side_large_cup, slide_into_guide_corner_large_cup, seat_in_guide_corner_large_cup], field: eps_arm, low: 0.006, high: 0.03, log: true}
  - {name: slide_settle_time, phases: [push_to_guide_side_large_cup, slide_into_guide_corner_large_cup, seat_in_guide_corner_large_cup], field: settle_time, low: 0.01, high: 0.1, log: true}
  - {name: view_gain, phases: [view_part_large_cup, approach_pick_by_view_large_cup], field: K_xa, scale: true, low: 0.7, high: 2.5, log: true}
  - {name: view_d_max, phases: [view_part_large_cup, approach_pick_by_view_large_cup], field: d_max, low: 0.0, high: 15.0}
  - {name: align_settle_time, phases: [align_to_part], field: settle_time, low: 0.01, high: 0.08, log: true}
  - {name: transfer_gain, phases: [approach_place_large_cup], field: K_xa, scale: true, low: 0.7, high: 2.5, log: true}
  - {name: transfer_d_max, phases: [approach_place_large_cup], field: d_max, low: 0.0, high: 15.0}
  - {name: release_time, phases: [release_suction], field: min_duration, low: 0.04, high: 0.15, log: true}
  - {name: view_finger_speed, phases: [view_part_large_cup], field: qdot_max, low: 1.5, high: 6.0}
  # The risen-slide rule's phases (controller/handling.py), where it inserts them.
  - {name: risen_z_gain, phases: [rise_off_guide_bottom_large_cup, set_down_in_guide_corner_large_cup], field: K_xa, index: 2, low: 15.0, high: 80.0, log: true}
  - {name: seat_min_duration, phases: [seat_in_guide_corner_large_cup], field: min_duration, low: 0.03, high: 0.2, log: true}
