# What `drake-kitting tune --task pinch_3_wall_by_wall` may move (the PCB's task; issue 16;
# schema: config/search.py). Ranges: from half to about twice the library's values.
task: pinch_3_wall_by_wall
parameters:
  - {name: view_speed, phases: [view_part_pinch_3, approach_pick_by_view_pinch_3], field: v_max, scale: true, low: 0.5, high: 1.5, log: true}
  - {name: align_eps_arm, phases: [align_to_part], field: eps_arm, low: 0.002, high: 0.012, log: true}
  - {name: lift_v_max, phases: [lift_pinch_3], field: v_max, low: 0.3, high: 1.2}
  - {name: transfer_v_max, phases: [approach_place_pinch_3], field: v_max, low: 0.6, high: 2.0}
  - {name: transfer_d_max, phases: [approach_place_pinch_3], field: d_max, low: 3.0, high: 15.0, log: true}
  - {name: slide_speed, phases: [slide_to_guide_side_pinch_3, slide_along_guide_side_pinch_3], field: r_d, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: slide_force_gain, phases: [slide_to_guide_side_pinch_3, slide_along_guide_side_pinch_3], field: K_fh, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: slide_settle_time, phases: [slide_along_guide_side_pinch_3], field: settle_time, low: 0.01, high: 0.1, log: true}
  - {name: view_gain, phases: [view_part_pinch_3, approach_pick_by_view_pinch_3], field: K_xa, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: align_settle_time, phases: [align_to_part], field: settle_time, low: 0.01, high: 0.08, log: true}
  - {name: transfer_gain, phases: [approach_place_pinch_3], field: K_xa, scale: true, low: 0.5, high: 2.0, log: true}
  - {name: release_time, phases: [release_pinch_3], field: min_duration, low: 0.08, high: 0.3, log: true}
  - {name: squeeze_design_acceleration, rule: design_acceleration, low: 5.0, high: 12.0}
  - {name: view_finger_speed, phases: [view_part_pinch_3], field: qdot_max, low: 1.5, high: 6.0}
