"""Arm driver (raw data layer): joint-rate commands → joint targets within the arm's limits.

Models an industrial arm's joint-level servo: the commanded joint rates are limited in speed and
acceleration, integrated into a desired joint trajectory, and tracked by the arm's PD-controlled
actuators (declared in ``models/ur5e/ur5e.sdf``; the SAP solver treats them implicitly). Desired
positions are clamped to the joint limits, where the desired speed is zeroed.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_kitting.config.scenario import ArmConfig


def _clip(x, lo, hi):
    """``np.clip`` without its dispatch overhead (~20 µs a call on this path, every step)."""
    return np.minimum(np.maximum(x, lo), hi)


class ArmDriver(LeafSystem):
    """Input ``arm_joint_rate_command`` (6); output ``desired_state`` (12: q_d, v_d).

    The joint order is the arm model's actuator order (shoulder_pan ... wrist_3).
    """

    def __init__(self, config: ArmConfig, lower, upper, time_step: float):
        super().__init__()
        self._dt = time_step
        self._v_max = np.asarray(config.velocity_limit, dtype=float)
        self._dv_max = np.asarray(config.acceleration_limit, dtype=float) * time_step
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)
        self._command = self.DeclareVectorInputPort("arm_joint_rate_command", 6)
        x0 = np.concatenate([np.asarray(config.initial_position, dtype=float), np.zeros(6)])
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._state)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state_vector().value()
        q, v = x[:6], x[6:]
        v_cmd = _clip(self._command.Eval(context), -self._v_max, self._v_max)
        v_new = v + _clip(v_cmd - v, -self._dv_max, self._dv_max)
        q_new = q + v_new * self._dt
        hit = (q_new < self._lower) | (q_new > self._upper)
        q_new = _clip(q_new, self._lower, self._upper)
        v_new[hit] = 0.0
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([q_new, v_new]))

    def set_position(self, context, q) -> None:
        """Reset the desired trajectory to rest at ``q`` (e.g. after setting the plant's state)."""
        context.SetDiscreteState(np.concatenate([np.asarray(q, dtype=float), np.zeros(6)]))
