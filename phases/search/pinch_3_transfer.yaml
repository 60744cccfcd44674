# What `drake-kitting tune --task phases/search/pinch_3_transfer.yaml` may move: the 3-finger
# transfer and the squeeze rule, where the Experiment-1 parts lose finger 1's grip (issue 13).
task: pinch_3
parameters:
  - {name: transfer_v_max, phases: [approach_place_pinch_3], field: v_max, low: 0.6, high: 2.0}
  - {name: transfer_a_max, phases: [approach_place_pinch_3], field: a_max, low: 3.0, high: 15.0, log: true}
  - {name: transfer_d_max, phases: [approach_place_pinch_3], field: d_max, low: 3.0, high: 15.0, log: true}
  - {name: lift_v_max, phases: [lift_pinch_3], field: v_max, low: 0.3, high: 1.2}
  - {name: squeeze_design_acceleration, rule: design_acceleration, low: 5.0, high: 12.0}
  - {name: place_speed, phases: [descend_to_guide_bottom_pinch_3, rise_clear_of_guide_walls_pinch_3, slide_to_guide_side_pinch_3, slide_along_guide_side_over_floor_pinch_3, set_down_in_guide_corner_pinch_3], field: v_max, scale: true, low: 0.5, high: 2.0, log: true}
