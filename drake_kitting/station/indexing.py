"""Where named joints sit in a model instance's state vector (computed once, at build time)."""

from __future__ import annotations

import numpy as np


def instance_position_indices(plant, instance, joint_names) -> np.ndarray:
    """Indices of the named one-DOF joints in ``instance``'s position vector, in the given order."""
    marker = np.full(plant.num_positions(), -1.0)
    for k, name in enumerate(joint_names):
        marker[plant.GetJointByName(name, instance).position_start()] = k
    local = plant.GetPositionsFromArray(instance, marker)
    return np.array([int(np.flatnonzero(local == k)[0]) for k in range(len(joint_names))])


def instance_actuator_indices(plant, instance, joint_names) -> np.ndarray:
    """Indices of the named joints' actuators in ``instance``'s actuation (and desired-state)
    order, in the given order."""
    order = [
        plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices(instance)
    ]
    return np.array([order.index(name) for name in joint_names])
