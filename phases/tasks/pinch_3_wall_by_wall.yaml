# Three-finger pinch (fingers 1 and 2 parallel, opposing 3), placed by guide contact one wall
# at a time (the side wall across which the fingers pinch, then along it into the corner): a
# light part whose given place pose may be 10 mm off (the PCB; library.yaml, the slides). Where
# the pads meet the faces nearly upright (a narrow pinch), the upright-descent rule swaps the
# descent for descend_to_guide_bottom_by_slowdown_pinch_3 (controller/handling.py).
phases:
  - view_part_pinch_3
  - align_to_part
  - approach_pick_by_view_pinch_3
  - descend_by_view_to_pinch_3
  - close_pinch_3
  - lift_pinch_3
  - approach_place_pinch_3
  - descend_to_guide_bottom_by_push_pinch_3
  - rise_off_guide_bottom_pinch_3
  - slide_to_guide_side_pinch_3
  - slide_along_guide_side_pinch_3
  - relax_grip_pinch_3
  - release_pinch_3
  - retreat_pinch_3
