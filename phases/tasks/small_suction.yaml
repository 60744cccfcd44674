# Small-pad suction (e.g. the 1 cm resin part, whose suction spot is off its centre of mass),
# placed by the camera on the guide mark (the paper's Table 2): the palm camera is centred on the
# fixture's mark by visual feedback, and the given place pose is corrected by what it found.
phases:
  - view_part_small_cup
  - align_to_part
  - approach_pick_by_view_small_cup
  - descend_to_part_small_cup
  - suck_small_cup
  - lift_small_cup
  - approach_guide_mark
  - align_to_guide_mark
  - approach_seat_by_mark
  - descend_to_seat_by_mark
  - release_suction
  - retreat
