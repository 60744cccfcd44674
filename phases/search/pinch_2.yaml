# What `drake-kitting tune --task pinch_2` may move (issue 16; schema: config/search.py).
# Ranges: from half to about twice the library's values; the library's values are the first point.
task: pinch_2
parameters:
  - {name: view_speed, phases: [view_part_pinch_2, approach_pick_by_view_pinch_2], field: v_max, scale: true, low: 0.5, high: 1.5, log: true}
  - {name: align_eps_arm, phases: [align_to_part], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: lift_v_max, phases: [lift_pinch_2], field: v_max, low: 0.3, high: 1.2}
  - {name: transfer_v_max, phases: [approach_guide_mark_pinch_2], field: v_max, low: 0.6, high: 2.0}
  - {name: transfer_d_max, phases: [approach_guide_mark_pinch_2], field: d_max, low: 3.0, high: 15.0, log: true}
  - {name: mark_eps_arm, phases: [align_to_guide_mark_pinch_2], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: mark_settle_time, phases: [align_to_guide_mark_pinch_2], field: settle_time, low: 0.01, high: 0.1, log: true}
  - {name: seat_v_max, phases: [descend_to_seat_by_mark_pinch_2], field: v_max, low: 0.05, high: 0.2, log: true}
  - {name: view_gain, phases: [view_part_pinch_2, approach_pick_by_view_pinch_2], field: K_xa, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: align_settle_time, phases: [align_to_part], field: settle_time, low: 0.01, high: 0.08, log: true}
  - {name: release_time, phases: [release_pinch_2], field: min_duration, low: 0.08, high: 0.3, log: true}
  - {name: squeeze_design_acceleration, rule: design_acceleration, low: 5.0, high: 12.0}
  - {name: view_finger_speed, phases: [view_part_pinch_2], field: qdot_max, low: 1.5, high: 6.0}
