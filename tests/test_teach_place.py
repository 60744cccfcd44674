"""The place teach (kitting/teach_place.py): a real, error-free kitting cycle of the 1 cm part."""

import math

from drake_kitting.config.part import load_part
from drake_kitting.kitting.scoring import POSITION_TOLERANCE_MM
from drake_kitting.kitting.teach_place import teach_place
from drake_kitting.kitting.trial import TrialSpec, run_trial


def test_taught_place_residual_is_current_and_touching_up_removes_it():
    """The part file's residual is what the teach measures now (a stale teach fails here), and
    the touched-up place lands the part closer to its seat than the teach's cycle did."""
    part = load_part("resin_part_1cm")
    (x, y), yaw = teach_place("resin_part_1cm")
    stored_x, stored_y = part.place_residual
    # 0.05 mm and 0.05°: a ninth and a third of the residual (0.43 mm, 0.16°); since the file's
    # teach, the cycle has moved it by 1.4 µm and 0.008°.
    assert math.hypot(x - stored_x, y - stored_y) < 5e-5  # 0.05 mm
    assert abs(yaw - part.place_residual_yaw_deg) < 0.05
    untouched_mm = 1000.0 * math.hypot(x, y)
    assert 0.1 < untouched_mm < POSITION_TOLERANCE_MM  # a real residual, not zero
    record, _ = run_trial(TrialSpec(part="resin_part_1cm"))
    assert record.success
    assert record.place_error_mm < 0.5 * untouched_mm
