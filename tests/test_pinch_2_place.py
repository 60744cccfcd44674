"""The 2-finger pinch's place (phases/tasks/pinch_2.yaml): the part is let go hanging at its own
weight, not pressed into the floor (docs/design_notes.md, session 20)."""

import numpy as np
import pytest
from pydrake.systems.framework import EventStatus

from drake_kitting.config.params import load_params
from drake_kitting.config.part import grasp_pose_in_part
from drake_kitting.config.phases import load_task
from drake_kitting.kitting import part_family
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.scoring import true_seat_pose
from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial
from drake_kitting.paths import task_file


def test_the_2_finger_task_unloads_the_part_before_the_release():
    """Between the descent and the release the hand rises (−z along the approach), still
    regulating the grip."""
    task = load_task(task_file("pinch_2"))
    names = task.phase_names
    phases = dict(task.phases)
    i = names.index("unload_pinch_2")
    assert names[i - 1] == "descend_to_seat_by_mark_pinch_2" and names[i + 1] == "release_pinch_2"
    unload = phases["unload_pinch_2"]
    assert unload.reference == "current" and unload.offset[2] < 0.0
    assert unload.f_fng_ref == phases["lift_pinch_2"].f_fng_ref


def _shift_in_release(tmp_path, overlay=None):
    """(the part's shift in the true seat's frame from the descent's end to the trial's end [m],
    success) for seed 17000's 011: a 5 g thin-walled channel pinched across its walls."""
    path = part_family.write_part(part_family.generate_part("pinch_2", 17000, 11), tmp_path)
    params = None
    if overlay:
        file = tmp_path / "overlay.yaml"
        file.write_text(overlay)
        params = load_params(file)
    spec = TrialSpec(
        part=str(path),
        pick_error=list(PICK_ERROR_2),
        place_error=list(PLACE_ERROR_2),
        seed=1700051011,
        params=params,
    )
    trial = build_trial(spec)
    names = trial.controller.task.phase_names
    X_WS = true_seat_pose(trial.scenario, trial.part)
    seen = {}

    def monitor(root):
        name = names[int(trial.controller.output("phase_id", root)[0])]
        if name in ("unload_pinch_2", "release_pinch_2") and "p" not in seen:
            seen["p"] = (X_WS.inverse() @ trial.station.part_pose(root)).translation()
        return EventStatus.DidNothing()

    trial.station.attach(trial.simulator, monitor)
    record, _ = run_trial(spec, trial=trial)
    end = (X_WS.inverse() @ trial.station.part_pose(trial.simulator.get_context())).translation()
    return float(np.linalg.norm((end - seen["p"])[:2])), record.success


@pytest.mark.slow
def test_a_light_part_is_not_flung_by_the_release(tmp_path):
    """Set down pressed (the given height 1-1.5 mm low), the pads' hold kept the floor's push
    until it freed and the part jumped 1.2 mm aside; raised 1 mm first, it stays put."""
    shift, success = _shift_in_release(tmp_path)
    assert success and shift < 0.4e-3
    pressed, _ = _shift_in_release(
        tmp_path, "phases:\n  unload_pinch_2: {offset: [0, 0, 0, 0, 0, 0]}\n"
    )
    assert pressed > 0.8e-3


@pytest.mark.slow
def test_the_2_finger_place_goes_to_the_seat_s_height_as_the_camera_s_depth_sees_it():
    """The given place 3 mm low (the Monte Carlo's bound) and rolled 1.5°: two facing pads cannot
    feel the floor, so the descent's height is the camera's (the fixture's plane in its depth
    image, ``height_from_camera``). The hand ends where it would over the true seat, within
    the arm's settling; with the given height it ended 6 mm off (the error and the view's
    tilt) and the peg was not seated (2.0 mm)."""
    error = list(PLACE_ERROR_2)
    error[2] = -3.0
    spec = TrialSpec(
        part="plastic_peg", pick_error=list(PICK_ERROR_2), place_error=error, seed=25001
    )
    trial = build_trial(spec)
    names = trial.controller.task.phase_names
    seen = {}

    def monitor(root):
        name = names[int(trial.controller.output("phase_id", root)[0])]
        if name == "unload_pinch_2" and "z" not in seen:
            seen["z"] = trial.controller.output("tool_pose", root).translation()[2]
        return EventStatus.DidNothing()

    trial.station.attach(trial.simulator, monitor)
    record, _ = run_trial(spec, trial=trial)
    phases = dict(trial.controller.task.phases)
    offset = phases["descend_to_seat_by_mark_pinch_2"].offset[2]
    # The target: the true seat (level) composed with the grasp point, then the offset's z.
    X_WS = true_seat_pose(trial.scenario, trial.part)
    expected = (X_WS @ grasp_pose_in_part(trial.part)).translation()[2] + offset
    assert abs(seen["z"] - expected) < 0.3e-3
    assert record.success, record.failure_reason
