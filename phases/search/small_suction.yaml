# What `drake-kitting tune --task small_suction` may move (issue 16; schema: config/search.py).
# Ranges: from half to about twice the library's values; the library's values are the first point.
task: small_suction
parameters:
  - {name: view_speed, phases: [view_part_small_cup, approach_pick_by_view_small_cup], field: v_max, scale: true, low: 0.5, high: 1.5, log: true}
  - {name: align_eps_arm, phases: [align_to_part], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: lift_v_max, phases: [lift_small_cup], field: v_max, low: 0.15, high: 0.6}
  - {name: hold_acceleration, phases: [lift_small_cup, approach_guide_mark, approach_seat_by_mark], field: a_max, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: transfer_v_max, phases: [approach_guide_mark], field: v_max, low: 0.6, high: 2.0}
  - {name: mark_eps_arm, phases: [align_to_guide_mark], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: mark_settle_time, phases: [align_to_guide_mark], field: settle_time, low: 0.01, high: 0.1, log: true}
  - {name: descend_speed, phases: [descend_to_part_small_cup, descend_to_seat_by_mark], field: r_d, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: view_gain, phases: [view_part_small_cup, approach_pick_by_view_small_cup], field: K_xa, scale: true, low: 0.7, high: 2.5, log: true}
  - {name: align_settle_time, phases: [align_to_part], field: settle_time, low: 0.01, high: 0.08, log: true}
  - {name: transfer_gain, phases: [approach_guide_mark, approach_seat_by_mark], field: K_xa, scale: true, low: 0.7, high: 2.5, log: true}
  - {name: release_time, phases: [release_suction], field: min_duration, low: 0.04, high: 0.15, log: true}
  - {name: view_finger_speed, phases: [view_part_small_cup], field: qdot_max, low: 1.5, high: 6.0}
