# Two-finger pinch (fingers 1 and 2 face to face, 3 stowed), placed by guide contact.
phases:
  - approach_pick_pinch_2
  - descend_to_pinch_2
  - close_pinch_2
  - lift_pinch_2
  - approach_place_pinch_2
  - descend_to_guide_bottom_pinch_2
  - rise_off_guide_bottom_pinch_2
  - slide_into_guide_corner_pinch_2
  - release_pinch_2
  - retreat_pinch_2
