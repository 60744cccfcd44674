"""Injected faults (issue 5): each is detected by the controller, named with its phase, within a
bounded time after its trigger, and never reported as a success.

The end-to-end trials use the cheapest parts and tasks and stop at the detection (``run_trial``
ends at the first failure, then lets the part settle for 0.3 s). Bounds, from the phases'
parameters (``phases/library.yaml``) and the detections (``controller/goal_judgement.py``):

* part lost: the hold check starts ``min_duration`` (30 ms) into a phase; the cup vents below
  30 kPa in tau_vent ln 2 ≈ 10 ms: detected within 0.1 s of the trigger (measured 0.030 s);
* no seal, no camera feature, stuck finger, blocked seat, missing part: by the end (at the
  latest the timeout) of the first phase that needs what the fault took away, after the trigger.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageRgba8U
from test_controller_goal_judgement import Rig as GoalRig

from drake_kitting.cli import main
from drake_kitting.config.faults import FaultSpec, parse_fault_option
from drake_kitting.config.phases import Phase, load_task
from drake_kitting.config.scenario import load_scenario
from drake_kitting.controller.goal_judgement import describe_failure
from drake_kitting.controller.parameters import (
    FAILED,
    REASON_ABOVE_TARGET,
    REASON_BELOW_TARGET,
    REASON_FINGER_STUCK,
    REASON_NO_GRIP,
    REASON_NO_SEAL,
)
from drake_kitting.errors import InputError
from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial, task_path
from drake_kitting.paths import SCENARIOS_DIR
from drake_kitting.station.faults import FaultInjector

DT = 0.001


# ----------------------------------------------------------------------------- fault specs


def test_fault_option_parses_kinds_triggers_and_lists():
    f = parse_fault_option("vacuum_loss:on_phase=lift_large_cup,cups=finger_3_cup_large")
    assert (f.kind, f.on_phase, f.at, f.cups) == (
        "vacuum_loss",
        "lift_large_cup",
        None,
        ["finger_3_cup_large"],
    )
    f = parse_fault_option("stuck_finger:finger=2,at=0.8")
    assert (f.kind, f.finger, f.at) == ("stuck_finger", 2, 0.8)
    f = parse_fault_option("part_missing:offset=0+0.1+0")
    assert f.offset == [0.0, 0.1, 0.0]
    assert parse_fault_option("camera_blackout").describe() == "camera_blackout()"


@pytest.mark.parametrize(
    "spec, needle",
    [
        ("vacum_loss", "--fault[0].kind"),
        ("stuck_finger:finger=4", "--fault[0].finger"),
        ("stuck_finger", "--fault[0].finger"),
        ("vacuum_loss:finger=1", "--fault[0].finger"),
        ("vacuum_loss:cups=finger_9_cup", "--fault[0].cups"),
        ("vacuum_loss:at=soon", "--fault[0].at"),
        ("vacuum_loss:at=-1", "--fault[0].at"),
        ("vacuum_loss:at=1,on_phase=retreat", "--fault[0].on_phase"),
        ("vacuum_loss:on_phase=no_such_phase", "--fault[0].on_phase"),
        ("part_missing:on_phase=retreat", "--fault[0].on_phase"),
        ("blocked_guide:part=no_such_part", "--fault[0].part"),
        ("vacuum_loss:when=1", "--fault[0]"),
    ],
)
def test_bad_fault_option_exits_2_with_one_line_naming_the_field(spec, needle, capsys):
    assert main(["run", "--fault", spec]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "<command line>" in err[0] and needle in err[0], err


def _scenario_file(tmp_path, faults) -> str:
    data = yaml.safe_load((SCENARIOS_DIR / "default.yaml").read_text())
    data["faults"] = faults
    path = tmp_path / "faulty.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_scenario_faults_load_typed_and_bad_ones_name_file_and_field(tmp_path, capsys):
    path = _scenario_file(tmp_path, [{"kind": "stuck_finger", "finger": 2, "at": 0.5}])
    (f,) = load_scenario(path).faults
    assert f == FaultSpec(kind="stuck_finger", finger=2, at=0.5)
    for faults, field in (
        ([{"kind": "stuck_finger", "finger": 7}], "faults[0].finger"),
        ([{"kind": "vacuum_loss", "on_phase": "nope"}], "faults[0].on_phase"),
        ([{"kind": "vacuum_loss", "at": "x"}], "faults[0].at"),
        ([{"kind": "vacuum_loss", "colour": 1}], "faults[0].colour"),
    ):
        path = _scenario_file(tmp_path, faults)
        assert main(["run", "--scenario", path]) == 2
        (line,) = capsys.readouterr().err.strip().splitlines()
        assert path in line and field in line, line
    with pytest.raises(InputError, match=r"faults\[0\]\.kind"):
        load_scenario(_scenario_file(tmp_path, [{"kind": "meteor"}]))


# ----------------------------------------------------------- detections (goal judgement alone)


class Rig(GoalRig):
    """The goal judgement's own test rig (extractor + goal judgement on a fixed abstract data
    bus), starting at rest."""

    def __init__(self, phases):
        super().__init__(phases)
        self.set(v_arm=0.0, qdot=0.0)

    @property
    def status(self):
        g = self.goal
        return tuple(
            int(v) for v in g.GetOutputPort("status").Eval(g.GetMyContextFromRoot(self.context))
        )

    def describe(self):
        params = self.extractor.parameters(0)
        return describe_failure(self.status[1], params)


def _phase(**kw):
    base = dict(eps_arm=0.01, eps_hnd=0.05, min_duration=0.02, timeout=0.3)
    base.update(kw)
    return Phase(**base)


DESCENT = dict(r_d=[0, 0, -0.1, 0, 0, 0], K_fh=[0, 0, 0.1, 0, 0, 0], K_xa=[10, 10, 0, 8, 8, 8])


@pytest.mark.parametrize(
    "dz, reference, expected, text",
    [
        (0.0015, "pick", None, None),
        (0.025, "pick", REASON_BELOW_TARGET, "no part at the pick pose"),
        (-0.018, "place", REASON_ABOVE_TARGET, "seat blocked"),
    ],
)
def test_a_guarded_descent_ending_off_its_target_height_is_named(dz, reference, expected, text):
    rig = Rig([("descend", _phase(reference=reference, **DESCENT)), ("next", _phase())])
    rig.data.pose_error[2] = dz  # target minus tool point
    rig.set()
    rig.sim.AdvanceTo(0.05)
    if expected is None:
        assert rig.status[0] != FAILED  # on to the next phase (and done)
        return
    assert rig.status == (FAILED, expected)
    assert rig.describe().startswith(text) and "phase descend" in rig.describe()


def test_a_finger_short_of_its_target_is_stuck_and_a_gripless_finger_is_named():
    q_d = [0, -2.0944, 0, -2.0944, 0, -1.5708]
    rig = Rig([("approach", _phase(q_d=q_d)), ("next", _phase())])
    rig.data.q_act[:] = q_d
    rig.data.q_act[3] = 0.0  # finger 2's flex where it was
    rig.set()
    rig.sim.AdvanceTo(0.05)
    assert rig.status == (FAILED, REASON_FINGER_STUCK + 1)
    assert rig.describe() == "finger 2 stuck in phase approach"

    close = _phase(k_ff=[0, -3000, 0, -3000, 0, -3000], f_fng_ref=[0.00075, 0.00075, 0.0015])
    rig = Rig([("close", close), ("next", _phase())])
    rig.data.f_fng[:] = [0.0008, 0.0008, 0.0001]  # finger 3 closed on nothing
    rig.set()
    rig.sim.AdvanceTo(0.05)
    assert rig.status == (FAILED, REASON_NO_GRIP + 2)
    assert rig.describe() == "finger 3 has no grip in phase close"


def test_a_suck_phase_timing_out_unsealed_says_no_seal():
    suck = _phase(suction=["finger_3_cup_large"], require_vacuum=["finger_3_cup_large"])
    rig = Rig([("suck", suck), ("next", _phase())])
    rig.sim.AdvanceTo(0.35)
    assert rig.status == (FAILED, REASON_NO_SEAL)
    assert rig.describe() == "no seal in phase suck"


# ------------------------------------------------------------------ the injector alone


def test_injector_triggers_at_a_time_or_on_a_phase_and_changes_only_its_signals():
    faults = [
        FaultSpec(kind="vacuum_loss", on_phase="b", cups=["finger_3_cup_large"]),
        FaultSpec(kind="stuck_finger", finger=2, at=0.01),
        FaultSpec(kind="no_feature", at=0.02),
        FaultSpec(kind="camera_blackout", on_phase="b"),
    ]
    inj = FaultInjector(faults, ["a", "b"], DT, camera_image_size=(8, 6), camera_features=True)
    sim = Simulator(inj)
    ctx = sim.get_mutable_context()
    image = ImageRgba8U(8, 6)
    image.mutable_data[:] = 200
    fix = {
        "phase_id": [0.0],
        "suction_command_in": np.ones(6),
        "finger_position_command_in": np.full(6, 0.5),
        "finger_position": np.arange(6) * 0.1,
        "camera_features_in": [1.0, 2.0, 3.0, 0.1, 1.0],
    }
    for name, value in fix.items():
        inj.GetInputPort(name).FixValue(ctx, value)
    inj.GetInputPort("camera_image_in").FixValue(ctx, image)

    def out(name):
        return inj.GetOutputPort(name).Eval(ctx)

    sim.Initialize()
    sim.AdvanceTo(0.005)
    assert out("suction_command").tolist() == [1.0] * 6
    assert out("finger_position_command").tolist() == [0.5] * 6
    assert out("camera_features")[0] == 1.0 and out("camera_image").data[0, 0, 0] == 200
    sim.AdvanceTo(0.0305)
    assert np.allclose(out("finger_position_command"), [0.5, 0.5, 0.2, 0.3, 0.5, 0.5])
    assert out("camera_features").tolist() == [0.0] * 5
    assert out("suction_command").tolist() == [1.0] * 6  # phase a: not yet
    inj.GetInputPort("phase_id").FixValue(ctx, [1.0])
    sim.AdvanceTo(0.0405)
    assert out("suction_command").tolist() == [1, 1, 1, 1, 0, 1]
    assert out("camera_image").data[:, :, 0:3].max() == 0
    times = inj.trigger_times(ctx)
    assert times[0] == pytest.approx(0.031, abs=1.1 * DT) and times[1] == pytest.approx(0.01)


def test_without_faults_the_trial_has_no_injector():
    trial = build_trial(TrialSpec(camera=False))
    assert trial.injector is None
    assert not trial.diagram.HasSubsystemNamed("fault_injector")


# ------------------------------------------------------------- end to end, one per fault


def _run(part, *faults, scenario=None):
    spec = TrialSpec(part=part, faults=[parse_fault_option(f) for f in faults], scenario=scenario)
    record, _ = run_trial(spec)
    print(record.failure_reason, record.failure_time_s, record.faults)
    return record


def _failed(record, text, phase):
    """Not a success; the named detection, in the named phase."""
    assert not record.success
    assert record.failure_reason is not None and record.failure_reason.startswith(text), (
        record.failure_reason
    )
    assert record.failure_phase == phase and phase in record.failure_reason
    assert record.failure_time_s is not None


def _phase_start(record, name) -> float:
    return next(p["t_start"] for p in record.phases if p["name"] == name)


def _latency(record) -> float:
    return record.failure_time_s - record.faults[0]["triggered_at_s"]


def test_vacuum_loss_while_lifting_is_a_part_lost_in_that_phase():
    record = _run("resin_case_10cm", "vacuum_loss:on_phase=lift_large_cup")
    _failed(record, "part lost in phase lift_large_cup", "lift_large_cup")
    assert record.faults[0]["triggered_at_s"] == _phase_start(record, "lift_large_cup")
    assert 0.0 < _latency(record) <= 0.1


def test_vacuum_loss_before_the_pick_is_no_seal_in_the_suck_phase():
    record = _run("resin_case_10cm", "vacuum_loss:at=0.5,cups=finger_3_cup_large")
    _failed(record, "no seal in phase suck_large_cup", "suck_large_cup")
    # The suck phase's timeout (0.6 s) after it began, one tick of slack.
    assert record.failure_time_s <= _phase_start(record, "suck_large_cup") + 0.6 + 2 * DT


@pytest.mark.slow
def test_camera_blackout_in_a_vision_phase_is_no_camera_feature_there():
    record = _run("resin_part_1cm", "camera_blackout:on_phase=align_to_part")
    _failed(record, "no camera feature in phase align_to_part", "align_to_part")
    assert 0.0 < _latency(record) <= 2.0 + 2 * DT  # the vision phase's timeout


@pytest.mark.slow
def test_no_feature_before_a_vision_phase_fails_that_phase():
    record = _run("resin_part_1cm", "no_feature:at=0.3")
    phase = "align_to_part"
    _failed(record, f"no camera feature in phase {phase}", phase)
    assert record.failure_time_s <= _phase_start(record, phase) + 2.0 + 2 * DT


def test_part_missing_from_the_scenario_is_seen_by_the_pick_camera(tmp_path):
    """The task looks at the part before it descends: a missing part is no camera feature in
    the pick's vision phase (a task without the view meets it as "no part at the pick pose",
    the force-guarded descent going 8 mm below it: test_a_guarded_descent_ending_off_its_...)."""
    scenario = load_scenario(_scenario_file(tmp_path, [{"kind": "part_missing"}]))
    record = _run("resin_case_10cm", scenario=scenario)
    _failed(record, "no camera feature in phase align_to_part", "align_to_part")
    assert "looking for the part" in record.failure_reason
    assert record.faults == [{"kind": "part_missing", "triggered_at_s": 0.0}]
    # The vision phase's timeout (2 s).
    assert record.failure_time_s <= _phase_start(record, "align_to_part") + 2.0 + 2 * DT


@pytest.mark.slow
def test_blocked_guide_is_a_blocked_seat_in_the_descent_onto_it():
    record = _run("resin_case_10cm", "blocked_guide")
    _failed(record, "seat blocked", "descend_to_guide_bottom_large_cup")
    start = _phase_start(record, "descend_to_guide_bottom_large_cup")
    assert record.failure_time_s <= start + 2.0


def test_stuck_finger_from_the_cli_is_named_in_the_first_phase_and_exits_1(tmp_path, capsys):
    out = tmp_path / "trial.json"
    code = main(["run", "--fault", "stuck_finger:finger=1", "--json", str(out)])
    assert code == 1, capsys.readouterr().out
    (rec,) = json.loads(out.read_text())
    assert rec["success"] is False
    assert rec["failure_reason"] == "finger 1 stuck in phase view_part_large_cup"
    assert rec["faults"] == [{"kind": "stuck_finger", "finger": 1, "triggered_at_s": 0.0}]
    assert rec["failure_time_s"] <= 3.0  # the approach's timeout


@pytest.mark.slow
def test_stuck_finger_while_pinching_is_found_when_it_must_open():
    """Held open from the close's entry: the grip by sides (``grip_sides``) leaves the balance
    between the sides to the part, so fingers 2 and 3 push the board onto the stuck finger 1
    and the grip holds; the finger is found stuck when it must open, at the release."""
    record = _run("pcb", "stuck_finger:finger=1,on_phase=close_pinch_3")
    print(record.failure_reason, _latency(record))
    _failed(record, "finger 1 stuck in phase release_pinch_3", "release_pinch_3")
    # Found within the release's timeout once the release begins. (The cycle to it is slow and
    # varies: held by two fingers the board's slide along the side wall took 0.5 s, and 1.7 s
    # since session 16's pick view, its alignment a few milliseconds shorter.)
    (release,) = [p for p in record.phases if p["name"] == "release_pinch_3"]
    timeout = dict(load_task(task_path("pinch_3_wall_by_wall")).phases)["release_pinch_3"].timeout
    assert _latency(record) > 0.0
    assert 0.0 < record.failure_time_s - release["t_start"] <= timeout


@pytest.mark.slow
def test_a_stowed_finger_stuck_during_a_suction_task_is_harmless():
    """Finger 2 is stowed by then and the task does not use it: the kitting succeeds — and the
    success is the true one (scored on the ground truth)."""
    record = _run("resin_case_10cm", "stuck_finger:finger=2,at=0.8")
    assert record.faults[0]["triggered_at_s"] == pytest.approx(0.8)
    assert record.success, record.failure_reason
    assert record.place_error_mm <= 1.0 and record.failure_reason is None


def test_a_cycle_cut_short_by_the_time_limit_names_its_phase():
    record, _ = run_trial(TrialSpec(camera=False, time_limit=0.3))
    assert not record.success and record.failure_phase == "view_part_large_cup"
    assert record.failure_reason == "time limit reached in phase view_part_large_cup"
