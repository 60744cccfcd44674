"""Hand driver (raw data layer): finger joint targets → the hand's PD actuator set-points.

The six finger joints (per finger: spread, flex) move towards their commanded targets at no more
than the finger speed limit; the eighteen pad-mount joints are PD actuators held at zero, which is
what makes the pads compliant (stiffness and damping are their PD gains, see ``hand_geometry``).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_kitting.robot import hand_geometry as hg


def _clip(x, lo, hi):
    """``np.clip`` without its dispatch overhead (~20 µs a call on this path, every step)."""
    return np.minimum(np.maximum(x, lo), hi)


class HandDriver(LeafSystem):
    """Input ``finger_position_command`` (6); output ``desired_state`` of the hand instance.

    ``finger_slots`` are the finger joints' indices in the hand's actuator order (the desired
    state is [q_d; v_d] over all hand actuators, pads included).
    """

    def __init__(
        self,
        finger_slots,
        num_actuators: int,
        initial,
        lower,
        upper,
        velocity_limit: float,
        time_step: float,
    ):
        super().__init__()
        self._slots = np.asarray(finger_slots, dtype=int)
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)
        self._step = velocity_limit * time_step
        self._command = self.DeclareVectorInputPort("finger_position_command", 2 * hg.NUM_FINGERS)
        # State: the desired state of every hand actuator [q_d; v_d] (2 · num_actuators), i.e.
        # the finger set-points and their rates at the finger slots and zeros for the pads. It is
        # the output as it stands, so the plant reads it with no Python call.
        self._na = num_actuators
        self._q_slots = self._slots
        self._v_slots = self._slots + num_actuators
        self._state = self.DeclareDiscreteState(self._desired(initial, np.zeros(len(initial))))
        self._dt = time_step
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._state)

    def _desired(self, q, v) -> np.ndarray:
        xd = np.zeros(2 * self._na)
        xd[self._q_slots] = np.asarray(q, dtype=float)
        xd[self._v_slots] = v
        return xd

    def _update(self, context, discrete_state):
        x = context.get_discrete_state_vector().value()
        q = x[self._q_slots]
        target = _clip(self._command.Eval(context), self._lower, self._upper)
        q_new = q + _clip(target - q, -self._step, self._step)
        xd = x.copy()
        xd[self._q_slots] = q_new
        xd[self._v_slots] = (q_new - q) / self._dt
        discrete_state.get_mutable_vector().SetFromVector(xd)

    def set_position(self, context, q) -> None:
        """Reset the finger set-points to rest at ``q``."""
        context.SetDiscreteState(self._desired(q, np.zeros(2 * hg.NUM_FINGERS)))
