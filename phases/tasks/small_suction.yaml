# Small-pad suction (e.g. the 1 cm resin part), placed by guide contact.
# (small_suction_mark.yaml is the camera variant: visual feedback on the fixture's guide mark.)
phases:
  - approach_pick_small_cup
  - descend_to_part_small_cup
  - suck_small_cup
  - lift_small_cup
  - approach_place_small_cup
  - descend_to_guide_bottom_small_cup
  - slide_into_guide_corner_small_cup
  - release_suction
  - retreat
