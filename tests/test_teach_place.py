"""The place teach (kitting/teach_place.py): a real, error-free kitting cycle of the 1 cm part."""

import math

import pytest

from drake_kitting.config.part import load_part
from drake_kitting.kitting.scoring import POSITION_TOLERANCE_MM
from drake_kitting.kitting.teach_place import teach_place
from drake_kitting.kitting.trial import TrialSpec, run_trial
from drake_kitting.paths import ROOT


@pytest.mark.slow
def test_a_taught_place_residual_touches_the_place_up(tmp_path):
    """The teach measures a real residual of the untaught 1 cm part, and a part file carrying
    it (the optional user override) lands closer to its seat than the teach's cycle did."""
    assert load_part("resin_part_1cm").place_residual == [0.0, 0.0]  # no shipped part is taught
    (x, y), yaw = teach_place("resin_part_1cm")
    untouched_mm = 1000.0 * math.hypot(x, y)
    assert 0.1 < untouched_mm < POSITION_TOLERANCE_MM  # a real residual, not zero
    taught = tmp_path / "resin_part_1cm.yaml"  # a part file is named after its part
    source = (ROOT / "models" / "parts" / "resin_part_1cm.yaml").read_text()
    taught.write_text(
        source + f"place_residual: [{x:.6f}, {y:.6f}]\nplace_residual_yaw_deg: {yaw:.3f}\n"
    )
    assert load_part(str(taught)).place_residual == [round(x, 6), round(y, 6)]
    record, _ = run_trial(TrialSpec(part=str(taught)))
    assert record.success
    assert record.place_error_mm < 0.5 * untouched_mm
