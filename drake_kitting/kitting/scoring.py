"""Scoring a kitting cycle against the truth: placement error, angle error, success.

The intended seat of a part is in the place fixture's L-guide: the part's footprint pushed into
the guide's corner, its bottom on the seat face, its x along the guide's wall A. With the part
frame at the centre of its footprint (``config/part.py``), the seat pose in the fixture's
``seat_corner`` frame is a translation by the part's half extents in x and y.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform

from drake_kitting.config.part import PartSpec, half_extents
from drake_kitting.config.scenario import Scenario, pose6

#: A part counts as seated when within these of its seat (the paper's Table 1: within 1 mm).
POSITION_TOLERANCE_MM = 1.0
ANGLE_TOLERANCE_DEG = 1.0


def seat_in_fixture(spec: PartSpec) -> RigidTransform:
    """X_FS: the part frame's intended pose in the fixture's ``seat_corner`` frame.

    Against both side walls (the bounding box's half extents from the corner), plus the part's
    ``seat_clearance`` from each wall.
    """
    h = half_extents(spec)
    c = float(spec.seat_clearance)
    return RigidTransform([float(h[0]) + c, float(h[1]) + c, 0.0])


def true_seat_pose(scenario: Scenario, spec: PartSpec) -> RigidTransform:
    """The intended seat in world, on the *true* fixture (tilts included)."""
    return pose6(scenario.fixture_pose) @ seat_in_fixture(spec)


def round_about_z(spec: PartSpec) -> bool:
    """Whether the part is a solid of revolution about its z axis: every collision primitive a
    cylinder, capsule or sphere centred on that axis and upright. A turn about the axis then
    leaves its shape, and so its seat, unchanged (an upright cylinder has no yaw to score)."""
    prims = [g for g in spec.geometry if g.collision]
    return bool(prims) and all(
        g.shape in ("cylinder", "capsule", "sphere")
        and abs(g.pose[0]) < 1e-9
        and abs(g.pose[1]) < 1e-9
        and (g.shape == "sphere" or (abs(g.pose[3]) < 1e-9 and abs(g.pose[4]) < 1e-9))
        for g in prims
    )


def placement_error(
    X_WP: RigidTransform, X_WS: RigidTransform, round_part: bool = False
) -> tuple[float, float]:
    """(distance in mm, rotation angle in degrees) between the part's pose and its seat.

    For a part round about its z axis (:func:`round_about_z`) the angle is its tilt, the angle
    between the two z axes: a turn about its own axis does not count."""
    X_SP = X_WS.inverse() @ X_WP
    distance = float(np.linalg.norm(X_SP.translation())) * 1000.0
    R = X_SP.rotation()
    if round_part:
        angle = math.degrees(math.acos(min(1.0, max(-1.0, float(R.matrix()[2, 2])))))
    else:
        angle = math.degrees(R.ToAngleAxis().angle())
    return distance, angle


def perturb(X: RigidTransform, error6) -> RigidTransform:
    """The upper system's given pose: ``X`` off by ``error6`` = [x, y, z mm, roll, pitch, yaw deg]
    (a translation in world and a rotation about world axes through the pose's origin)."""
    e = np.asarray(error6, dtype=float)
    R = pose6([0, 0, 0, *e[3:6]]).rotation()
    return RigidTransform(R @ X.rotation(), X.translation() + e[0:3] / 1000.0)
