"""Experiment 1 (issue 4): the three hard pinch parts with one task file, reduced to one trial each
but with the real physics (Abe et al. §4.1: one program grasps the heaviest part with an
off-centre centre of mass, the densest and heavy one, and the heaviest of the thin, uneven ones;
we kit them, which is more than the paper's grasp).

Each part is kitted once with the unchanged ``phases/tasks/pinch_3.yaml`` (placed one wall at a
time, the wall across the pinch axis first) and must be seated within 1 mm / 1 deg of its seat.
The parts differ only by their part files (their mass and friction set the squeeze, their grasp
yaw turns the place, ``controller/handling.py``). The cycle
time is reported, not asserted: the paper's Experiment 1 sets no time (its 4 s target is that of
Experiment 2, which the PCB's test holds).
"""

from __future__ import annotations

import pytest

from drake_kitting.config.part import load_part
from drake_kitting.kitting.experiments import EXPERIMENT_1_PARTS
from drake_kitting.kitting.trial import TrialSpec, run_trial


@pytest.mark.parametrize("part", EXPERIMENT_1_PARTS)
@pytest.mark.slow
def test_experiment_1_part_kits_with_the_unchanged_pinch_3_task(part):
    spec = load_part(part)
    assert spec.grasp_method == "pinch_3"
    record, trial = run_trial(TrialSpec(part=part))
    print(record.cycle_time_s, record.place_error_mm, record.place_angle_error_deg)
    assert trial.controller.task.file.endswith("pinch_3.yaml")
    assert record.grasp_method == "pinch_3"
    assert record.success, record.failure_reason
    assert record.place_error_mm <= 1.0
    assert record.place_angle_error_deg <= 1.0
    # Held through the whole cycle: every phase ran, none failed.
    assert [p["name"] for p in record.phases] == trial.controller.task.phase_names
