# Large-pad suction without the camera (a cell with no palm camera, and the benchmark's
# camera-off cycle): picked at the given pick pose as it is (the large cup's compliance takes up
# part of its error; the part is then held off-centre by the rest), placed by guide contact.
phases:
  - approach_pick_large_cup
  - descend_to_given_part_large_cup
  - suck_large_cup
  - lift_large_cup
  - approach_place_large_cup
  - descend_to_guide_bottom_large_cup
  - push_to_guide_side_large_cup
  - slide_into_guide_corner_large_cup
  - release_suction
  - retreat
