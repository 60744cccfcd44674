# Three-finger pinch (fingers 1 and 2 parallel, opposing 3; e.g. the PCB), placed by guide
# contact, the grip regulated by eq. (4) throughout.
phases:
  - view_part_pinch_3
  - align_to_part
  - approach_pick_by_view_pinch_3
  - descend_by_view_to_pinch_3
  - close_pinch_3
  - lift_pinch_3
  - approach_place_pinch_3
  - descend_to_guide_bottom_pinch_3
  - rise_off_guide_bottom_pinch_3
  - slide_into_guide_corner_pinch_3
  - release_pinch_3
  - retreat_pinch_3
