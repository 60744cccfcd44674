"""Where the palm camera stands to see the guide mark past the part it holds (issue 13).

A part placed by the camera on the guide's mark is held under the palm while the camera looks
down at the mark. A part wider than the camera's offset from the pinch centre (15 mm) hides the
mark when the camera stands straight over it: the 2-finger pinch's peg did at the Experiment-2
place error ("no camera feature in phase align_to_guide_mark_pinch_2"). The cell knows the
part's shape and how the hand holds it, so it computes where in the image the held part lies and
has the visual feedback (eq. 5) bring the mark to a pixel beside it instead of to the image's
centre: the mark-view phases' camera offsets and the by-mark phases' ``mark_offset`` move by the
same lateral (dx, dy), and the mark feature's ``reference_px`` by f (dx, dy) / H. Where the mark
is clear of the part at the centre, nothing moves.

The held part's pose in the palm frame P is that of the grasp: its grasp frame G at the tool
point the by-mark phases place (a cup's lip or the pinch centre, at the finger command of the
view phase), turned about the approach axis by the pick's offset yaw, and, where the pick is
not corrected by the camera, anywhere within the given error of it. Its bounding box, seen by a
pinhole camera at ``hand_geometry.CAMERA_IN_P`` looking along +z_P (image x = +x_P,
y = +y_P), gives the silhouette to avoid; the mark counts as a disc of its half-diagonal plus a
margin and the given poses' error bound. Our addition to the paper, which does not say how its
camera sees past a held part.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drake_kitting.config.part import PartSpec, bounding_box, grasp_pose_in_part
from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.robot import hand_geometry as hg

#: Kept between the mark and the part's silhouette, and the image's border [m at the mark].
MARGIN = 0.004
#: Where the mark may lie off the mark view's target before the alignment: the given poses'
#: error bound (the paper's Table 1: ±10 mm in x and y), radially [m].
GIVEN_ERROR = 0.010 * math.sqrt(2.0)


@dataclass
class MarkView:
    """The lateral shift of the mark view: (dx, dy) [m] in the camera's axes at the mark's
    depth, and the same in pixels (du, dv) from the optical centre."""

    dx: float = 0.0
    dy: float = 0.0
    du: float = 0.0
    dv: float = 0.0
    #: The mark view's depth [m] (its camera offset's stand-off).
    depth: float = 0.0


def _first(task, test):
    return next((p for _, p in task.phases if test(p)), None)


def _tool_point(phase, fingers: FingerKinematics) -> np.ndarray:
    """The phase's tool point in P at the fingers' current angles."""
    name = phase.tool_point
    if name == "pinch_centre":
        return np.asarray(fingers.pinch_centre(phase.pinch_weights))
    if name == "camera":
        return np.asarray(hg.CAMERA_IN_P, dtype=float)
    if name == "palm":
        return np.zeros(3)
    cup = hg.cup_names().index(name)
    return np.asarray(fingers.cup_lip(cup // 2, cup % 2))


def _finger_command(task, upto) -> list[float] | None:
    """The finger command in force at phase ``upto``: the last ``q_d`` before or at it."""
    q = None
    for _, p in task.phases:
        if p.q_d is not None:
            q = p.q_d
        if p is upto:
            break
    return q


def held_silhouette(task, part: PartSpec, view, focal: float) -> np.ndarray | None:
    """[u_lo, v_lo, u_hi, v_hi]: the held part's bounding box in the mark view's image, in pixels
    from the optical centre; None if the task holds nothing under the camera."""
    place = _first(task, lambda p: p.reference == "place_by_mark")
    pick = None
    for _, p in task.phases:
        if p.reference in ("pick", "pick_by_view"):
            pick = p
    q = _finger_command(task, view)
    if place is None or pick is None or q is None:
        return None
    fingers = FingerKinematics()
    fingers.update(list(q))
    p_PT = _tool_point(place, fingers)
    R_TG = RollPitchYaw(0.0, 0.0, math.radians(pick.offset[5])).ToRotationMatrix().inverse()
    X_GP = grasp_pose_in_part(part).inverse()
    lo, hi = bounding_box(part)
    if pick.reference == "pick":
        # Picked at the given pose, not by the camera: held up to the given error off its
        # grasp point (the fingers centre it across their closing axis only).
        grow = np.array([GIVEN_ERROR, GIVEN_ERROR, 0.0])
        lo, hi = lo - grow, hi + grow
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    c = np.asarray(hg.CAMERA_IN_P, dtype=float)
    pts = [p_PT + R_TG.multiply(X_GP.multiply(k)) - c for k in corners]
    if any(p[2] <= 1e-3 for p in pts):
        return None
    uv = np.array([[focal * p[0] / p[2], focal * p[1] / p[2]] for p in pts])
    return np.array([*uv.min(axis=0), *uv.max(axis=0)])


def mark_view(
    task, part: PartSpec, focal: float, image_size, mark_half_diagonal: float
) -> MarkView:
    """Where the mark must appear for the camera to see it past the held part (module
    docstring); no shift if the task has no mark view or the mark is clear at the centre."""
    view = _first(task, lambda p: p.reference == "mark" and p.tool_point == "camera")
    if view is None:
        return MarkView()
    depth = float(np.linalg.norm(view.offset[0:3]))
    box = held_silhouette(task, part, view, focal)
    if box is None:
        return MarkView()
    r = focal * (mark_half_diagonal + MARGIN + GIVEN_ERROR) / depth
    u_lo, v_lo, u_hi, v_hi = box
    if u_hi < -r or u_lo > r or v_hi < -r or v_lo > r:
        return MarkView()  # clear at the centre
    half_w, half_h = image_size[0] / 2.0 - r, image_size[1] / 2.0 - r
    candidates = [(u_lo - r, 0.0), (u_hi + r, 0.0), (0.0, v_lo - r), (0.0, v_hi + r)]
    inside = [(u, v) for u, v in candidates if abs(u) <= half_w and abs(v) <= half_h]
    if not inside:
        return MarkView()  # the part fills the view: nothing better than the centre
    du, dv = min(inside, key=lambda uv: math.hypot(*uv))
    return MarkView(dx=du * depth / focal, dy=dv * depth / focal, du=du, dv=dv, depth=depth)


def shifted_offset(offset: list[float], dx: float, dy: float) -> list[float]:
    """A camera offset [x, y, z m, roll, pitch, yaw deg] in the mark's frame moved so that the
    mark lies (dx, dy) off the camera's optical axis: p_MT − R_MT (dx, dy, 0)."""
    rpy = RollPitchYaw(*np.radians(offset[3:6]))
    X_MT = RigidTransform(rpy, np.asarray(offset[0:3], dtype=float))
    p = X_MT.translation() - X_MT.rotation().multiply(np.array([dx, dy, 0.0]))
    return [*p.tolist(), *offset[3:6]]


def with_mark_view(task, view: MarkView):
    """``task`` with its mark-view phases' camera offsets and its by-mark phases' ``mark_offset``
    moved by the view's (dx, dy); ``task`` itself if there is no shift."""
    from drake_kitting.config.phases import Task

    if view.dx == 0.0 and view.dy == 0.0:
        return task
    phases = []
    for name, p in task.phases:
        if p.reference == "mark" and p.tool_point == "camera":
            p = dataclasses.replace(p, offset=shifted_offset(p.offset, view.dx, view.dy))
        elif p.reference == "place_by_mark":
            p = dataclasses.replace(p, mark_offset=shifted_offset(p.mark_offset, view.dx, view.dy))
        phases.append((name, p))
    return Task(name=task.name, phases=phases, file=task.file)
