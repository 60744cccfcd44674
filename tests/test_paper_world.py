"""The paper's world (§4.2, scenarios/paper_tilted.yaml): the guide and the conveyor truly tilted
by 1.5°, the given poses flat."""

import math

import numpy as np
import pytest

from drake_kitting import paths
from drake_kitting.config.scenario import load_scenario, pose6
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.scoring import true_seat_pose
from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial

PAPER = paths.SCENARIOS_DIR / "paper_tilted.yaml"


def _tilt_deg(X) -> float:
    return math.degrees(math.acos(min(1.0, float(X.rotation().matrix()[2, 2]))))


def test_the_world_is_tilted_and_believed_flat():
    s = load_scenario(PAPER)
    assert _tilt_deg(pose6(s.fixture_pose)) == pytest.approx(1.5)
    assert _tilt_deg(pose6(s.pick_surface_pose)) == pytest.approx(1.5)
    b = s.believed()
    assert _tilt_deg(pose6(b.fixture_pose)) == 0.0 and _tilt_deg(pose6(b.pick_surface_pose)) == 0.0
    assert b.given_fixture_pose is None
    default = load_scenario(None)
    assert default.believed().fixture_pose == default.fixture_pose


def test_the_given_poses_are_flat_and_the_true_seat_tilted():
    s = load_scenario(PAPER)
    trial = build_trial(TrialSpec(part="resin_case_10cm", scenario=s, camera=False))
    assert _tilt_deg(trial.given_place) == pytest.approx(0.0, abs=1e-9)
    assert _tilt_deg(trial.given_pick) == pytest.approx(0.0, abs=1e-9)
    X_WS = true_seat_pose(trial.scenario, trial.part)
    assert _tilt_deg(X_WS) == pytest.approx(1.5)
    # The same seat, flat: the given place is the believed seat (no error asked for).
    assert np.allclose(trial.given_place.translation()[0:2], X_WS.translation()[0:2], atol=2e-3)


@pytest.mark.slow
def test_the_case_kits_in_the_paper_world_at_the_experiment_2_position_errors():
    """Experiment 2's ±10 mm on the flat beliefs, the 1.5° tilt the world's: the fingertip's
    compliance turns the case flat on the tilted guide (the paper's §4.2)."""
    s = load_scenario(PAPER)
    pick, place = [*PICK_ERROR_2[0:3], 0, 0, 0], [*PLACE_ERROR_2[0:3], 0, 0, 0]
    spec = TrialSpec(part="resin_case_10cm", scenario=s, pick_error=pick, place_error=place)
    record, _ = run_trial(spec)
    print(record.place_error_mm, record.place_angle_error_deg, record.cycle_time_s)
    assert record.success, record.failure_reason
    assert record.place_error_mm <= 1.0 and record.place_angle_error_deg <= 1.0
