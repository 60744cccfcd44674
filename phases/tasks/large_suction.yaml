# Large-pad suction (e.g. the 10 cm resin case), picked by the camera (the paper's §4: every
# Experiment-2 part was), placed by guide contact: lower until the part
# touches the seat, then push it into the guide's corner. Phases: phases/library.yaml.
phases:
  - view_part_large_cup
  - align_to_part
  - approach_pick_by_view_large_cup
  - descend_to_part_large_cup
  - suck_large_cup
  - lift_large_cup
  - approach_place_large_cup
  - descend_to_guide_bottom_large_cup
  - push_to_guide_side_large_cup
  - slide_into_guide_corner_large_cup
  - release_suction
  - retreat
