# Three-finger pinch (fingers 1 and 2 parallel, opposing 3), placed by guide contact one wall at
# a time, the wall across the pinch axis first (the pads read it by their push-in), then along
# it into the corner, 4 mm over the seat's bottom, then set down; the grip regulated by eq. (4)
# throughout. The place phases are written for a pinch across the seat's x and turned for a part
# pinched across y (controller/handling.py). Phases: phases/library.yaml.
phases:
  - view_part_pinch_3
  - align_to_part
  - approach_pick_by_view_pinch_3
  - descend_by_view_to_pinch_3
  - close_pinch_3
  - lift_pinch_3
  - approach_place_pinch_3
  - descend_to_guide_bottom_pinch_3
  - rise_clear_of_guide_walls_pinch_3
  - slide_to_guide_side_pinch_3
  - slide_along_guide_side_over_floor_pinch_3
  - set_down_in_guide_corner_pinch_3
  - relax_grip_pinch_3
  - release_pinch_3
  - retreat_pinch_3
