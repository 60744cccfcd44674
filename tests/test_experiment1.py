"""Experiment 1 (issue 4): the three hard pinch parts with one task file, reduced to one trial each
but with the real physics (Abe et al. §4: one program pinches the heaviest part with an off-centre
centre of mass, the densest and heavy one, and a thin, uneven, heaviest one).

Each part is kitted once with the unchanged ``phases/tasks/pinch_3.yaml`` -- the task that kits the
Experiment-2 PCB -- and must be seated within 1 mm / 1 deg of its seat, within 4 s.

Not yet achieved (xfail, not strict, so that a fix shows up as XPASS): see the notes per part. The
common cause is the pinching pad: the large Ø20 cups' faces, whose lower rims and the fingertips
reach 9-12 mm below the cups' centres, so a pad bearing on a low part either digs into the belt
or, at the place, cannot pass over the guide's walls (6 mm) beside the face it grips; and bearing
with only the lower half of a face tilted by the flex, the grip of a heavy part is weak.
"""

from __future__ import annotations

import pytest

from drake_kitting.kitting.trial import TrialSpec, run_trial

PARTS = {
    # Closed on (0.4 s), then slips out in the lift's first 50 ms: the 3 N squeeze (finger 3's
    # f_fng_ref 1.5 mm) on the lower half of cups tilted 11 deg holds the 0.24 kg block against
    # gravity plus a few m/s^2 only. Measured: with f_fng_ref doubled in lift_pinch_3 (and so in
    # the transit), a_max 3 on the lift and 6 on approach_place_pinch_3 it kits (0.96 mm, 4.48 s),
    # but the PCB's cycle then takes 4.04 s (over 4 s), so the library keeps the PCB's values.
    "brass_block": "grip too weak for the arm's accelerations (0.24 kg, 3 N squeeze)",
    # Grasp at the base's mid-height (5 mm): the cups' rims and fingertips reach below the belt;
    # a grasp point high enough for the rims is outside the part (rejected by the part check).
    "steel_bracket": "pads cannot reach the 10 mm base above the belt / over the walls",
    # 4 mm end faces: no cup centre height lets a Ø20 cup bear on them and clear 6 mm walls.
    "thin_steel_plate": "pads cannot bear on the 4 mm end faces and clear the walls",
}


@pytest.mark.parametrize("part", sorted(PARTS))
def test_experiment_1_part_kits_with_the_unchanged_pinch_3_task(part, request):
    request.applymarker(pytest.mark.xfail(reason=PARTS[part], strict=False))
    record, _ = run_trial(TrialSpec(part=part))
    print(record)
    assert record.grasp_method == "pinch_3"
    assert record.success, record.failure_reason
    assert record.place_error_mm <= 1.0
    assert record.place_angle_error_deg <= 1.0
    assert record.cycle_time_s <= 4.0
