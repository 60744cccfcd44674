"""Poses as every input file writes them: ``[x, y, z, roll, pitch, yaw]`` in metres and degrees."""

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw


def pose6(values) -> RigidTransform:
    """``[x, y, z, roll_deg, pitch_deg, yaw_deg]`` → RigidTransform."""
    v = np.asarray(values, dtype=float)
    return RigidTransform(RollPitchYaw(np.radians(v[3:6])), v[0:3])
