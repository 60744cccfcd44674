"""Goal judgement (ε_arm, ε_hnd → phase id) with the real phase parameter extractor."""

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_kitting.config.phases import Phase, make_task
from drake_kitting.controller.abstraction import AbstractData
from drake_kitting.controller.goal_judgement import GoalJudgement, describe_status
from drake_kitting.controller.parameters import (
    DONE,
    FAILED,
    REASON_NO_CAMERA_FEATURE,
    REASON_TIMEOUT,
    REASON_VACUUM_LOST,
    RUNNING,
)
from drake_kitting.controller.phase_parameter_extractor import PhaseParameterExtractor

DT = 0.001


class Rig:
    """Extractor + goal judgement; the abstract data bus is fixed, changed between steps."""

    def __init__(self, phases):
        self.task = make_task("t", phases)
        b = DiagramBuilder()
        self.extractor = b.AddSystem(PhaseParameterExtractor(self.task))
        self.goal = b.AddSystem(GoalJudgement(len(phases), DT))
        b.Connect(self.goal.GetOutputPort("phase_id"), self.extractor.GetInputPort("phase_id"))
        b.Connect(self.goal.GetOutputPort("status"), self.extractor.GetInputPort("status"))
        b.Connect(
            self.extractor.GetOutputPort("phase_parameters"),
            self.goal.GetInputPort("phase_parameters"),
        )
        b.ExportInput(self.goal.GetInputPort("abstract_data"), "abstract_data")
        self.diagram = b.Build()
        self.sim = Simulator(self.diagram)
        self.context = self.sim.get_mutable_context()
        self.data = AbstractData()
        self.set(v_arm=1.0, qdot=1.0)
        self.sim.Initialize()

    def set(self, v_arm=None, qdot=None, sealed=None, camera_valid=None):
        d = self.data
        if v_arm is not None:
            d.v_arm_norm[0] = v_arm
        if qdot is not None:
            d.qdot_act_norm[0] = qdot
        if sealed is not None:
            d.sealed[:] = sealed
        if camera_valid is not None:
            d.camera_valid[0] = camera_valid
        self.diagram.GetInputPort("abstract_data").FixValue(self.context, Value[object](d))

    def advance(self, t):
        self.sim.AdvanceTo(t)

    def out(self, name):
        system = self.goal if self.goal.HasOutputPort(name) else self.extractor
        return system.GetOutputPort(name).Eval(system.GetMyContextFromRoot(self.context))

    @property
    def phase(self) -> int:
        return int(self.out("phase_id")[0])

    @property
    def status(self):
        return tuple(int(v) for v in self.out("status"))


def phase(**kw):
    base = dict(eps_arm=0.01, eps_hnd=0.05, min_duration=0.02, timeout=1.0)
    base.update(kw)
    return Phase(**base)


def test_synchronised_finishing_waits_for_both_arm_and_hand():
    rig = Rig([("a", phase(finish="both")), ("b", phase())])
    rig.set(v_arm=0.001, qdot=0.5)  # arm at rest, hand moving
    rig.advance(0.2)
    assert rig.phase == 0
    rig.set(qdot=0.01)
    rig.advance(0.2 + 2 * DT)
    assert rig.phase == 1
    assert rig.out("phase_start_time")[0] == pytest.approx(0.2, abs=1.5 * DT)
    assert rig.out("phase_parameters").name == "b"


@pytest.mark.parametrize(
    "rule, arm, hand, advances",
    [
        ("arm", 0.001, 0.5, True),
        ("arm", 0.5, 0.001, False),
        ("hand", 0.5, 0.001, True),
        ("hand", 0.001, 0.5, False),
        ("either", 0.001, 0.5, True),
        ("either", 0.5, 0.001, True),
        ("both", 0.001, 0.5, False),
    ],
)
def test_independent_finishing_follows_only_the_named_side(rule, arm, hand, advances):
    rig = Rig([("a", phase(finish=rule)), ("b", phase())])
    rig.set(v_arm=arm, qdot=hand)
    rig.advance(0.1)
    assert (rig.phase == 1) == advances


def test_minimum_duration_guard_holds_a_phase_that_is_at_rest_from_its_start():
    rig = Rig([("a", phase(min_duration=0.05)), ("b", phase(min_duration=0.05)), ("c", phase())])
    rig.set(v_arm=0.0, qdot=0.0)  # nothing moves at all
    rig.advance(0.0485)
    assert rig.phase == 0
    rig.advance(0.0515)
    assert rig.phase == 1
    t1 = rig.out("phase_start_time")[0]
    assert t1 == pytest.approx(0.05, abs=1.5 * DT)
    rig.advance(t1 + 0.0485)
    assert rig.phase == 1  # the guard restarts with each phase
    rig.advance(t1 + 0.0515)
    assert rig.phase == 2


def test_settle_time_requires_rest_without_interruption():
    rig = Rig([("a", phase(settle_time=0.03, min_duration=0.0)), ("b", phase())])
    rig.set(v_arm=0.0, qdot=0.0)
    rig.advance(0.02)
    rig.set(v_arm=0.5)  # a blip of motion restarts the settle clock
    rig.advance(0.022)
    rig.set(v_arm=0.0)
    rig.advance(0.05)
    assert rig.phase == 0
    rig.advance(0.056)
    assert rig.phase == 1


def test_timeout_fails_the_task_and_the_extractor_switches_to_hold():
    rig = Rig([("a", phase(timeout=0.3, suction=["finger_1_cup_large"])), ("b", phase())])
    rig.set(v_arm=0.5, qdot=0.0)  # never at rest
    rig.advance(0.298)
    assert rig.status == (RUNNING, 0)
    rig.advance(0.31)
    assert rig.status == (FAILED, REASON_TIMEOUT)
    assert rig.phase == 0
    assert rig.out("task_end_time")[0] == pytest.approx(0.3, abs=1.5 * DT)
    assert describe_status(rig.out("status")) == "failed (timeout)"
    hold = rig.out("phase_parameters")
    assert hold.hold and hold.name == "a"
    assert np.all(hold.r_d == 0) and not hold.K_xa.any() and not hold.use_hand_integrals
    assert hold.suction[0] == 1.0  # a held part is not dropped
    # Ended: nothing changes any more.
    rig.set(v_arm=0.0)
    rig.advance(0.5)
    assert rig.status == (FAILED, REASON_TIMEOUT) and rig.phase == 0


def test_the_last_phase_done_ends_the_task():
    rig = Rig([("a", phase()), ("b", phase())])
    rig.set(v_arm=0.0, qdot=0.0)
    rig.advance(0.1)
    assert rig.status == (DONE, 0)
    assert rig.phase == 1
    starts = rig.out("phase_start_times")
    assert starts[0] == 0.0 and starts[1] == pytest.approx(0.02, abs=1.5 * DT)
    assert rig.out("task_end_time")[0] == pytest.approx(starts[1] + 0.02, abs=1.5 * DT)


def test_require_vacuum_blocks_finishing_and_hold_vacuum_fails_on_loss():
    cup = ["finger_3_cup_large"]
    rig = Rig(
        [("suck", phase(require_vacuum=cup)), ("lift", phase(hold_vacuum=cup)), ("c", phase())]
    )
    rig.set(v_arm=0.0, qdot=0.0, sealed=np.zeros(6))
    rig.advance(0.1)
    assert rig.phase == 0  # at rest but not sealed
    sealed = np.zeros(6)
    sealed[4] = 1.0
    rig.set(sealed=sealed)  # sealed: the phase may end
    rig.advance(0.11)
    assert rig.phase == 1
    rig.set(v_arm=0.5)  # the lift moves, holding the vacuum
    rig.advance(0.2)
    assert rig.status == (RUNNING, 0)
    rig.set(sealed=np.zeros(6))  # the part drops
    rig.advance(0.205)
    assert rig.status == (FAILED, REASON_VACUUM_LOST)


def test_vision_phase_is_not_at_rest_without_a_feature_and_times_out_saying_so():
    rig = Rig([("look", phase(i_VFB=1, timeout=0.2)), ("b", phase())])
    rig.set(v_arm=0.0, qdot=0.0, camera_valid=0.0)
    rig.advance(0.25)
    assert rig.status == (FAILED, REASON_NO_CAMERA_FEATURE)
    rig2 = Rig([("look", phase(i_VFB=1, timeout=0.2)), ("b", phase())])
    rig2.set(v_arm=0.0, qdot=0.0, camera_valid=1.0)
    rig2.advance(0.05)
    assert rig2.phase == 1


def test_extractor_outputs_each_phases_parameters_as_the_id_changes():
    phases = [
        ("a", phase(r_d=[0.1, 0, 0, 0, 0, 0], suction=[])),
        (
            "b",
            phase(
                K_xa=[[2.0 if i == j else 0.0 for j in range(6)] for i in range(6)],
                suction=["finger_2_cup_small"],
                i_VFB=1,
            ),
        ),
    ]
    task = make_task("t", phases)
    ex = PhaseParameterExtractor(task)
    context = ex.CreateDefaultContext()
    ex.GetInputPort("status").FixValue(context, [RUNNING, 0])
    seen = []
    for k in (0, 1, 0):
        ex.GetInputPort("phase_id").FixValue(context, [float(k)])
        seen.append(ex.GetOutputPort("phase_parameters").Eval(context))
    assert [p.name for p in seen] == ["a", "b", "a"]
    assert [p.index for p in seen] == [0, 1, 0] and len({seen[0].key, seen[1].key}) == 2
    assert seen[0].r_d[0] == 0.1 and not seen[0].K_xa.any()
    assert np.allclose(seen[1].K_xa, 2.0 * np.eye(6))
    assert seen[1].suction.tolist() == [0, 0, 0, 1, 0, 0] and seen[1].camera_enable[0] == 1.0
    ex.GetInputPort("status").FixValue(context, [DONE, 0])
    ex.GetInputPort("phase_id").FixValue(context, [1.0])
    hold = ex.GetOutputPort("phase_parameters").Eval(context)
    assert hold.hold and hold.camera_enable[0] == 0.0 and hold.suction[3] == 1.0
    assert hold.key not in (seen[0].key, seen[1].key)
