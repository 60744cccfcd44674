"""目標達成判定 — goal judgement of Figure 2 (Abe et al. §2.3.1, §2.3.3).

A control phase is done when its motion has stopped: the arm's goal attainment |v_arm| is within
ε_arm and the hand's |q̇_act| within ε_hnd. Where arm and hand must finish together, the current
phase id is kept until both are within tolerance; then the next phase id is output. The phase id
is this block's discrete state.

Gaps the paper leaves open, filled here (each a phase parameter, see ``phases.py``):

* ``min_duration``: a phase may not finish before it has run this long — at phase entry nothing
  has started moving yet, so "at rest" would otherwise end every phase at its first tick.
* ``settle_time``: "at rest" must hold this long without interruption (a velocity reversal
  passes through zero for one tick).
* ``finish``: ``both`` (synchronised, the paper's rule), ``arm`` / ``hand`` (independent: only
  that one must rest; the other keeps moving into the next phase) or ``either``.
* ``require_vacuum``: those cups must read sealed before the phase may finish.
* ``hold_vacuum``: those cups must stay sealed once ``min_duration`` has passed, else the task
  fails with reason ``vacuum_lost`` (a dropped part).
* In a vision phase (i_VFB = 1) the arm counts as at rest only while the camera has a valid
  feature: without one, Δx is 0 and the arm would stop for lack of information, not at its goal.
* ``timeout``: past it, the task fails with reason ``timeout`` (``no_camera_feature`` in a vision
  phase without a valid feature).
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem

from drake_kitting.controller.parameters import (
    DONE,
    FAILED,
    FINISH_ARM,
    FINISH_BOTH,
    FINISH_HAND,
    REASON_NAMES,
    REASON_NO_CAMERA_FEATURE,
    REASON_NONE,
    REASON_TIMEOUT,
    REASON_VACUUM_LOST,
    RUNNING,
    STATUS_NAMES,
)
from drake_kitting.station import hand_geometry as hg

_EPS_T = 1e-9  # s: tick times are sums of periods; compare durations with this slack


class GoalJudgement(LeafSystem):
    """|v_arm|, |q̇_act| vs ε_arm, ε_hnd → the phase id (state), and the task's status.

    Input ports:
        phase_parameters (abstract), v_arm_norm (1, m/s), qdot_act_norm (1, rad/s),
        suction_sealed (6, 1 = sealed), camera_valid (1).
    Output ports (all from state, no direct feedthrough):
        phase_id (1): index of the current phase in the task (kept at the last phase, or at the
            failed one, once the task has ended).
        phase_start_time (1): when the current phase began [s].
        status (2): ``[code, reason]``; code 0 running, 1 done, 2 failed; reason 0 none,
            1 timeout, 2 vacuum_lost, 3 no_camera_feature (``parameters.REASON_NAMES``).
        task_end_time (1): when the task finished or failed [s]; -1 while running.
        phase_start_times (n): when each phase began [s]; -1 if not reached.
    """

    def __init__(self, num_phases: int, control_period: float = 0.001):
        super().__init__()
        if num_phases < 1:
            raise ValueError("a task needs at least one phase")
        self._n = int(num_phases)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._v_arm = self.DeclareVectorInputPort("v_arm_norm", 1)
        self._qdot = self.DeclareVectorInputPort("qdot_act_norm", 1)
        self._sealed = self.DeclareVectorInputPort("suction_sealed", hg.NUM_CUPS)
        self._camera_valid = self.DeclareVectorInputPort("camera_valid", 1)

        self._s_phase = self.DeclareDiscreteState(np.zeros(1))
        self._s_start = self.DeclareDiscreteState(np.zeros(1))
        self._s_status = self.DeclareDiscreteState(np.array([RUNNING, REASON_NONE], dtype=float))
        self._s_end = self.DeclareDiscreteState(np.array([-1.0]))
        starts = -np.ones(self._n)
        starts[0] = 0.0
        self._s_starts = self.DeclareDiscreteState(starts)
        # [arm at rest since, hand at rest since] (-1: not at rest).
        self._s_rest = self.DeclareDiscreteState(-np.ones(2))

        self.DeclareStateOutputPort("phase_id", self._s_phase)
        self.DeclareStateOutputPort("phase_start_time", self._s_start)
        self.DeclareStateOutputPort("status", self._s_status)
        self.DeclareStateOutputPort("task_end_time", self._s_end)
        self.DeclareStateOutputPort("phase_start_times", self._s_starts)

        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(control_period, 0.0, self._update)

    @property
    def num_phases(self) -> int:
        return self._n

    def _initialize(self, context, discrete_state) -> None:
        t = context.get_time()
        discrete_state.set_value(self._s_phase, np.zeros(1))
        discrete_state.set_value(self._s_start, np.array([t]))
        discrete_state.set_value(self._s_status, np.array([RUNNING, REASON_NONE], dtype=float))
        discrete_state.set_value(self._s_end, np.array([-1.0]))
        starts = -np.ones(self._n)
        starts[0] = t
        discrete_state.set_value(self._s_starts, starts)
        discrete_state.set_value(self._s_rest, -np.ones(2))

    def _update(self, context, discrete_state) -> None:
        status = context.get_discrete_state(self._s_status).get_value()
        if status[0] != RUNNING:
            return
        p = self._params.Eval(context)
        t = context.get_time()
        start = context.get_discrete_state(self._s_start).get_value()[0]
        elapsed = t - start + _EPS_T
        rest = context.get_discrete_state(self._s_rest).get_value()
        arm_since, hand_since = rest[0], rest[1]

        camera_ok = p.i_VFB == 0.0 or self._camera_valid.Eval(context)[0] > 0.5
        if self._v_arm.Eval(context)[0] <= p.eps_arm and camera_ok:
            arm_since = t if arm_since < 0.0 else arm_since
        else:
            arm_since = -1.0
        if self._qdot.Eval(context)[0] <= p.eps_hnd:
            hand_since = t if hand_since < 0.0 else hand_since
        else:
            hand_since = -1.0
        discrete_state.set_value(self._s_rest, np.array([arm_since, hand_since]))
        arm_rest = arm_since >= 0.0 and t - arm_since + _EPS_T >= p.settle_time
        hand_rest = hand_since >= 0.0 and t - hand_since + _EPS_T >= p.settle_time

        if elapsed < p.min_duration:
            return
        sealed = None
        if p.hold_vacuum.any() or p.require_vacuum.any():
            sealed = self._sealed.Eval(context) > 0.5
            if not sealed[p.hold_vacuum].all():
                self._end(discrete_state, t, FAILED, REASON_VACUUM_LOST)
                return
        if p.finish == FINISH_BOTH:
            finished = arm_rest and hand_rest
        elif p.finish == FINISH_ARM:
            finished = arm_rest
        elif p.finish == FINISH_HAND:
            finished = hand_rest
        else:
            finished = arm_rest or hand_rest
        if finished and sealed is not None:
            finished = bool(sealed[p.require_vacuum].all())
        if finished:
            k = int(context.get_discrete_state(self._s_phase).get_value()[0]) + 1
            if k >= self._n:
                self._end(discrete_state, t, DONE, REASON_NONE)
                return
            discrete_state.set_value(self._s_phase, np.array([float(k)]))
            discrete_state.set_value(self._s_start, np.array([t]))
            discrete_state.get_mutable_value(self._s_starts)[k] = t
            discrete_state.set_value(self._s_rest, -np.ones(2))
        elif elapsed >= p.timeout:
            reason = REASON_TIMEOUT if camera_ok else REASON_NO_CAMERA_FEATURE
            self._end(discrete_state, t, FAILED, reason)

    def _end(self, discrete_state, t, code, reason) -> None:
        discrete_state.set_value(self._s_status, np.array([code, reason], dtype=float))
        discrete_state.set_value(self._s_end, np.array([t]))


def describe_status(status) -> str:
    """``[code, reason]`` → e.g. ``"failed (timeout)"``."""
    code, reason = int(status[0]), int(status[1])
    text = STATUS_NAMES.get(code, f"status {code}")
    if code == FAILED:
        text += f" ({REASON_NAMES.get(reason, reason)})"
    return text
