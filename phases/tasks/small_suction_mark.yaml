# Small-pad suction with the camera: align over the fixture's guide mark (i_VFB = 1) before
# lowering onto the seat. A first version of the paper's "camera on a guide mark" place.
phases:
  - approach_pick_small_cup
  - descend_to_part_small_cup
  - suck_small_cup
  - lift_small_cup
  - approach_guide_mark
  - align_to_guide_mark
  - approach_place_small_cup
  - descend_to_guide_bottom_small_cup
  - slide_into_guide_corner_small_cup
  - release_suction
  - retreat
