# Three-finger pinch placed by guide contact one wall at a time (pinch_3_wall_by_wall.yaml), for
# a part whose pads meet its faces nearly upright (a narrow pinch: the fingers' flex at contact
# shallower than the PCB's): their push-in reads the touch-down only by its small vertical share,
# so the descent also ends at the arm's slowdown (controller/handling.py: the place rule).
phases:
  - view_part_pinch_3
  - align_to_part
  - approach_pick_by_view_pinch_3
  - descend_by_view_to_pinch_3
  - close_pinch_3
  - lift_pinch_3
  - approach_place_pinch_3
  - descend_to_guide_bottom_by_slowdown_pinch_3
  - rise_off_guide_bottom_pinch_3
  - slide_to_guide_side_pinch_3
  - slide_along_guide_side_pinch_3
  - release_pinch_3
  - retreat_pinch_3
