# Two-finger pinch (fingers 1 and 2 face to face, 3 stowed), placed by the camera on the guide
# mark (the given place pose corrected by the mark, as the small-suction task): held by two pads
# alone, a part pushed into the guide's corner pivots between them (library.yaml).
phases:
  - approach_pick_pinch_2
  - descend_to_pinch_2
  - close_pinch_2
  - lift_pinch_2
  - approach_guide_mark_pinch_2
  - align_to_guide_mark_pinch_2
  - approach_seat_by_mark_pinch_2
  - descend_to_seat_by_mark_pinch_2
  - release_pinch_2
  - retreat_pinch_2
