"""目標達成判定 — goal judgement of Figure 2 (Abe et al. §2.3.1, §2.3.3).

A control phase is done when its motion has stopped: the arm's goal attainment |v_arm| is within
ε_arm and the hand's |q̇_act| within ε_hnd. Where arm and hand must finish together, the current
phase id is kept until both are within tolerance; then the next phase id is output. The phase id
is this block's state.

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
  phase without a valid feature; ``no_seal`` in a phase whose ``require_vacuum`` cups do not read
  sealed: nothing to suck on, or the vacuum is gone).

Checks at the end of a phase (issue 5: faults are detected, never hidden). When a phase would
finish, what the controller sees must agree with what the phase was for; else the task fails
with a named reason instead of going on. They run once per phase end, never on the idle ticks:

* **Guarded descent off its target height** (``below_target`` / ``above_target``): in a phase
  that lowers by force (r_d z < 0, K_fh z > 0, K_xa z = 0, a pose reference, no vision) the
  arm stops where contact balances the descent, so the stop height *measures* where the contact
  was. Ending more than :data:`DESCENT_TOLERANCE` below the target (ΔX z > tol: target above
  the tool point) means nothing was there (at the pick: no part at the pick pose); ending more
  than that above it means something is in the way (at the place: a blocked seat). 8 mm: above
  the given poses' height errors (±3 mm in the Monte Carlo) plus the pads' push-in (< 1 mm),
  below the parts' heights (the 10 cm case: 25 mm). A part thinner than that on the belt, or an
  obstacle thinner than that in the seat, is not seen here (scoring still fails the trial).
* **Finger short of its target** (``finger_<i>_stuck``): in a phase with its own q_d and no
  hand integrals (the fingers move freely to q_d: approaches, opening), once the hand is at rest
  every finger joint must be within :data:`FINGER_TOLERANCE` of q_d (clipped to the joint
  limits); a finger that did not get there is stuck (the encoders against the target).
* **No grip force** (``finger_<i>_no_grip``): in a phase regulating the grip (k_ff ≠ 0 on a
  finger with f_fng_ref > 0: closing, lifting), at its end every such finger's pad push-in must
  be at least :data:`GRIP_FRACTION` of its set-point (a finger that closed on nothing, or a
  part slipped out).
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_kitting.config.phases import CAMERA_FEATURES
from drake_kitting.controller.parameters import (
    DONE,
    FAILED,
    REASON_ABOVE_TARGET,
    REASON_BELOW_TARGET,
    REASON_FINGER_STUCK,
    REASON_NAMES,
    REASON_NO_CAMERA_FEATURE,
    REASON_NO_GRIP,
    REASON_NO_SEAL,
    REASON_NONE,
    REASON_TIMEOUT,
    REASON_VACUUM_LOST,
    RUNNING,
    STATUS_NAMES,
    Finish,
    Reference,
)
from drake_kitting.robot import hand_geometry as hg

_EPS_T = 1e-9  # s: tick times are sums of periods; compare durations with this slack
_DID_NOTHING = EventStatus.DidNothing()  # returned by value: one object serves every tick
# For the tick: a global is read faster than an enum's member.
_BY_BOTH, _BY_ARM, _BY_HAND = Finish.BOTH, Finish.ARM, Finish.HAND

#: A guarded descent may end at most this far [m] above or below its target (module docstring).
DESCENT_TOLERANCE = 0.008
#: A freely moving finger joint must end within this of q_d [rad] (3 deg).
FINGER_TOLERANCE = 0.05
#: A grip-regulated finger must end with at least this fraction of its f_fng_ref. Measured on
#: the PCB: a normal close ends at 0.96-1.07 f_fng_ref on every finger; with finger 1 stuck open,
#: fingers 2 and 3 turned the board against it and it ended at 0.46.
GRIP_FRACTION = 0.6
#: References whose target is a given pose (a descent onto it measures where contact was).
_POSE_REFERENCES = (
    Reference.PICK,
    Reference.PLACE,
    Reference.PICK_BY_VIEW,
    Reference.PLACE_BY_MARK,
)
_Q_LOWER = [hg.SPREAD_LIMITS[0], hg.FLEX_LIMITS[0]] * hg.NUM_FINGERS
_Q_UPPER = [hg.SPREAD_LIMITS[1], hg.FLEX_LIMITS[1]] * hg.NUM_FINGERS


# Layout of the judgement's record (its abstract state).
_PHASE, _START, _CODE, _REASON, _END, _ARM, _HAND, _STARTS = 0, 1, 2, 3, 4, 5, 6, 7


class GoalJudgement(LeafSystem):
    """|v_arm|, |q̇_act| vs ε_arm, ε_hnd → the phase id (state), and the task's status.

    Input ports:
        phase_parameters (abstract), abstract_data (abstract ``AbstractData`` from the
        abstraction; read: v_arm_norm [m/s], qdot_act_norm [rad/s], sealed (6, 1 = sealed),
        camera_valid).
    Output ports (from state, no direct feedthrough):
        phase_id (1): index of the current phase in the task (kept at the last phase, or at the
            failed one, once the task has ended).
        phase_start_time (1): when the current phase began [s].
        status (2): ``[code, reason]``; code 0 running, 1 done, 2 failed; reason 0 none,
            1 timeout, 2 vacuum_lost, 3 no_camera_feature, 4 no_seal, 5 below_target,
            6 above_target, 7-9 finger_<i>_stuck, 10-12 finger_<i>_no_grip
            (``parameters.REASON_NAMES``).
        task_end_time (1): when the task finished or failed [s]; -1 while running.
        phase_start_times (n): when each phase began [s]; -1 if not reached.

    The state is one record (a discrete state vector) changed by a periodic *unrestricted* update
    only when something changes (a phase ends, arm or hand comes to or leaves rest): on the other
    ticks the update reports "did nothing", so the phase id, the extractor's parameters and
    everything computed from them stay cached (a measured ~15 µs of the tick). Drake applies
    unrestricted updates before discrete ones at the same time, so the other blocks start a
    new phase at the very tick the judgement decided it.
    """

    def __init__(self, num_phases: int, control_period: float = 0.001):
        super().__init__()
        if num_phases < 1:
            raise ValueError("a task needs at least one phase")
        self._n = int(num_phases)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._data = self.DeclareAbstractInputPort("abstract_data", Value[object](None))
        # A numeric record: copied by Drake in C++ at each update (an abstract Python value
        # would be deep-copied).
        index = self.DeclareDiscreteState(self._initial_record(0.0))
        self._s = int(index)  # an int: pybind converts it faster than the index type
        deps = {self.discrete_state_ticket(index)}

        def output(name, size, sl):
            def calc(context, out):
                out.SetFromVector(context.get_discrete_state(self._s).get_value()[sl])

            self.DeclareVectorOutputPort(name, size, calc, deps)

        output("phase_id", 1, slice(_PHASE, _PHASE + 1))
        output("phase_start_time", 1, slice(_START, _START + 1))
        output("status", 2, slice(_CODE, _REASON + 1))
        output("task_end_time", 1, slice(_END, _END + 1))
        output("phase_start_times", self._n, slice(_STARTS, _STARTS + self._n))

        #: Per phase key: the end-of-phase checks that apply (computed at a phase's first end).
        self._end_checks: dict = {}

        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(control_period, 0.0, self._update)

    @property
    def num_phases(self) -> int:
        return self._n

    def _initial_record(self, t: float) -> np.ndarray:
        record = -np.ones(_STARTS + self._n)
        record[_PHASE] = 0.0
        record[_START] = t
        record[_CODE] = RUNNING
        record[_REASON] = REASON_NONE
        record[_STARTS] = t
        return record

    def record(self, context) -> np.ndarray:
        """The judgement's state: [phase, start, status, reason, end, arm at rest since,
        hand at rest since (-1: not at rest), phase start times (n)] (a copy)."""
        return context.get_discrete_state(self._s).get_value().copy()

    def _initialize(self, context, state):
        state.get_mutable_discrete_state().set_value(
            self._s, self._initial_record(context.get_time())
        )

    def _update(self, context, state):
        r = context.get_discrete_state(self._s).get_value()
        phase, start, status, _, _, arm_since0, hand_since0 = r[0:_STARTS].tolist()
        if status != RUNNING:
            return _DID_NOTHING
        d = self._data.EvalAbstract(context).get_value()
        p = d.phase_parameters(self._params.EvalAbstract, context)
        t = context.get_time()

        camera_ok = p.i_VFB == 0.0 or d.camera_valid[0] > 0.5
        if d.v_arm_norm[0] <= p.eps_arm and camera_ok:
            arm_since = t if arm_since0 < 0.0 else arm_since0
        else:
            arm_since = -1.0
        if d.qdot_act_norm[0] <= p.eps_hnd:
            hand_since = t if hand_since0 < 0.0 else hand_since0
        else:
            hand_since = -1.0
        outcome = None  # (code, reason) when the task ends
        advance = False
        if t - start + _EPS_T >= p.min_duration:
            arm_rest = arm_since >= 0.0 and t - arm_since + _EPS_T >= p.settle_time
            hand_rest = hand_since >= 0.0 and t - hand_since + _EPS_T >= p.settle_time
            sealed = d.sealed.tolist() if p.use_vacuum else None
            if sealed is not None and not _all_sealed(sealed, p.hold_vacuum_index):
                outcome = (FAILED, REASON_VACUUM_LOST)
            else:
                if p.finish == _BY_BOTH:
                    finished = arm_rest and hand_rest
                elif p.finish == _BY_ARM:
                    finished = arm_rest
                elif p.finish == _BY_HAND:
                    finished = hand_rest
                else:
                    finished = arm_rest or hand_rest
                if finished and sealed is not None:
                    finished = _all_sealed(sealed, p.require_vacuum_index)
                if finished:
                    reason = self._end_check(p, d, hand_rest)
                    if reason:
                        outcome = (FAILED, reason)
                    else:
                        advance = True
                elif t - start + _EPS_T >= p.timeout:
                    if not camera_ok:
                        reason = REASON_NO_CAMERA_FEATURE
                    elif sealed is not None and not _all_sealed(sealed, p.require_vacuum_index):
                        reason = REASON_NO_SEAL
                    else:
                        reason = REASON_TIMEOUT
                    outcome = (FAILED, reason)
        if not advance and outcome is None and (arm_since, hand_since) == (arm_since0, hand_since0):
            return _DID_NOTHING
        new = r.copy()
        new[_ARM], new[_HAND] = arm_since, hand_since
        if advance:
            k = int(phase) + 1
            if k >= self._n:
                outcome = (DONE, REASON_NONE)
            else:
                new[_PHASE], new[_START] = k, t
                new[_ARM] = new[_HAND] = -1.0
                new[_STARTS + k] = t
        if outcome is not None:
            new[_CODE], new[_REASON] = outcome
            new[_END] = t
        state.get_mutable_discrete_state().set_value(self._s, new)
        return EventStatus.Succeeded()

    def _end_check(self, p, d, hand_rest: bool) -> int:
        """The end-of-phase checks (module docstring): a failure reason, or 0 if all is well."""
        checks = self._end_checks.get(p.key)
        if checks is None:
            checks = self._end_checks[p.key] = _end_checks_of(p)
        descent, q_target, grip = checks
        if descent:
            dz = d.pose_error[2]  # target minus tool point, world z
            if dz > DESCENT_TOLERANCE:
                return REASON_BELOW_TARGET
            if dz < -DESCENT_TOLERANCE:
                return REASON_ABOVE_TARGET
        if q_target is not None and hand_rest:
            q = d.q_act.tolist()
            for j, target in enumerate(q_target):
                if abs(q[j] - target) > FINGER_TOLERANCE:
                    return REASON_FINGER_STUCK + j // 2
        for i, minimum in grip:
            if d.f_fng[i] < minimum:
                return REASON_NO_GRIP + i
        return 0


def _end_checks_of(p) -> tuple:
    """(guarded descent?, the fingers' clipped q_d or None, ((finger, least push-in), ...))."""
    descent = (
        p.reference in _POSE_REFERENCES
        and p.i_VFB == 0.0
        and p.r_d[2] < 0.0
        and p.K_fh[2, 2] > 0.0
        and p.K_xa[2, 2] == 0.0
    )
    q_target = None
    if not p.q_d_current and not p.use_hand_integrals:
        q_target = [
            min(max(q, lo), hi) for q, lo, hi in zip(p.q_d_list, _Q_LOWER, _Q_UPPER, strict=True)
        ]
    grip = ()
    if p.use_hand_integrals:
        grip = tuple(
            (i, GRIP_FRACTION * ref)
            for i, ref in enumerate(p.f_fng_ref_list)
            if ref > 0.0 and (p.k_ff_list[2 * i] != 0.0 or p.k_ff_list[2 * i + 1] != 0.0)
        )
    return descent, q_target, grip


def _all_sealed(sealed: list, cups) -> bool:
    """Whether every cup in ``cups`` (indices) reads sealed."""
    for i in cups:
        if not sealed[i] > 0.5:
            return False
    return True


def describe_status(status) -> str:
    """``[code, reason]`` → e.g. ``"failed (timeout)"``."""
    code, reason = int(status[0]), int(status[1])
    text = STATUS_NAMES.get(code, f"status {code}")
    if code == FAILED:
        text += f" ({REASON_NAMES.get(reason, reason)})"
    return text


def describe_failure(reason: int, params) -> str:
    """A failure reason and the parameters of the phase it happened in → one line naming what
    the controller detected and where, e.g. ``"part lost in phase lift_large_cup (vacuum lost)"``.
    The text before any `` (`` is what the Monte Carlo summary groups failures by."""
    name = params.name
    pick = params.reference in (Reference.PICK, Reference.PICK_BY_VIEW)
    place = params.reference in (Reference.PLACE, Reference.PLACE_BY_MARK)
    if reason == REASON_TIMEOUT:
        return f"timeout in phase {name}"
    if reason == REASON_VACUUM_LOST:
        return f"part lost in phase {name} (vacuum lost)"
    if reason == REASON_NO_CAMERA_FEATURE:
        k = int(params.camera_enable[0])
        looking = f" (looking for the {CAMERA_FEATURES[k - 1]})" if k >= 1 else ""
        return f"no camera feature in phase {name}{looking}"
    if reason == REASON_NO_SEAL:
        return f"no seal in phase {name}"
    if reason == REASON_BELOW_TARGET:
        what = "no part at the pick pose" if pick else f"nothing at the target of phase {name}"
        return f"{what} (phase {name} went more than {1000 * DESCENT_TOLERANCE:g} mm below it)"
    if reason == REASON_ABOVE_TARGET:
        what = "seat blocked" if place else f"something in the way in phase {name}"
        return f"{what} (phase {name} stopped more than {1000 * DESCENT_TOLERANCE:g} mm above)"
    if REASON_FINGER_STUCK <= reason < REASON_FINGER_STUCK + hg.NUM_FINGERS:
        return f"finger {reason - REASON_FINGER_STUCK + 1} stuck in phase {name}"
    if REASON_NO_GRIP <= reason < REASON_NO_GRIP + hg.NUM_FINGERS:
        return f"finger {reason - REASON_NO_GRIP + 1} has no grip in phase {name}"
    return f"{REASON_NAMES.get(reason, f'reason {reason}')} in phase {name}"
