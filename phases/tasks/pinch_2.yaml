# Two-finger pinch (fingers 1 and 2 face to face, 3 stowed), picked by the camera (as every
# grasp method's task: the camera corrects the given pick pose), placed by the camera on the guide
# mark (the given place pose corrected by the mark, as the small-suction task): held by two pads
# alone, a part pushed into the guide's corner pivots between them (library.yaml).
phases:
  - view_part_pinch_2
  - align_to_part
  - approach_pick_by_view_pinch_2
  - descend_by_view_to_pinch_2
  - close_pinch_2
  - lift_pinch_2
  - approach_guide_mark_pinch_2
  - align_to_guide_mark_pinch_2
  - approach_seat_by_mark_pinch_2
  - descend_to_seat_by_mark_pinch_2
  - unload_pinch_2
  - release_pinch_2
  - retreat_pinch_2
