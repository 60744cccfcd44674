"""System-level check of the three-finger pinch (issue 2): measured physics, not mocks.

"A three-finger pinch lifts the PCB and holds it while the arm accelerates at 5 m/s² (slip under
1 mm)." The PCB stands on four 18 mm standoffs (``models/parts/pcb.yaml``), so the fingers, whose
tips reach 15 mm beyond the large cups' centres, can close on the board's x edges. Fingers 1 and 2
are turned parallel (``SPREAD_PARALLEL``) to oppose finger 3; the large cups' lips squeeze the
edges. Fingers are driven only through their position targets (PD actuators); gravity, contact
and friction are the station's own.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RotationMatrix

from drake_kitting.bench.rig import DOWN, build_rig
from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import PartPlacement, load_scenario, pose6
from drake_kitting.robot import hand_geometry as hg

PART = "pcb"
LARGE = 0  # cup index j of the large (tip-side) cup
#: Finger spreads: 1 and 2 parallel, opposing 3.
SPREADS = (hg.SPREAD_PARALLEL, hg.SPREAD_PARALLEL, 0.0)
#: Open flex while descending: the lips clear the board's edges by several millimetres.
FLEX_OPEN = math.radians(-42.0)
#: Closing command beyond the flex at which the lips touch the edges (squeeze).
SQUEEZE = math.radians(3.0)
ACCEL = 5.0  # m/s², the lateral acceleration
#: Palm orientation: approach down, x_P along -x_W (finger 3 on the +x_W side). With x_P along
#: +x_W the arm's IK from its home posture lands on an elbow-down branch through the table.
PALM = RotationMatrix.MakeZRotation(math.pi).multiply(DOWN)


def _lip_in_palm(i: int, flex: float) -> np.ndarray:
    """Centre of finger i's large-cup lip in P at zero pad deflection."""
    R, p = hg.cup_pose_in_palm(i, LARGE, SPREADS[i], flex)
    return p + R[:, 2] * hg.CUP_HEIGHT[LARGE]


def _lip_gap(flex: float) -> float:
    """Distance along x_P between the lips of fingers 1/2 and of finger 3 at a common flex."""
    return _lip_in_palm(0, flex)[0] - _lip_in_palm(2, flex)[0]


def _flex_at_gap(width: float) -> float:
    """The common flex at which the lip gap equals ``width`` (bisection; the gap falls as flex
    rises over -60°..0°)."""
    lo, hi = math.radians(-60.0), 0.0
    for _ in range(60):
        m = (lo + hi) / 2
        lo, hi = (m, hi) if _lip_gap(m) > width else (lo, m)
    return (lo + hi) / 2


def _fingers(flex: float) -> np.ndarray:
    return np.array([v for i in range(hg.NUM_FINGERS) for v in (SPREADS[i], flex)])


def _palm_monitor(rig):
    """Record (t, PCB position in world, PCB position in the palm frame) at every step."""
    log = []

    def record(context):
        p_W = rig.part_pose().translation().copy()
        X_WP = rig.frame_pose("palm")
        log.append((context.get_time(), p_W, X_WP.inverse().multiply(p_W)))

    rig.station.attach(rig.simulator, lambda c: (record(c), None)[1])
    return log


def test_three_finger_pinch_lifts_the_pcb_and_holds_it_at_5_m_s2(record_property):
    s = load_scenario().replace(parts=[PartPlacement(part=PART, pose=[0.0] * 6)])
    spec = load_part(PART)
    assert spec.grasp_method == "pinch_3"
    X_WS = pose6(s.pick_surface_pose)
    grasp = X_WS.multiply(np.asarray(spec.grasp_point))
    width = spec.grasp_width

    # Flex at which the lips touch the edges, and where the palm goes: the lips' midpoint over
    # the grasp point (midway between fingers 1 and 2 in y_P), the lips at the board's
    # mid-thickness.
    flex_touch = _flex_at_gap(width)
    assert _lip_gap(FLEX_OPEN) > width + 0.012, "open fingers would not clear the edges"
    lip3, lip1 = _lip_in_palm(2, flex_touch), _lip_in_palm(0, flex_touch)
    mid = (lip1 + lip3) / 2
    at_grasp = grasp - PALM.multiply(np.array([mid[0], 0.0, mid[2]]))
    above = at_grasp + [0, 0, 0.03]

    lift, side = 0.08, 0.10
    T = math.sqrt(6 * side / ACCEL)  # rest-to-rest cubic: peak acceleration 6 d / T²
    up = at_grasp + [0, 0, lift]
    t_close, t_move = 0.55, 1.45
    times = [0.0, 0.45, 0.85, 1.35, t_move, t_move + T, t_move + T + 0.25]
    positions = [above, at_grasp, at_grasp, up, up, up + [0, side, 0], up + [0, side, 0]]
    fingers = ((0.0, _fingers(FLEX_OPEN)), (t_close, _fingers(flex_touch + SQUEEZE)))
    rig = build_rig(s, "palm", times, positions, rotation=PALM, fingers=fingers)
    log = _palm_monitor(rig)

    rig.advance(0.02)
    z0 = rig.part_pose().translation()[2]
    rig.advance(t_move)
    lifted = rig.part_pose().translation()[2] - z0
    # 50 mm of the lift (80 mm here): the PCB went up with the hand, not just tipped.
    assert lifted > 0.05, f"the pinch lifted the PCB only {1000 * lifted:.1f} mm"

    t_end = times[-1]
    rig.advance(t_end)
    during = [r for r in log if t_move <= r[0] <= t_end]
    p0 = during[0][2]
    slip = max(np.linalg.norm(r[2] - p0) for r in during)
    # The PCB really was accelerated at 5 m/s² (second difference of its world position).
    t = np.array([r[0] for r in during])
    y = np.array([r[1][1] for r in during])
    dt = np.diff(t).mean()
    accel = np.abs(np.convolve(y, [1, -2, 1], "valid")) / dt**2
    accel = np.convolve(accel, np.ones(15) / 15, "valid")  # 15 ms moving average
    record_property("slip_mm", float(1000 * slip))
    record_property("peak_accel_m_s2", float(accel.max()))
    record_property("lift_mm", float(1000 * lifted))
    print(
        f"pinch: lifted {1000 * lifted:.1f} mm, peak acceleration {accel.max():.2f} m/s², "
        f"slip {1000 * slip:.3f} mm"
    )
    # 0.9: a 15 ms average of a second difference, off the 5 m/s² peak either way (5.3 here);
    # 1 mm of slip is the place tolerance (POSITION_TOLERANCE_MM; 0.04 mm here).
    assert accel.max() > 0.9 * ACCEL, f"peak lateral acceleration only {accel.max():.2f} m/s²"
    assert slip < 0.001, f"the PCB slipped {1000 * slip:.2f} mm in the hand at 5 m/s²"
    assert rig.part_pose().translation()[2] - z0 > 0.05, "the PCB was dropped"
