"""Lock what is idle (issue 14): the hand's joints that touch nothing and do not move are locked
in the plant's context, and unlocked before they can be touched or are commanded to move.

Every SAP contact's Jacobian spans the arm-and-hand tree (6 arm + 6 finger + 18 pad DOFs), and
SAP leaves a locked joint's DOFs out of its problem (``Joint.Lock``, drake PR #18983). In a
large-cup cycle five of the six cups touch nothing and the fingers stand still for most of it:
replayed with those joints locked, the 10 cm case's plant step costs about 1.3× less.

**Decision** (the ``idle_lock`` system, in the station: from the station's own inputs and what
it senses, never from the controller's phase), every :data:`DECISION_PERIOD`:

* cup k's three pad joints are idle while the cup's collision geometry is farther than a
  margin from every geometry it could touch (SceneGraph's
  ``ComputeSignedDistancePairwiseClosestPoints``; the hand's own bodies are filtered from each
  other), the margin ``MARGIN + |v_cup| · HORIZON`` growing with the cup's speed (its pose's
  change over the last period), and its pad is at rest near zero deflection (so that a lock
  never freezes a load);
* finger i's two joints are idle while the finger link and both its cups are that far from
  everything (a finger that carries a part on its cup is not idle: a locked finger would not
  give under the part's touch-down), the finger command equals the driver's set-point (the
  driver is not moving it), and the encoders sit at the set-point at rest. A command that
  differs unlocks the finger at the same step the driver starts moving its set-point.

**Application.** Drake gives no system inside a diagram a way to lock a joint: locks are an
abstract *parameter* of the plant's context, and events may only change state (drake issue
#20571). The decision is therefore this system's state (output ``joint_locks``), and
:func:`attach` installs a Simulator monitor that applies it between steps (the monitor runs
after every step with the root context; this is what changing the context between two
``AdvanceTo`` calls would do, once per step). A decision holds until the next one and takes
effect on the step after it is made: the margin covers the cup's motion over that time
(:data:`HORIZON`).

Enabled by the scenario's ``lock_idle_joints`` (default off).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import QueryObject
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.indexing import instance_actuator_indices, instance_position_indices

#: Clearance [m] below which a cup or finger counts as possibly touching, at rest.
MARGIN = 0.003
#: How often the clearances are checked [s] (a distance query and Python: about 0.2 ms a time
#: here, too dear every step); the finger commands are checked every step.
DECISION_PERIOD = 0.010
#: The margin grows by the body's speed times this [s]: a decision holds until the next one and
#: acts a step after it is made, so this covers 1.5 × (DECISION_PERIOD + two 2 ms steps).
HORIZON = 0.021
#: A pad is at rest near zero when |push| < PAD_Q [m], |tilt| < PAD_TILT [rad] and every rate
#: below PAD_V [m/s or rad/s].
PAD_Q = 2e-4
PAD_TILT = 5e-3
PAD_V = 5e-3
#: A finger is at its set-point at rest when |q - q_d| < FINGER_Q [rad] and |q̇| < FINGER_V.
FINGER_Q = 2e-3
FINGER_V = 2e-2
#: Command and set-point equal within this [rad].
COMMAND_EPS = 1e-9


class IdleLock(LeafSystem):
    """Inputs ``query_object``, ``hand_state`` (the plant's), ``hand_desired_state`` (the hand
    driver's), ``finger_position_command``; output
    ``joint_locks``: 1 per idle joint, in :meth:`joints` order (the 18 pad joints in
    ``pad_readings`` order, then the 6 finger joints)."""

    def __init__(self, plant, period: float, finger_limits):
        super().__init__()
        hand = plant.GetModelInstanceByName("hand")
        self._plant = plant
        cups = hg.cup_names()
        fingers = [f"finger_{i + 1}" for i in range(hg.NUM_FINGERS)]
        self._cup_bodies = [plant.GetBodyByName(c, hand) for c in cups]
        self._finger_bodies = [plant.GetBodyByName(f, hand) for f in fingers]
        # Geometry id → what it belongs to: ("cup", k) or ("finger", i).
        self._owner = {}
        for k, body in enumerate(self._cup_bodies):
            for g in plant.GetCollisionGeometriesForBody(body):
                self._owner[g] = ("cup", k)
        for i, body in enumerate(self._finger_bodies):
            for g in plant.GetCollisionGeometriesForBody(body):
                self._owner[g] = ("finger", i)
        self._pad_names = hg.pad_joint_names()
        self._finger_names = hg.finger_joint_names()
        self._pad_q = instance_position_indices(plant, hand, self._pad_names)
        self._finger_q = instance_position_indices(plant, hand, self._finger_names)
        nq, nv = plant.num_positions(hand), plant.num_velocities(hand)
        self._nq = nq
        na = plant.num_actuated_dofs(hand)
        self._finger_slots = instance_actuator_indices(plant, hand, self._finger_names)
        self._na = na
        self._lower = np.asarray(finger_limits[0], dtype=float)
        self._upper = np.asarray(finger_limits[1], dtype=float)
        self._pad_tol = np.tile([PAD_Q, PAD_TILT, PAD_TILT], hg.NUM_CUPS)
        self._query = self.DeclareAbstractInputPort("query_object", Value[QueryObject]())
        self._state = self.DeclareVectorInputPort("hand_state", nq + nv)
        self._desired = self.DeclareVectorInputPort("hand_desired_state", 2 * na)
        self._command = self.DeclareVectorInputPort("finger_position_command", 2 * hg.NUM_FINGERS)
        # State: the decision, then each cup's and finger link's last world position (for its
        # speed, by difference over the period).
        self._frames = [plant.GetBodyFrameIdOrThrow(b.index()) for b in self._cup_bodies] + [
            plant.GetBodyFrameIdOrThrow(b.index()) for b in self._finger_bodies
        ]
        self._every = max(1, round(DECISION_PERIOD / period))
        self._period = self._every * period
        n = len(self._pad_names) + len(self._finger_names)
        self._n = n
        self._n_pad = len(self._pad_names)
        # Group 0: the decision; group 1: the step count, then each cup's and finger link's
        # world position at the last decision (its speed is the change over the period).
        self._locks = self.DeclareDiscreteState(n)
        self._memory = self.DeclareDiscreteState(
            np.concatenate([[0.0], np.full(3 * len(self._frames), np.nan)])
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("joint_locks", self._locks)

    def joints(self):
        """The joints of the ``joint_locks`` entries, in order."""
        hand = self._plant.GetModelInstanceByName("hand")
        return [self._plant.GetJointByName(n, hand) for n in self._pad_names + self._finger_names]

    def _clearances(self, context, query, positions):
        """Per cup and per finger link: whether it is clear of everything by its margin."""
        last = context.get_discrete_state(self._memory).value()[1:].reshape(-1, 3)
        speed = np.linalg.norm(positions - last, axis=1) / self._period
        # First update (no last position): as if fast, so nothing locks before it is known.
        speed[~np.isfinite(speed)] = 10.0
        margin = MARGIN + HORIZON * speed
        cup_margin, finger_margin = margin[: hg.NUM_CUPS], margin[hg.NUM_CUPS :]
        cup = np.full(hg.NUM_CUPS, np.inf)
        finger = np.full(hg.NUM_FINGERS, np.inf)
        owner = self._owner
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(float(margin.max())):
            for g in (pair.id_A, pair.id_B):
                who = owner.get(g)
                if who is None:
                    continue
                kind, k = who
                nearest = cup if kind == "cup" else finger
                if pair.distance < nearest[k]:
                    nearest[k] = pair.distance
        return cup > cup_margin, finger > finger_margin

    def _update(self, context, discrete_state):
        memory = context.get_discrete_state(self._memory).value()
        count = int(memory[0])
        discrete_state.get_mutable_vector(self._memory).SetAtIndex(0, count + 1)
        if count % self._every:
            self._unlock_commanded(context, discrete_state)
            return
        query = self._query.Eval(context)
        positions = np.array([query.GetPoseInWorld(f).translation() for f in self._frames])
        cup_clear, finger_clear = self._clearances(context, query, positions)
        m = discrete_state.get_mutable_vector(self._memory)
        m.SetFromVector(np.concatenate([[count + 1], positions.ravel()]))
        x = self._state.Eval(context)
        q, v = x[: self._nq], x[self._nq :]
        locks = np.zeros(len(self._pad_names) + len(self._finger_names))
        # Pads: clear of everything, and at rest near zero deflection.
        pad_q, pad_v = np.abs(q[self._pad_q]), np.abs(v[self._pad_q])
        pad_rest = (pad_q < self._pad_tol) & (pad_v < PAD_V)
        for k in range(hg.NUM_CUPS):
            s = slice(3 * k, 3 * k + 3)
            if cup_clear[k] and pad_rest[s].all():
                locks[s] = 1.0
        # Fingers: clear, not being moved by the driver, at their set-point at rest.
        steady, q_d = self._commanded_steady(context)
        at_rest = (np.abs(q[self._finger_q] - q_d) < FINGER_Q) & (
            np.abs(v[self._finger_q]) < FINGER_V
        )
        n_pad = self._n_pad
        for i in range(hg.NUM_FINGERS):
            s = slice(2 * i, 2 * i + 2)
            cups = cup_clear[hg.CUPS_PER_FINGER * i : hg.CUPS_PER_FINGER * (i + 1)].all()
            if finger_clear[i] and cups and steady[s].all() and at_rest[s].all():
                locks[n_pad + 2 * i : n_pad + 2 * i + 2] = 1.0
        discrete_state.get_mutable_vector(self._locks).SetFromVector(locks)

    def _commanded_steady(self, context) -> tuple[np.ndarray, np.ndarray]:
        """Per finger joint: whether its command, clipped to the joint's limits, is the driver's
        set-point q_d (within COMMAND_EPS: the driver is not moving it); and q_d."""
        q_d = self._desired.Eval(context)[self._finger_slots]
        target = np.minimum(np.maximum(self._command.Eval(context), self._lower), self._upper)
        return np.abs(target - q_d) <= COMMAND_EPS, q_d

    def _unlock_commanded(self, context, discrete_state) -> None:
        """Between decisions: unlock a locked finger as soon as its command differs from the
        driver's set-point (the driver starts moving it on this step)."""
        locks = context.get_discrete_state(self._locks).value()
        n_pad = self._n_pad
        if not any(locks[n_pad:]):
            return
        steady, _ = self._commanded_steady(context)
        out = locks.copy()
        for i in range(hg.NUM_FINGERS):
            if locks[n_pad + 2 * i] and not steady[2 * i : 2 * i + 2].all():
                out[n_pad + 2 * i : n_pad + 2 * i + 2] = 0.0
        if (out != locks).any():
            discrete_state.get_mutable_vector(self._locks).SetFromVector(out)


class IdleLockApplier:
    """Applies an :class:`IdleLock`'s decision to the plant's context (see the module
    docstring); call it with the root context between steps (:func:`attach`)."""

    def __init__(self, plant, idle_lock: IdleLock):
        self._plant = plant
        self._system = idle_lock
        self._joints = idle_lock.joints()
        self._applied = None
        self._last = None
        self.changes = 0

    @property
    def joints(self):
        """The joints it locks, in the decision's order."""
        return list(self._joints)

    def __call__(self, root_context) -> None:
        locks = self._system.GetMyContextFromRoot(root_context).get_discrete_state(0).value()
        if self._applied is not None and (locks == self._last).all():
            return
        self._last = locks.copy()
        wanted = tuple(bool(v > 0.5) for v in locks)
        pc = self._plant.GetMyMutableContextFromRoot(root_context)
        for k, (joint, lock) in enumerate(zip(self._joints, wanted, strict=True)):
            if self._applied is not None and self._applied[k] == lock:
                continue
            if lock and not joint.is_locked(pc):
                joint.Lock(pc)
                self.changes += 1
            elif not lock and joint.is_locked(pc):
                joint.Unlock(pc)
                self.changes += 1
        self._applied = wanted

    def unlock_all(self, root_context) -> None:
        pc = self._plant.GetMyMutableContextFromRoot(root_context)
        for joint in self._joints:
            if joint.is_locked(pc):
                joint.Unlock(pc)
        self._applied = None
        self._last = None


def attach(simulator: Simulator, applier: IdleLockApplier, monitor=None) -> None:
    """Make ``simulator`` apply ``applier`` after every step (its monitor); ``monitor``: another
    monitor to call as well (the Simulator has one)."""

    def on_step(root_context):
        applier(root_context)
        if monitor is not None:
            return monitor(root_context)
        return EventStatus.DidNothing()

    simulator.set_monitor(on_step)
