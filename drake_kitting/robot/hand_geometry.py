"""The three-finger hand's kinematic constants, shared by the SDFormat model and the controller.

The numbers here and in ``models/hand/three_finger_hand.sdf`` must agree; ``tests/test_models.py``
checks that they do. Everything is in SI units (m, rad, kg).

Frames
------
* Palm frame ``P`` (body ``palm``): origin at the centre of the palm's working face, ``+z_P`` along
  the approach axis (out of the palm, towards the work), ``x_P`` towards the gap between fingers 1
  and 2. The palm is welded to the arm's ``tool0`` with ``X_tool0_P`` = translation
  ``(0, 0, PALM_THICKNESS)``.
* Finger base frame ``B_i`` (at spread 0): origin at finger *i*'s hinge, ``x_B`` towards the palm
  axis, ``z_B = z_P``, ``y_B = z_B × x_B``. Fingers sit at ``FINGER_AZIMUTH`` on a circle of radius
  ``HINGE_RADIUS``, ``HINGE_Z`` below the palm face.
* Spread joint ``finger_i_spread``: revolute about ``SPREAD_AXIS_SIGN[i] * z_P`` through the hinge.
  Spread 0 is the 120° three-finger layout; ``SPREAD_PARALLEL`` turns fingers 1 and 2 to face
  finger 3 in parallel (the paper's "two parallel fingers opposing one").
* Flex joint ``finger_i_flex``: revolute about ``+y_B``. At flex 0 the finger points along
  ``+z_P``; positive flex moves the tip towards the palm axis (closing). Flex ``FLEX_SUCTION``
  (-90°) folds the finger outwards so that its inner face, which carries the cups, faces ``+z_P``;
  ``FLEX_STOWED`` (-120°) folds an idle finger further back, out of the sucking finger's way.
* Finger frame ``F_i``: ``B_i`` rotated by the flex angle about ``y_B``; the finger is a box of
  ``FINGER_THICKNESS`` (x) × ``FINGER_WIDTH`` (y) × ``FINGER_LENGTH`` (z) from the hinge along
  ``+z_F``; its inner face is the plane ``x_F = FINGER_THICKNESS / 2``.
* Cup frame ``C_ij`` (j = 0 large, tip side; j = 1 small, root side): origin on the inner face at
  ``(FINGER_THICKNESS / 2, 0, CUP_Z[j])`` in ``F_i``; ``z_C = +x_F`` (the cup's outward normal),
  ``x_C = +z_F`` (towards the finger tip), ``y_C = -y_F``.
* Each cup rides on a 3-DOF compliant mount: ``finger_i_cup_j_push`` (prismatic along ``-z_C``, so a
  positive value means pushed in), then ``..._tilt_x`` (revolute about ``x_C``), then
  ``..._tilt_y`` (revolute about ``y_C``); both tilt axes pass through the lip centre (a remote
  centre of compliance, as a bellows cup tilts about its lip), so tilting does not slide the lip.
  These are PD-controlled actuators held at zero, which the discrete SAP solver treats
  implicitly (stable at 1 ms with gram-scale pad bodies).
"""

from __future__ import annotations

import math

import numpy as np

NUM_FINGERS = 3
CUPS_PER_FINGER = 2
NUM_CUPS = NUM_FINGERS * CUPS_PER_FINGER
#: Readings per cup: push-in [m], tilt about x_C [rad], tilt about y_C [rad].
READINGS_PER_CUP = 3

PALM_RADIUS = 0.045
PALM_THICKNESS = 0.030
PALM_MASS = 0.60

HINGE_RADIUS = 0.030
HINGE_Z = 0.008
FINGER_AZIMUTH = (math.radians(60.0), math.radians(-60.0), math.radians(180.0))
SPREAD_AXIS_SIGN = (-1.0, 1.0, 1.0)
SPREAD_PARALLEL = math.radians(60.0)
SPREAD_LIMITS = (math.radians(-30.0), math.radians(90.0))
FLEX_LIMITS = (math.radians(-125.0), math.radians(100.0))
FLEX_SUCTION = math.radians(-90.0)
#: Flex of the idle fingers during single-finger suction: folded back, cups well above the lip
#: plane of the sucking finger.
FLEX_STOWED = math.radians(-120.0)

FINGER_LENGTH = 0.070
FINGER_THICKNESS = 0.012
FINGER_WIDTH = 0.024
FINGER_MASS = 0.08

#: Cup mount positions along the finger (z_F): large cup at the tip side, small at the root side.
CUP_Z = (0.055, 0.025)
#: Catalogue sizes (SMC ZP series): ZP20 (Ø20 mm) and ZP06 (Ø6 mm).
CUP_RADIUS = (0.010, 0.003)
#: What each cup holds at the supply's 60 kPa of vacuum over 80 % of its area [N] (the
#: station simulates its own vacuum and area, ``scenarios/*.yaml`` ``suction``).
CUP_HOLD_FORCE = tuple(60e3 * 0.8 * math.pi * r**2 for r in CUP_RADIUS)
#: The most a held part's weight may load a cup's seal off its axis, m g d, as a fraction of the
#: seal's moment F r: measured on the small cup, the parts at 0.47–0.55 peeled off (one even
#: moved at 1.4 m/s²), none at or below 0.40 did (docs/part_family.md, session 19).
SEAL_PEEL_LIMIT = 0.40
#: Height of the cup body from the finger's inner face to the lip, at zero push-in.
CUP_HEIGHT = (0.012, 0.012)
CUP_NAMES = ("large", "small")
#: The cups' rubber: friction coefficient (static and dynamic, models/hand/three_finger_hand.sdf).
PAD_FRICTION = 1.0

#: Pad mount compliance (per joint): stiffness and damping of the PD actuators held at zero. The
#: hand's catalogue values: the station simulates them, the controller believes them (eq. 6's k_p).
PUSH_STIFFNESS = 2000.0  # N/m
PUSH_DAMPING = 6.0  # N s/m
TILT_STIFFNESS = 0.20  # N m/rad
TILT_DAMPING = 0.002  # N m s/rad
PUSH_LIMITS = (-0.003, 0.008)
TILT_LIMITS = (-0.35, 0.35)

#: The fingertip point used by the J(q_i) of eq. (1), in F_i: the end of the finger's centreline.
FINGERTIP_IN_F = np.array([0.0, 0.0, FINGER_LENGTH])

#: Palm camera frame in P: looks along +z_P; image x = +x_P, image y = +y_P.
CAMERA_IN_P = np.array([-0.015, 0.0, 0.0])

FINGER_JOINTS_PER_FINGER = 2  # spread, flex


def finger_joint_names() -> list[str]:
    """Finger joint names in the order of the ``finger_*`` ports: per finger, spread then flex."""
    return [f"finger_{i + 1}_{k}" for i in range(NUM_FINGERS) for k in ("spread", "flex")]


def cup_names() -> list[str]:
    """Cup names in the order of the per-cup ports: per finger, large then small."""
    return [f"finger_{i + 1}_cup_{c}" for i in range(NUM_FINGERS) for c in CUP_NAMES]


def pad_joint_names() -> list[str]:
    """Pad compliance joint names in the order of the ``pad_readings`` port."""
    return [f"{c}_{k}" for c in cup_names() for k in ("push", "tilt_x", "tilt_y")]


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def hinge_position(i: int) -> np.ndarray:
    """Finger i's hinge point in P."""
    a = FINGER_AZIMUTH[i]
    return np.array([HINGE_RADIUS * math.cos(a), HINGE_RADIUS * math.sin(a), HINGE_Z])


def base_rotation(i: int) -> np.ndarray:
    """R_PB for finger i at spread 0: x_B points from the hinge to the palm axis."""
    return _rz(FINGER_AZIMUTH[i] + math.pi)


def finger_rotation(i: int, spread: float, flex: float) -> np.ndarray:
    """R_PF for finger i at the given spread and flex angles."""
    return _rz(SPREAD_AXIS_SIGN[i] * spread) @ base_rotation(i) @ _ry(flex)


def fingertip_position(i: int, spread: float, flex: float) -> np.ndarray:
    """Fingertip point of finger i in P (forward kinematics of the 2-joint finger)."""
    return hinge_position(i) + finger_rotation(i, spread, flex) @ FINGERTIP_IN_F


def fingertip_jacobian(i: int, spread: float, flex: float) -> np.ndarray:
    """J(q_i) of eq. (1): d(fingertip position in P)/d(spread, flex), a 3×2 matrix."""
    p = fingertip_position(i, spread, flex) - hinge_position(i)
    spread_axis = np.array([0.0, 0.0, SPREAD_AXIS_SIGN[i]])
    flex_axis = _rz(SPREAD_AXIS_SIGN[i] * spread) @ base_rotation(i) @ np.array([0.0, 1.0, 0.0])
    return np.column_stack([np.cross(spread_axis, p), np.cross(flex_axis, p)])


def cup_pose_in_palm(i: int, j: int, spread: float, flex: float) -> tuple[np.ndarray, np.ndarray]:
    """(R_PC, p_PC) of cup j on finger i at zero pad deflection."""
    r_pf = finger_rotation(i, spread, flex)
    r_fc = np.column_stack([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    p_f = np.array([FINGER_THICKNESS / 2, 0.0, CUP_Z[j]])
    return r_pf @ r_fc, hinge_position(i) + r_pf @ p_f
