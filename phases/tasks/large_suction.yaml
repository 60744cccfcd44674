# Large-pad suction (e.g. the 10 cm resin case), placed by guide contact: lower until the part
# touches the seat, then push it into the guide's corner. Phases: phases/library.yaml.
phases:
  - approach_pick_large_cup
  - descend_to_part_large_cup
  - suck_large_cup
  - lift_large_cup
  - approach_place_large_cup
  - descend_to_guide_bottom_large_cup
  - slide_into_guide_corner_large_cup
  - release_suction
  - retreat
