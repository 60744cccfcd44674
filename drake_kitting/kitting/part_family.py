"""Part families: random, valid part files per grasp method, drawn from a declared envelope.

The paper's claim (Abe et al. §4, Figure 7) is that one program per grasp method kits every part
in a *range*, not only the parts it was tuned on. To test that claim we need parts nobody tuned:
this module draws them. For a grasp method, a seed and an index it returns the data of a part
file (``config/part.py``'s schema), deterministic by ``(seed, method, index)``, from the method's
declared envelope :data:`ENVELOPE` (the "parts it handles" table, :func:`envelope_table`).
Generated parts never carry the per-part tuning fields ``task``, ``grip_scale`` or
``place_residual``: the shipped task of their grasp method, untouched, has to kit them.

How a part is drawn (``docs/part_family.md`` has the reasoning and the measurements):

1. Friction (``mu_static`` uniform in the envelope, ``mu_dynamic`` 0.05..0.10 lower), colour
   (a palette the palm camera tells from the belt; dark colours get a ``dark_blob`` feature, the
   others a ``color_blob``) and the mass (uniform in the envelope, 0.1 g) come first.
2. Then a shape and its dimensions (0.1 mm), drawn until the mass fits them: a mean density
   above :data:`RHO_MAX` (brass) is redrawn, one below :data:`RHO_SOLID_MIN` (the lightest solid
   plastics) makes the part hollow (and some heavier ones are hollow by choice), with a wall
   thickness such that a real material's walls weigh the mass.
3. Then the grasp point, by the method's rules (derived from the hand's dimensions in
   ``robot/hand_geometry.py``, never per part): a suction spot on the highest flat face, the
   cup's radius plus a margin inside its edges, nothing raised under the finger (or on a lower
   face clear of it); a pinch on two full-length faces, at the height
   :func:`pinch_grasp_height` derives from the fingertips' reach below the cups (over the
   guide's 6 mm walls) and the fingers' clearance above them, at the squeeze the trial's
   squeeze rule will use (``controller/handling.py``: heavier parts, pads pushed in further).
   A grasp point farther from the centre of mass than the envelope allows is redrawn.
4. Visual feature areas from the top face's area as the default palm camera sees it from
   0.05..0.25 m; the rest (``dissipation``, the seat clearance of the methods placed by the
   camera) is the shipped parts' value for the method.

API: :func:`generate_part` (the YAML data), :func:`write_part`, :func:`generate_family` (writes
and loads every file through ``load_part``, so that every schema check applies) and
:func:`envelope_table`.
"""

from __future__ import annotations

import functools
import math
import re
from pathlib import Path

import numpy as np
import yaml

from drake_kitting import paths
from drake_kitting.config.part import GRASP_WIDTH_RANGE, load_part
from drake_kitting.config.phases import load_task
from drake_kitting.config.scenario import CameraConfig
from drake_kitting.controller.handling import GRAVITY, pad_part_friction, squeeze_scale
from drake_kitting.robot import hand_geometry as hg

METHODS = ("large_suction", "small_suction", "pinch_2", "pinch_3")
#: The method's entry in the seed sequence ``[seed, METHOD_ID[method], index]``.
METHOD_ID = {m: k for k, m in enumerate(METHODS)}

# --- the hand and the scene, as the generator's rules use them ---------------------------------

#: Cup radii [mm] (SMC ZP20 and ZP06).
R_LARGE_CUP = hg.CUP_RADIUS[0] * 1e3
R_SMALL_CUP = hg.CUP_RADIUS[1] * 1e3
#: The guide's walls stand 6 mm above the seat's floor (models/scene/place_fixture.sdf).
GUIDE_WALL_HEIGHT = 6.0
#: The lowest sucked face of a large-suction part above its bottom [mm]: twice the guide's wall
#: (the envelope's "narrowed" says why).
LARGE_MIN_FACE_HEIGHT = 2 * GUIDE_WALL_HEIGHT
#: Fingertips and cup rims over the walls' tops by this much at the part's touch-down [mm]: the
#: shipped pinch parts' 7.5 mm over the floor (brass_block.yaml), measured to clear the walls.
WALL_CLEARANCE = 1.5
#: The pinch cup's centre at least this far below its face's top edge on a part standing on its
#: floor [mm] (brass block: 6 mm); thinner bodies stand on standoffs.
PINCH_TOP_MARGIN = 4.0
#: Part features at least this far below the line where the finger body and the small cup would
#: enter the pinched face's plane [mm].
PINCH_ABOVE_MARGIN = 1.0
#: Large suction: the finger runs along the grasp frame's x_G, its tip 15 mm beyond the large
#: cup (towards -x_G), its small cup 30 mm and its hinge 55 mm back (+x_G), 24 mm wide; a face
#: raised above the grasp face must stay beyond the tip (+ 2 mm) [mm].
LARGE_TIP_CLEARANCE = (hg.FINGER_LENGTH - hg.CUP_Z[0]) * 1e3 + 2.0
#: Small suction: the finger (24 mm wide) covers the part across the grasp point; a raised face
#: must stay this far from the grasp point along the part's x [mm] (resin_part_1cm: 13 mm).
SMALL_STRIP_CLEARANCE = hg.FINGER_WIDTH / 2 * 1e3 + 1.0
#: The small-suction grasp yaw: finger 3 points along the part's +y, its large cup over the
#: seat's open side (resin_part_1cm.yaml); the large-suction one: along x, as the 10 cm case.
SMALL_SUCTION_YAW = -90.0
LARGE_SUCTION_YAW = 0.0
#: Seat clearance of the methods placed by the camera on the guide's mark (the shipped parts').
SEAT_CLEARANCE = {"small_suction": 0.001, "pinch_2": 0.003}


#: The default palm camera's focal length [px] (320 x 240, 75° vertical field of view; no
#: calibration error: its nominal and true focal lengths are one).
FOCAL_PX = CameraConfig().nominal_focal_px()
#: The default palm camera's image size [px].
IMAGE_PX = CameraConfig().width * CameraConfig().height
#: The camera-to-feature distances the area limits allow for [m].
VIEW_RANGE = (0.05, 0.25)
#: The area limits' margins on the top face's area at the far and the near end of VIEW_RANGE.
AREA_MARGINS = (0.6, 1.5)

# --- materials and colours ------------------------------------------------------------------

#: Densest mean density a generated part may have [kg/m³] (brass, copper).
RHO_MAX = 8900.0
#: Lightest solid: below this mean density the part is hollow [kg/m³] (PP, PE).
RHO_SOLID_MIN = 900.0
#: Wall materials of hollow parts [kg/m³].
WALL_MATERIALS = {
    "ABS": 1050.0,
    "PC": 1200.0,
    "POM": 1410.0,
    "aluminium": 2700.0,
    "steel": 7850.0,
    "brass": 8500.0,
}
#: Wall thickness of hollow parts [mm]: suction shells (their walls are notional: the collision
#: box is the outer envelope, com and inertia given) and pinch parts (walls are primitives).
SHELL_WALL_RANGE = {"suction": (0.5, 4.0), "pinch": (1.0, 6.0)}
#: Probability that a part that could be solid is hollow.
P_HOLLOW = 0.3
#: Probability of a dark colour (a ``dark_blob`` feature).
P_DARK = 0.3

#: (name, diffuse rgb 0..1, tolerance) of the colours read by ``color_blob``: each at least 30
#: above its tolerance from the belt (0.36 0.44 0.38, i.e. 92 112 97) in every RGB channel's
#: largest difference (the L∞ distance the feature uses).
BRIGHT_COLOURS = (
    ("light grey", (0.80, 0.82, 0.80), 40),
    ("white", (0.93, 0.92, 0.88), 25),
    ("brass", (0.78, 0.62, 0.30), 40),
    ("steel grey", (0.62, 0.63, 0.66), 35),
    ("signal red", (0.75, 0.12, 0.10), 40),
    ("orange", (0.90, 0.45, 0.10), 40),
    ("yellow", (0.90, 0.78, 0.15), 40),
    ("green", (0.05, 0.35, 0.15), 40),
)
#: Dark colours, read by ``dark_blob`` (luma <= DARK_TOLERANCE; the belt's luma is 104).
DARK_COLOURS = (
    ("black", (0.08, 0.08, 0.08)),
    ("charcoal", (0.14, 0.14, 0.15)),
    ("dark brown", (0.22, 0.10, 0.06)),
    ("navy", (0.06, 0.08, 0.22)),
)
DARK_TOLERANCE = 60
BELT_RGB = (92, 112, 97)
#: Board parts: their components' and standoffs' colours.
COMPONENT_COLOURS = ((0.06, 0.06, 0.07), (0.75, 0.75, 0.78))
STANDOFF_COLOUR = (0.92, 0.92, 0.88)


def peel_offset_mm(method: str, mass_g: float) -> float:
    """The largest grasp offset from the centre of mass [mm] at which the method's cup carries a
    part of ``mass_g`` without peeling: m g d ≤ ``SEAL_PEEL_LIMIT`` F r (the envelope's
    "narrowed")."""
    cup = 0 if method == "large_suction" else 1
    moment = hg.SEAL_PEEL_LIMIT * hg.CUP_HOLD_FORCE[cup] * hg.CUP_RADIUS[cup]
    return 1e3 * moment / (1e-3 * mass_g * GRAVITY)


# --- the envelope -------------------------------------------------------------------------

#: The declared envelope per grasp method: the ranges the generator draws from ([lo, hi], mm,
#: g), the shapes, the friction and the feature kinds. Pinch parts: ``face_height_mm`` is the
#: pinched body's thickness, ``height_mm`` the whole part's (thin bodies stand on standoffs,
#: :func:`pinch_grasp_height`). ``narrowed``: where it is narrower than issue 13 asked, and
#: why (the same reasons are in ``docs/part_family.md``).
ENVELOPE: dict[str, dict] = {
    "large_suction": {
        "shapes": ("box", "box_boss", "box_step", "cylinder"),
        "footprint_x_mm": (30.0, 110.0),
        "footprint_y_mm": (24.0, 70.0),
        "height_mm": (LARGE_MIN_FACE_HEIGHT, 40.0),
        "mass_g": (10.0, 150.0),
        "com_offset_mm": (0.0, 15.0),
        "edge_margin_mm": R_LARGE_CUP + 2.0,
        "hollow": True,
        "mu_static": (0.3, 0.8),
        "features": ("color_blob", "dark_blob"),
        "narrowed": [
            {
                "what": "height of the sucked face",
                "asked": "5–40 mm",
                "drawn": f"{LARGE_MIN_FACE_HEIGHT:g}–40 mm (a step's lower face too)",
                "why": "the pads sense a push only as their tilt about the lip, and a part held "
                "lower than twice the 6 mm guide wall cannot tip over it: pushed into the corner, "
                "its wall force rose to 20–29 N unread and the lip slid off (held-out seed 8000, "
                "30 parts: all six with the face 6.4–11.2 mm high lost their vacuum in "
                "slide_into_guide_corner_large_cup; all seven from 11.4 to 17.5 mm kitted)",
            },
            {
                "what": "footprint y",
                "asked": "20–70 mm",
                "drawn": "24–70 mm (cylinders Ø30–70 mm)",
                "why": "the Ø20 mm large cup (SMC ZP20) with 2 mm to every edge of its face needs "
                "a face 24 mm wide; a cylinder's diameter is both its x (≥ 30 mm) and its y",
            },
            {
                "what": "suction spot on a box with a boss or a step",
                "asked": "anywhere on the flat top",
                "drawn": "on the highest face (the boss, the step), or on the lower face when "
                f"the raised end lies ≥ {LARGE_TIP_CLEARANCE:g} mm beyond the spot on the "
                "fingertip's side (-x)",
                "why": "the sucking finger lies 12 mm above the cup's lip (less as the cup is "
                "pushed in), 24 mm wide, from 15 mm ahead of the cup (its tip, towards -x) to "
                "its hinge 55 mm behind, the small cup 30 mm behind at the lip's height: a "
                "raised face anywhere else under it is hit",
            },
        ],
    },
    "small_suction": {
        "shapes": ("box", "box_step", "cylinder"),
        "footprint_x_mm": (8.0, 40.0),
        "footprint_y_mm": (8.0, 20.0),
        "height_mm": (3.0, 15.0),
        "mass_g": (1.0, 20.0),
        "com_offset_mm": (0.0, 12.0),
        "edge_margin_mm": R_SMALL_CUP + 1.0,
        "hollow": True,
        "mu_static": (0.3, 0.8),
        "features": ("color_blob", "dark_blob"),
        "narrowed": [
            {
                "what": "footprint y",
                "asked": "5–20 mm",
                "drawn": "8–20 mm (cylinders Ø8–20 mm)",
                "why": "the Ø6 mm small cup (SMC ZP06) with 1 mm to every edge of its face "
                "needs a face 8 mm wide: a 5 mm wide part cannot take it",
            },
            {
                "what": "grasp offset of heavy parts",
                "asked": "up to 12 mm off the centre of mass, 1–20 g",
                "drawn": "up to 12 mm, and m g d ≤ "
                f"{hg.SEAL_PEEL_LIMIT:g} F r (F r the cup's seal moment): "
                f"≤ {peel_offset_mm('small_suction', 20.0):.1f} mm at 20 g",
                "why": "the Ø6 mm cup's seal holds a moment of F r = 4.1 mN m; the three parts of "
                "seeds 3, 13000 and 15000 loading it with 0.47–0.55 of that by weight peeled "
                "off in the transfer, one even moved at 1.4 m/s²; of the 89 at or below 0.40, "
                "none did",
            },
            {
                "what": "suction spot on a box with a step",
                "asked": "anywhere on the flat top",
                "drawn": "on the highest face, or on the lower face ≥ "
                f"{SMALL_STRIP_CLEARANCE:g} mm along x from the raised end",
                "why": "finger 3 lies across the part (along +y, grasp yaw -90°), 24 mm wide, "
                "12 mm above the small cup's lip (resin_part_1cm.yaml: its boss 13 mm from the "
                "spot)",
            },
        ],
    },
    "pinch_2": {
        "shapes": ("block", "hollow", "pocketed"),
        "grasp_width_mm": (20.0, 60.0),
        "face_length_mm": (24.0, 80.0),
        "face_height_mm": (10.0, 40.0),
        "footprint_x_mm": (24.0, 80.0),
        "footprint_y_mm": (20.0, 60.0),
        "height_mm": (15.0, 40.0),
        "mass_g": (5.0, 100.0),
        "com_offset_mm": (0.0, 8.0),
        "hollow": True,
        "mu_static": (0.3, 0.8),
        "features": ("color_blob", "dark_blob"),
        "narrowed": [
            {
                "what": "pinched faces (2-finger pinch)",
                "asked": "any (the issue gives width and mass only)",
                "drawn": "10–40 mm tall, no boards",
                "why": "two pads facing each other hold a part about the line between them; "
                "on a 2–3.6 mm board edge their contact cannot stop the board pivoting on "
                "that line (generalize --method pinch_2 --parts 8 --seed 1000: of the 5 "
                "boards with 2.0–5.4 mm faces, 3 dropped in the lift, 'finger 1 has no grip', "
                "and 2 landed 1.6 and 2.4 mm off; the three blocks with 12–35 mm faces were "
                "held). Thin boards are the 3-finger pinch's",
            },
        ],
    },
    "pinch_3": {
        "shapes": ("block", "hollow", "pocketed", "board"),
        "grasp_width_mm": (20.0, 80.0),
        "face_length_mm": (52.0, 80.0),
        "face_height_mm": (2.0, 40.0),
        "footprint_x_mm": (52.0, 80.0),
        "footprint_y_mm": (20.0, 80.0),
        "height_mm": (15.0, 40.0),
        "mass_g": (10.0, 310.0),
        "com_offset_mm": (0.0, 8.0),
        "hollow": True,
        "mu_static": (0.3, 0.8),
        "features": ("color_blob", "dark_blob"),
        "narrowed": [
            {
                "what": "pinched face length",
                "asked": "40–80 mm",
                "drawn": "52–80 mm",
                "why": "fingers 1 and 2 close side by side 26 mm either side of finger 3 "
                "(hand_geometry: the hinge radius times sin 60°): on a face shorter than 52 mm "
                "their cups' centres are off its ends and each bears on less than half its "
                "lip (brass_block.yaml: even at 52 and 60 mm their partial contact let the "
                "grip regulation drift the block)",
            },
        ],
    },
}


def _check_envelope() -> None:
    """The pinch widths must be ones the loader accepts (``GRASP_WIDTH_RANGE``)."""
    lo, hi = (1e3 * v for v in GRASP_WIDTH_RANGE)
    for method in ("pinch_2", "pinch_3"):
        w_lo, w_hi = ENVELOPE[method]["grasp_width_mm"]
        if not lo <= w_lo <= w_hi <= hi:  # pragma: no cover - a slip in ENVELOPE
            raise AssertionError(f"{method}: grasp widths {w_lo}..{w_hi} mm outside {lo}..{hi}")


_check_envelope()

#: A generated part's shape, as its description names it.
SHAPE_SINGULAR = {
    "box": "box",
    "box_boss": "box with a boss",
    "box_step": "box with a step",
    "cylinder": "upright cylinder",
}
#: Shape names as the table prints them.
SHAPE_NAMES = {
    "box": "boxes",
    "box_boss": "boxes with a boss",
    "box_step": "boxes with a step",
    "cylinder": "upright cylinders",
    "block": "blocks (on standoffs when thin)",
    "hollow": "hollow tubes and channels",
    "pocketed": "pocketed blocks",
    "board": "boards on standoffs with components",
}


# --- pinch: the hand's reach, derived from its dimensions ------------------------------------


@functools.cache
def pinch_hand(method: str) -> dict:
    """How the method's shipped task pinches, read from it (phases/tasks/<method>.yaml): the
    fingers' spreads and each pad's push-in at the close's set-point ``f_fng_ref`` (at a
    squeeze of 1), the pinching fingers, their flex on the way down (the task's first hand
    command) and the pads' height above the grasp point at the end of the descent [mm]."""
    task = _task(method)
    phases = [p for _name, p in task.phases]
    k = next(i for i, p in enumerate(phases) if any(v > 0 for v in p.f_fng_ref))
    close = phases[k]
    opening = next(p for p in phases if p.q_d is not None)
    push = tuple(float(v) for v in close.f_fng_ref)
    fingers = tuple(i for i in range(hg.NUM_FINGERS) if push[i] > 0)
    return {
        "spread": (float(close.q_d[0]), float(close.q_d[2]), float(close.q_d[4])),
        "push": push,
        "fingers": fingers,
        "open_flex": float(opening.q_d[2 * fingers[0] + 1]),
        "descent_mm": abs(float(phases[k - 1].offset[2])) * 1e3,
    }


@functools.cache
def _task(method: str):
    return load_task(paths.task_file(method))


def pinch_squeeze(method: str, mass_kg: float, mu_dynamic: float) -> float:
    """The multiple of the task's squeeze that kits a part (``trial.grip_scale``'s rule for a
    part file without ``grip_scale``: ``controller/handling.py``); the pads push in as much more."""
    return squeeze_scale(_task(method), mass_kg, mu_dynamic)


def _lip(i: int, spread: float, flex: float, push: float = 0.0):
    """(lip centre [m], R_PC) of finger i's large cup, pushed in by ``push``, in the palm frame."""
    R, p = hg.cup_pose_in_palm(i, 0, spread, flex)
    return p + R[:, 2] * (hg.CUP_HEIGHT[0] - push), R


def _pushes(method: str, squeeze: float) -> tuple:
    return tuple(squeeze * v for v in pinch_hand(method)["push"])


def _pinch_width(method: str, flex: float, squeeze: float) -> float:
    """The distance [m] between the opposing pads' lips, pushed in by ``squeeze`` times the
    close's set-point (0: not pushed), at this flex of every finger."""
    spread, push = pinch_hand(method)["spread"], _pushes(method, squeeze)
    lips = [_lip(i, spread[i], flex, push[i])[0] for i in range(hg.NUM_FINGERS)]
    if method == "pinch_3":  # 1 and 2 side by side along y_P, opposing 3 along x_P
        return float(lips[0][0] - lips[2][0])
    return float(abs(lips[0][1] - lips[1][1]))  # 1 and 2 face to face along y_P


def pinch_contact_flex(method: str, width_mm: float, squeeze: float = 1.0) -> float:
    """The fingers' flex [rad] when their pads, pushed in by the close's set-point times
    ``squeeze``, meet faces ``width_mm`` apart (the width decreases as the fingers close)."""
    return _contact_flex(method, round(width_mm, 2), round(squeeze, 3))


@functools.cache
def _contact_flex(method: str, width_mm: float, squeeze: float) -> float:
    lo, hi = math.radians(-80.0), math.radians(10.0)
    w = width_mm * 1e-3
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if _pinch_width(method, mid, squeeze) > w:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _finger_points(i: int, spread: float, flex: float) -> np.ndarray:
    """Points of finger i's body (a box) in the palm frame, every ~1 mm along it."""
    R = hg.finger_rotation(i, spread, flex)
    h = hg.hinge_position(i)
    t, w, n = hg.FINGER_THICKNESS / 2, hg.FINGER_WIDTH / 2, 71
    local = np.array(
        [
            [sx * t, sy * w, s * hg.FINGER_LENGTH]
            for sx in (-1.0, 1.0)
            for sy in (-1.0, 0.0, 1.0)
            for s in np.linspace(0.0, 1.0, n)
        ]
    )
    return h + local @ R.T


def _cup_points(i: int, j: int, spread: float, flex: float, push: float) -> np.ndarray:
    """Points of cup j's body (a cylinder from the finger's face to its lip, pushed in)."""
    R, p = hg.cup_pose_in_palm(i, j, spread, flex)
    r, length = hg.CUP_RADIUS[j], hg.CUP_HEIGHT[j] - push
    ang = np.linspace(0.0, 2 * math.pi, 48, endpoint=False)
    local = np.array(
        [[r * math.cos(a), r * math.sin(a), z] for a in ang for z in np.linspace(0, length, 7)]
    )
    return p + local @ R.T


def pinch_reach_below(method: str, width_mm: float, squeeze: float = 1.0) -> float:
    """How far [mm] the pinching fingers reach below their pads' centres (the fingertips, the
    large cups' rims) when they pinch faces ``width_mm`` apart at ``squeeze``."""
    return _reach_below(method, round(width_mm, 2), round(squeeze, 3))


@functools.cache
def _reach_below(method: str, width_mm: float, squeeze: float) -> float:
    flex = pinch_contact_flex(method, width_mm, squeeze)
    spread, push = pinch_hand(method)["spread"], _pushes(method, squeeze)
    reach = 0.0
    for i in pinch_hand(method)["fingers"]:
        lip, _ = _lip(i, spread[i], flex, push[i])
        pts = np.vstack(
            [_finger_points(i, spread[i], flex), _cup_points(i, 0, spread[i], flex, push[i])]
        )
        reach = max(reach, float(np.max(pts[:, 2] - lip[2])))  # +z_P is down at the pick
    return reach * 1e3


def _clear_above(method: str, flex: float, push, gap_mm: float) -> float:
    """The lowest height [mm] above the large cups' lips (pushed in by ``push``) of the finger
    bodies' and small cups' points more than ``gap_mm`` beyond the lips towards the part."""
    spread = pinch_hand(method)["spread"]
    clear = math.inf
    for i in pinch_hand(method)["fingers"]:
        lip, R = _lip(i, spread[i], flex, push[i])
        n = np.array([R[0, 2], R[1, 2], 0.0])
        n /= np.linalg.norm(n)  # horizontal, into the part
        pts = np.vstack(
            [_finger_points(i, spread[i], flex), _cup_points(i, 1, spread[i], flex, 0.0)]
        )
        inside = (pts - lip) @ n > gap_mm * 1e-3
        if inside.any():
            clear = min(clear, float(np.min(lip[2] - pts[inside, 2])) * 1e3)
    return clear


def pinch_clear_above(method: str, width_mm: float, squeeze: float = 1.0) -> float:
    """How high [mm] above the pads' centres a pinched face may reach before a finger's body or
    its small cup (30 mm up the finger) enters the face's plane: at the contact (faces
    ``width_mm`` apart, pads pushed in at ``squeeze``; the fingers meet the faces tilted by
    their flex, tips out, roots in), and on the way down, the fingers opened as the task opens
    them, the pads at the descent's height above the grasp (:func:`pinch_hand`)."""
    return _clear(method, round(width_mm, 2), round(squeeze, 3))


@functools.cache
def _clear(method: str, width_mm: float, squeeze: float) -> float:
    flex = pinch_contact_flex(method, width_mm, squeeze)
    contact = _clear_above(method, flex, _pushes(method, squeeze), 0.0)
    hand = pinch_hand(method)
    gap = (_pinch_width(method, hand["open_flex"], 0.0) * 1e3 - width_mm) / 2
    descent = _clear_above(method, hand["open_flex"], _pushes(method, 0.0), gap)
    return min(contact, descent + hand["descent_mm"])


def pinch_min_grasp_height(method: str, width_mm: float, squeeze: float = 1.0) -> float:
    """The lowest pinch height [mm] whose fingertips and cup rims clear the guide's walls."""
    return GUIDE_WALL_HEIGHT + WALL_CLEARANCE + pinch_reach_below(method, width_mm, squeeze)


def pinch_grasp_height(
    method: str, width_mm: float, face_height_mm: float, squeeze: float = 1.0
) -> tuple[float, float]:
    """The derived pinch rule: ``(grasp height, standoff height)`` [mm] for a pinched body
    ``face_height_mm`` tall, faces ``width_mm`` apart, pinched at ``squeeze``
    (:func:`pinch_squeeze`).

    * The pads' centres at least :func:`pinch_min_grasp_height` above the floor, so that the
      fingertips pass over the guide's 6 mm walls when the part touches down beside them.
    * A body at least that plus :data:`PINCH_TOP_MARGIN` tall stands on its floor and is pinched
      there, or higher if its faces reach above what the fingers clear
      (:func:`pinch_clear_above`); a thinner one stands on standoffs that put its mid-height at
      that height (a board, as the PCB: the grasp at its mid-thickness).
    """
    z_min = math.ceil(pinch_min_grasp_height(method, width_mm, squeeze) * 10) / 10
    if face_height_mm >= z_min + PINCH_TOP_MARGIN:
        above = pinch_clear_above(method, width_mm, squeeze) - PINCH_ABOVE_MARGIN
        return max(z_min, math.ceil((face_height_mm - above) * 10) / 10), 0.0
    standoff = math.ceil(round((z_min - face_height_mm / 2) * 10, 6)) / 10
    return standoff + face_height_mm / 2, standoff


def pinch_holds_thin_edge(
    method: str, width_mm: float, mu_dynamic: float, squeeze: float = 1.0
) -> bool:
    """Whether a pinched face whose top is within a cup radius above the pads' centres is held:
    the lips meet it tilted by the flex and their upper rims bear on its top edge, squeezing it
    out downwards unless tan(flex) < the pad–part friction (Drake's combination of the dynamic
    coefficients, which SAP uses; pcb.yaml: at 80 mm, flex -36°, the board was squeezed out)."""
    flex = pinch_contact_flex(method, width_mm, squeeze)
    return math.tan(abs(flex)) < pad_part_friction(mu_dynamic)


# --- mass properties (mm, unit density) ----------------------------------------------------


def _prim(shape: str, size, centre, colour) -> dict:
    """A primitive in mm: a box ``size = [x, y, z]`` or a z-cylinder ``[radius, length]``."""
    return {"shape": shape, "size": list(size), "centre": list(centre), "color": tuple(colour)}


def _box(x0, x1, y0, y1, z0, z1, colour) -> dict:
    return _prim(
        "box", [x1 - x0, y1 - y0, z1 - z0], [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2], colour
    )


def _cylinder(cx, cy, radius, z0, z1, colour) -> dict:
    return _prim("cylinder", [radius, z1 - z0], [cx, cy, (z0 + z1) / 2], colour)


def _element(p: dict) -> tuple[float, np.ndarray, np.ndarray]:
    """(volume, centroid, inertia about the centroid at unit density) of a primitive."""
    c = np.asarray(p["centre"], float)
    if p["shape"] == "box":
        x, y, z = p["size"]
        v = x * y * z
        inertia = v / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
    else:
        r, length = p["size"]
        v = math.pi * r * r * length
        i_xy = v * (3 * r * r + length * length) / 12
        inertia = np.diag([i_xy, i_xy, v * r * r / 2])
    return v, c, inertia


def mass_properties(prims, signs=None) -> tuple[float, np.ndarray, np.ndarray]:
    """(volume mm³, centroid mm, inertia about the centroid mm⁵) of primitives at unit density;
    ``signs`` (±1 each) subtracts volumes (a tube: a cylinder minus its bore)."""
    signs = [1.0] * len(prims) if signs is None else signs
    volume, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
    for p, s in zip(prims, signs, strict=True):
        v, c, inertia = _element(p)
        volume += s * v
        first += s * v * c
        second += s * (inertia + v * (c @ c * np.eye(3) - np.outer(c, c)))
    com = first / volume
    return volume, com, second - volume * (com @ com * np.eye(3) - np.outer(com, com))


def _box_shell(length, width, height, t):
    """A box shell open at the bottom (top + four walls), t thick, standing on z = 0."""
    hx, hy = length / 2, width / 2
    return [
        _box(-hx, hx, -hy, hy, height - t, height, (0, 0, 0)),
        _box(-hx, -hx + t, -hy, hy, 0, height - t, (0, 0, 0)),
        _box(hx - t, hx, -hy, hy, 0, height - t, (0, 0, 0)),
        _box(-hx + t, hx - t, -hy, -hy + t, 0, height - t, (0, 0, 0)),
        _box(-hx + t, hx - t, hy - t, hy, 0, height - t, (0, 0, 0)),
    ], None


def _cylinder_shell(radius, height, t):
    """A cylindrical cup open at the bottom (top disc + tube), t thick."""
    return [
        _cylinder(0, 0, radius, height - t, height, (0, 0, 0)),
        _cylinder(0, 0, radius, 0, height - t, (0, 0, 0)),
        _cylinder(0, 0, radius - t, 0, height - t, (0, 0, 0)),
    ], [1.0, 1.0, -1.0]


def _solve_wall(build, mass_mm3: float, t_range) -> float | None:
    """The wall thickness whose shell ``build(t)`` has volume ``mass_mm3`` (bisection), or None
    if outside ``t_range``."""
    lo, hi = t_range

    def volume(t):
        prims, signs = build(t)
        return mass_properties(prims, signs)[0]

    if not volume(lo) <= mass_mm3 <= volume(hi):
        return None
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if volume(mid) < mass_mm3:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _hollow_walls(rng, build, mass_g, t_range):
    """A material and wall thickness (mm, 0.1 mm) for which ``build(t)`` weighs ``mass_g``;
    materials tried in a random order; None if none fits ``t_range``."""
    names = list(WALL_MATERIALS)
    for k in rng.permutation(len(names)):
        name = names[k]
        t = _solve_wall(build, mass_g / WALL_MATERIALS[name] * 1e6, t_range)  # g → mm³
        if t is not None:
            return name, round(t, 1)
    return None


# --- drawing helpers ----------------------------------------------------------------------


def _u(rng, lo: float, hi: float, step: float = 0.1) -> float:
    """Uniform in [lo, hi], rounded to ``step`` (and kept inside)."""
    lo_k, hi_k = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    if hi_k < lo_k:
        raise _Reject
    return round(float(rng.integers(lo_k, hi_k + 1)) * step, 6)


class _Reject(Exception):
    """The draw does not fit; draw again."""


def _grasp_in_rect(rng, x_lo, x_hi, y_lo, y_hi, com_xy, max_offset):
    """A point (0.1 mm) in the rectangle within ``max_offset`` of ``com_xy`` (rejection)."""
    for _ in range(200):
        g = np.array([_u(rng, x_lo, x_hi), _u(rng, y_lo, y_hi)])
        if np.linalg.norm(g - com_xy) <= max_offset - 0.05:
            return g
    raise _Reject


def _grasp_in_disc(rng, centre, radius, com_xy, max_offset):
    """A point (0.1 mm) within ``radius`` of ``centre`` and ``max_offset`` of ``com_xy``."""
    for _ in range(200):
        g = np.array(
            [
                _u(rng, centre[0] - radius, centre[0] + radius),
                _u(rng, centre[1] - radius, centre[1] + radius),
            ]
        )
        if np.linalg.norm(g - centre) <= radius and np.linalg.norm(g - com_xy) <= max_offset - 0.05:
            return g
    raise _Reject


def _draw_colour(rng) -> dict:
    if rng.random() < P_DARK:
        name, rgb = DARK_COLOURS[rng.integers(len(DARK_COLOURS))]
        return {"name": name, "rgb": rgb, "kind": "dark_blob", "tolerance": DARK_TOLERANCE}
    name, rgb, tol = BRIGHT_COLOURS[rng.integers(len(BRIGHT_COLOURS))]
    return {"name": name, "rgb": rgb, "kind": "color_blob", "tolerance": tol}


def _draw_contact(rng, env) -> dict:
    lo, hi = env["mu_static"]
    mu_s = _u(rng, lo, hi, 0.01)
    mu_d = round(mu_s - _u(rng, 0.05, 0.10, 0.01), 2)
    return {"mu_static": mu_s, "mu_dynamic": mu_d, "dissipation": 10.0}


def _sig(x: float, digits: int, up: bool) -> float:
    """``x`` rounded up or down to ``digits`` significant digits."""
    e = 10 ** (math.floor(math.log10(x)) - digits + 1)
    return float((math.ceil if up else math.floor)(x / e) * e)


def feature_area_limits(top_area_mm2: float) -> tuple[float, float]:
    """(min_area_px, max_area_px) for a top face of this area: as the default palm camera sees
    it from the far and the near end of VIEW_RANGE, with AREA_MARGINS (max at most the image)."""
    a = top_area_mm2 * 1e-6
    far = a * (FOCAL_PX / VIEW_RANGE[1]) ** 2
    near = a * (FOCAL_PX / VIEW_RANGE[0]) ** 2
    lo = max(_sig(AREA_MARGINS[0] * far, 2, up=False), 10.0)
    hi = min(_sig(AREA_MARGINS[1] * near, 2, up=True), float(IMAGE_PX))
    return lo, hi


def _density_class(rng, mass_g: float, volume_mm3: float, can_be_hollow: bool) -> bool:
    """Whether the part is hollow; raises _Reject if the mass cannot fit the volume."""
    rho = mass_g / volume_mm3 * 1e6  # kg/m³
    if rho > RHO_MAX:
        raise _Reject
    if rho < RHO_SOLID_MIN:
        if not can_be_hollow:
            raise _Reject
        return True
    return can_be_hollow and rng.random() < P_HOLLOW


# --- the suction methods ------------------------------------------------------------------


def _suction_part(rng, method: str, mass_g: float, colour) -> dict:
    env = ENVELOPE[method]
    large = method == "large_suction"
    margin = env["edge_margin_mm"]
    max_off = min(env["com_offset_mm"][1], peel_offset_mm(method, mass_g))
    shape = env["shapes"][rng.integers(len(env["shapes"]))]
    (x_lo, x_hi), (y_lo, y_hi) = env["footprint_x_mm"], env["footprint_y_mm"]
    h_lo, h_hi = env["height_mm"]
    c = colour["rgb"]
    out = {"shape": shape, "explicit": None}
    if shape == "cylinder":
        d = _u(rng, max(x_lo, y_lo), min(x_hi, y_hi))
        h = _u(rng, h_lo, h_hi)
        r = d / 2
        prims = [_cylinder(0, 0, r, 0, h, c)]
        hollow = _density_class(rng, mass_g, mass_properties(prims)[0], True)
        if hollow:
            walls = _hollow_walls(
                rng, lambda t: _cylinder_shell(r, h, t), mass_g, _shell_range(d, d, h, "suction")
            )
            if walls is None:
                raise _Reject
            out["explicit"] = (walls, mass_properties(*_cylinder_shell(r, h, walls[1])))
        com = np.zeros(2)
        g = _grasp_in_disc(rng, np.zeros(2), r - margin, com, max_off)
        out.update(prims=prims, grasp=(g[0], g[1], h), dims=(d, d, h), top_area=math.pi * r * r)
        return out
    length = _u(rng, x_lo, x_hi)
    width = _u(rng, y_lo, min(y_hi, length))
    h = _u(rng, h_lo, h_hi)
    hx, hy = length / 2, width / 2
    out.update(dims=(length, width, h), top_area=length * width)
    if shape == "box":
        prims = [_box(-hx, hx, -hy, hy, 0, h, c)]
        hollow = _density_class(rng, mass_g, mass_properties(prims)[0], True)
        if hollow:
            walls = _hollow_walls(
                rng,
                lambda t: _box_shell(length, width, h, t),
                mass_g,
                _shell_range(length, width, h, "suction"),
            )
            if walls is None:
                raise _Reject
            out["explicit"] = (walls, mass_properties(*_box_shell(length, width, h, walls[1])))
        g = _grasp_in_rect(
            rng, -hx + margin, hx - margin, -hy + margin, hy - margin, np.zeros(2), max_off
        )
        out.update(prims=prims, grasp=(g[0], g[1], h))
        return out
    # A base box and a raised part on its top; the grasp on the raised top (the highest face),
    # or, for a step, on the lower face clear of the raised part (beyond the finger).
    base_h = _u(rng, 2.0 if not large else 3.0, h - 1.0 if not large else h - 2.0)
    base = _box(-hx, hx, -hy, hy, 0, base_h, c)
    if shape == "box_boss":  # large suction only: a round or square boss, the grasp on it
        size = _u(rng, 2 * margin, min(length, width, 50.0) - 4.0)
        bx = _u(rng, -hx + size / 2 + 2.0, hx - size / 2 - 2.0)
        by = _u(rng, -hy + size / 2 + 2.0, hy - size / 2 - 2.0)
        round_boss = bool(rng.random() < 0.5)
        boss = (
            _cylinder(bx, by, size / 2, base_h, h, c)
            if round_boss
            else _box(bx - size / 2, bx + size / 2, by - size / 2, by + size / 2, base_h, h, c)
        )
        prims = [base, boss]
        _density_class(rng, mass_g, mass_properties(prims)[0], False)
        com = mass_properties(prims)[1][:2]
        inner = size / 2 - margin
        if round_boss:
            g = _grasp_in_disc(rng, np.array([bx, by]), inner, com, max_off)
        else:
            g = _grasp_in_rect(rng, bx - inner, bx + inner, by - inner, by + inner, com, max_off)
        out.update(
            prims=prims, grasp=(g[0], g[1], h), shape_detail=("round" if round_boss else "square")
        )
        return out
    # box_step: the raised part spans the full width from one x end.
    on_top = bool(rng.random() < 0.5)
    if large and not on_top and base_h < LARGE_MIN_FACE_HEIGHT:
        raise _Reject  # the lower face too low to suck (LARGE_MIN_FACE_HEIGHT)
    clearance = LARGE_TIP_CLEARANCE if large else SMALL_STRIP_CLEARANCE
    if on_top:
        step = _u(rng, 2 * margin, length - 4.0)
    else:
        step = _u(rng, 4.0, length - clearance - margin)
    # Large suction: the finger's tip points to -x_G = -x_P, so a raised part the grasp is not on
    # lies at the -x end; small suction (finger across x): either end.
    sign = -1.0 if (large and not on_top) else (1.0 if rng.random() < 0.5 else -1.0)
    if sign > 0:
        x0, x1 = hx - step, hx
    else:
        x0, x1 = -hx, -hx + step
    raised = _box(x0, x1, -hy, hy, base_h, h, c)
    prims = [base, raised]
    _density_class(rng, mass_g, mass_properties(prims)[0], False)
    com = mass_properties(prims)[1][:2]
    if on_top:
        gx = (x0 + margin, x1 - margin)
        gz = h
    elif sign > 0:
        gx = (-hx + margin, x0 - clearance)
        gz = base_h
    else:
        gx = (x1 + clearance, hx - margin)
        gz = base_h
    g = _grasp_in_rect(rng, gx[0], gx[1], -hy + margin, hy - margin, com, max_off)
    out.update(
        prims=prims,
        grasp=(g[0], g[1], gz),
        shape_detail=("on the step" if on_top else "below the step"),
    )
    return out


def _shell_range(x, y, h, kind):
    lo, hi = SHELL_WALL_RANGE[kind]
    return lo, min(hi, min(x, y, h) / 4)


# --- the pinch methods --------------------------------------------------------------------


def _pinch_part(rng, method: str, mass_g: float, colour, contact) -> dict:
    env = ENVELOPE[method]
    c = colour["rgb"]
    max_off = env["com_offset_mm"][1]
    shape = env["shapes"][rng.integers(len(env["shapes"]))]
    w = _u(rng, *env["grasp_width_mm"])
    lf = _u(rng, *env["face_length_mm"])
    t_lo, t_hi = env["face_height_mm"]
    if shape == "board":
        t = _u(rng, t_lo, 6.0)
    elif shape == "block":
        t = _u(rng, max(6.0, t_lo), t_hi)
    else:  # hollow, pocketed: room for walls and a void
        t = _u(rng, max(10.0, t_lo), t_hi)
    squeeze = pinch_squeeze(method, mass_g * 1e-3, contact["mu_dynamic"])
    z_g, s = pinch_grasp_height(method, w, t, squeeze)
    top = s + t
    if top - z_g < R_LARGE_CUP and not pinch_holds_thin_edge(
        method, w, contact["mu_dynamic"], squeeze
    ):
        raise _Reject
    # Local frame: a along the pinched faces, c across them (the closing axis), z up.
    ha, hc = lf / 2, w / 2
    prims: list[dict] = []
    feet = []
    if s > 0:  # standoffs (a board) or feet (a thin block) flush at the corners
        r_so = _u(rng, 2.5, 4.0)
        colour_so = STANDOFF_COLOUR if shape == "board" else c
        for sa in (-1, 1):
            for sc in (-1, 1):
                feet.append(_cylinder(sa * (ha - r_so), sc * (hc - r_so), r_so, 0, s, colour_so))
    detail = ""
    if shape == "board":
        prims = [_box(-ha, ha, -hc, hc, s, top, c)]
        prims += _components(rng, ha, hc, top, pinch_clear_above(method, w, squeeze) - t / 2 - 1.0)
        n = len(prims) - 1
        detail = f"{n} component{'' if n == 1 else 's'}"
        _density_class(rng, mass_g, mass_properties(prims + feet)[0], False)
    else:
        solid = [_box(-ha, ha, -hc, hc, s, top, c)]
        if shape == "pocketed":
            prims = _pocketed(rng, ha, hc, s, top, c)
            detail = "pocketed"
            _density_class(rng, mass_g, mass_properties(prims + feet)[0], False)
        elif shape == "hollow" or _density_class(
            rng, mass_g, mass_properties(solid + feet)[0], True
        ):
            kind = "tube" if (t >= 8.0 and rng.random() < 0.5) else "channel"

            def build(tw, kind=kind):
                return _pinch_shell(kind, ha, hc, s, top, tw, c) + feet, None

            walls = _hollow_walls(rng, build, mass_g, _shell_range(w, w, t, "pinch"))
            if walls is None:
                raise _Reject
            tw = walls[1]  # 0.1 mm: the mass stays as drawn, the density moves a little
            prims = _pinch_shell(kind, ha, hc, s, top, tw, c)
            detail = f"{kind}, {walls[0]} walls {tw:.1f} mm"
        else:
            prims = solid
            detail = "solid"
    prims = prims + feet
    com = mass_properties(prims)[1]
    # The grasp: between the faces (c = 0), anywhere along them that keeps the pads on them,
    # within the envelope's offset of the COM.
    if method == "pinch_3":
        a_lim = ha - _pair_offset_mm()
    else:
        a_lim = ha - R_LARGE_CUP - 2.0
    if abs(com[1]) > max_off - 0.1:
        raise _Reject
    reach = math.sqrt((max_off - 0.1) ** 2 - com[1] ** 2)
    a_g = _u(rng, max(-a_lim, com[0] - reach), min(a_lim, com[0] + reach))
    return {
        "shape": shape,
        "prims": prims,
        "grasp_local": (a_g, 0.0, z_g),
        "w": w,
        "lf": lf,
        "t": t,
        "standoff": s,
        "squeeze": squeeze,
        "detail": detail,
        "top_area": lf * w,
    }


@functools.cache
def _pair_offset_mm() -> float:
    """How far [mm] fingers 1 and 2 sit either side of finger 3 in the 3-finger pinch."""
    lip, _ = _lip(0, pinch_hand("pinch_3")["spread"][0], 0.0)
    return float(abs(lip[1])) * 1e3


def _pinch_shell(kind, ha, hc, s, top, tw, c) -> list[dict]:
    """A tube (floor, roof and the two pinched walls, open at the a ends) or a channel (floor and
    the two pinched flanges, open at the top)."""
    walls = [_box(-ha, ha, -hc, hc, s, s + tw, c)]
    roof = top - tw if kind == "tube" else top
    walls += [
        _box(-ha, ha, -hc, -hc + tw, s + tw, roof, c),
        _box(-ha, ha, hc - tw, hc, s + tw, roof, c),
    ]
    if kind == "tube":
        walls.append(_box(-ha, ha, -hc, hc, top - tw, top, c))
    return walls


def _pocketed(rng, ha, hc, s, top, c) -> list[dict]:
    """A block with a pocket open at the top (and maybe at one end), anywhere off-centre, with
    walls at least 3 mm thick on the pinched faces (steel_bracket.yaml)."""
    t = top - s
    floor = _u(rng, 3.0, t - 4.0)
    c0 = _u(rng, -hc + 3.0, hc - 7.0)
    c1 = _u(rng, c0 + 4.0, hc - 3.0)
    a0 = _u(rng, -ha, ha - 6.0)
    a1 = _u(rng, a0 + 6.0, ha)
    if a0 - (-ha) < 1.0:  # open at the end, or a wall at least 1 mm thick
        a0 = -ha
    if ha - a1 < 1.0:
        a1 = ha
    if a0 == -ha and a1 == ha:
        raise _Reject
    zf = s + floor
    prims = [
        _box(-ha, ha, -hc, hc, s, zf, c),
        _box(-ha, ha, -hc, c0, zf, top, c),
        _box(-ha, ha, c1, hc, zf, top, c),
    ]
    if a0 > -ha:
        prims.append(_box(-ha, a0, c0, c1, zf, top, c))
    if a1 < ha:
        prims.append(_box(a1, ha, c0, c1, zf, top, c))
    return prims


def _components(rng, ha, hc, z0, max_height) -> list[dict]:
    """Up to five components on a board: 5 mm inside its ends, 10 mm inside its pinched edges
    (pcb.yaml), at most ``max_height`` tall (the fingers' clearance), not overlapping."""
    a_lim, c_lim = ha - 5.0, hc - 10.0
    max_height = min(10.0, max_height)
    out: list[dict] = []
    boxes = []
    if c_lim < 1.5 or max_height < 1.0:
        return out
    for _ in range(int(rng.integers(0, 6))):
        sa = _u(rng, 2.0, min(14.0, 2 * a_lim))
        sc = _u(rng, 2.0, min(14.0, 2 * c_lim))
        ca = _u(rng, -a_lim + sa / 2, a_lim - sa / 2)
        cc = _u(rng, -c_lim + sc / 2, c_lim - sc / 2)
        hgt = _u(rng, 1.0, max_height)
        lo = (ca - sa / 2 - 1.0, cc - sc / 2 - 1.0)
        hi = (ca + sa / 2 + 1.0, cc + sc / 2 + 1.0)
        if any(lo[0] < b[2] and b[0] < hi[0] and lo[1] < b[3] and b[1] < hi[1] for b in boxes):
            continue
        boxes.append((lo[0], lo[1], hi[0], hi[1]))
        colour = COMPONENT_COLOURS[rng.integers(len(COMPONENT_COLOURS))]
        if rng.random() < 0.3:
            out.append(_cylinder(ca, cc, min(sa, sc) / 2, z0, z0 + hgt, colour))
        else:
            out.append(
                _box(ca - sa / 2, ca + sa / 2, cc - sc / 2, cc + sc / 2, z0, z0 + hgt, colour)
            )
    return out


def _to_part_frame(p: dict, faces_along_x: bool) -> dict:
    """A primitive from the pinch's local (a, c, z) frame to the part frame."""
    if faces_along_x:
        return p
    q = dict(p)
    a, cc, z = p["centre"]
    q["centre"] = [cc, a, z]
    if p["shape"] == "box":
        sa, sc, sz = p["size"]
        q["size"] = [sc, sa, sz]
    return q


# --- the part file ----------------------------------------------------------------------


def _m(x_mm: float) -> float:
    return round(float(x_mm) * 1e-3, 7)


def _colour4(rgb) -> list[float]:
    return [float(round(v, 3)) for v in rgb] + [1.0]


def _yaml_prim(p: dict) -> dict:
    if p["shape"] == "box":
        size = [_m(v) for v in p["size"]]
    else:
        size = [_m(p["size"][0]), _m(p["size"][1])]
    return {
        "shape": p["shape"],
        "size": size,
        "pose": [_m(v) for v in p["centre"]] + [0.0, 0.0, 0.0],
        "color": _colour4(p["color"]),
    }


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise ValueError(f"unknown grasp method {method!r}; expected one of {', '.join(METHODS)}")


def part_name(method: str, seed: int, index: int) -> str:
    return f"gen_{method}_s{seed}_{index:03d}"


_NAME = re.compile(r"^gen_(?P<method>[a-z0-9_]+?)_s(?P<seed>\d+)_(?P<index>\d+)$")


def generate_part(method: str, seed: int, index: int) -> dict:
    """The YAML data of generated part ``index`` of family (method, seed); name
    ``f"gen_{method}_s{seed}_{index:03d}"``; deterministic: the one random generator is
    ``numpy.random.default_rng(numpy.random.SeedSequence([seed, METHOD_ID[method], index]))``."""
    _check_method(method)
    if seed < 0 or index < 0:
        raise ValueError(f"seed and index must be >= 0, got {seed}, {index}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, METHOD_ID[method], index]))
    env = ENVELOPE[method]
    contact = _draw_contact(rng, env)
    colour = _draw_colour(rng)
    mass_g = _u(rng, *env["mass_g"])
    pinch = method in ("pinch_2", "pinch_3")
    for _attempt in range(5000):
        try:
            if pinch:
                drawn = _pinch_part(rng, method, mass_g, colour, contact)
            else:
                drawn = _suction_part(rng, method, mass_g, colour)
            break
        except _Reject:
            continue
    else:  # pragma: no cover - the envelope always has room
        raise RuntimeError(f"no part of {method} fits {mass_g} g after 5000 draws")
    return _part_data(method, seed, index, env, contact, colour, mass_g, drawn)


def _part_data(method, seed, index, env, contact, colour, mass_g, drawn) -> dict:
    name = part_name(method, seed, index)
    data: dict = {"name": name}
    pinch = method in ("pinch_2", "pinch_3")
    if pinch:
        faces_along_x = drawn["lf"] >= drawn["w"]
        prims = [_to_part_frame(p, faces_along_x) for p in drawn["prims"]]
        a, cc, z = drawn["grasp_local"]
        grasp = (a, cc, z) if faces_along_x else (cc, a, z)
        yaw = 90.0 if faces_along_x else 0.0
        x, y = (drawn["lf"], drawn["w"]) if faces_along_x else (drawn["w"], drawn["lf"])
        height = max(p["centre"][2] + _half_height(p) for p in prims)
        on = f", on {drawn['standoff']:.1f} mm standoffs" if drawn["standoff"] > 0 else ""
        what = {"board": "board", "pocketed": "block"}.get(drawn["shape"], "block")
        if drawn["detail"].startswith(("tube", "channel")):
            what = "hollow block"
        desc = (
            f"generated {method} part: {what} ({drawn['detail']}{on}), {x:.1f} x {y:.1f} x "
            f"{height:.1f} mm, pinched {drawn['w']:.1f} mm across {drawn['t']:.1f} mm tall faces "
            f"{drawn['lf']:.1f} mm long, {grasp[2]:.1f} mm up, squeeze {drawn['squeeze']:.2f} "
            f"({mass_g:.1f} g, {colour['name']})"
        )
    else:
        prims = drawn["prims"]
        grasp = drawn["grasp"]
        yaw = LARGE_SUCTION_YAW if method == "large_suction" else SMALL_SUCTION_YAW
        x, y, height = drawn["dims"]
        shape = SHAPE_SINGULAR[drawn["shape"]]
        if drawn.get("shape_detail"):
            shape += f" ({drawn['shape_detail']})"
        build = "solid"
        if drawn["explicit"] is not None:
            (material, tw), _ = drawn["explicit"]
            build = f"hollow, open below: {material} shell {tw:.1f} mm"
        desc = (
            f"generated {method} part: {shape}, {x:.1f} x {y:.1f} x {height:.1f} mm, {build} "
            f"({mass_g:.1f} g, {colour['name']})"
        )
    data["description"] = desc
    data["grasp_method"] = method
    data["mass"] = round(mass_g * 1e-3, 7)
    if not pinch and drawn["explicit"] is not None:
        _, (volume, com, inertia) = drawn["explicit"]
        i_kg = inertia * (mass_g * 1e-3 / volume) * 1e-6  # mm⁵ at unit density → kg m²
        data["com"] = [_m(round(v, 2)) for v in com]
        data["inertia"] = [float(f"{v:.6g}") for v in (i_kg[0, 0], i_kg[1, 1], i_kg[2, 2])] + [
            0.0,
            0.0,
            0.0,
        ]
    data["geometry"] = [_yaml_prim(p) for p in prims]
    data["grasp_point"] = [_m(v) for v in grasp]
    data["grasp_yaw_deg"] = yaw
    if pinch:
        data["grasp_width"] = _m(drawn["w"])
    if method in SEAT_CLEARANCE:
        data["seat_clearance"] = SEAT_CLEARANCE[method]
    lo, hi = feature_area_limits(drawn["top_area"])
    data["visual_feature"] = {
        "kind": colour["kind"],
        "color_rgb": [int(round(255 * v)) for v in colour["rgb"]],
        "tolerance": float(colour["tolerance"]),
        "min_area_px": lo,
        "max_area_px": hi,
    }
    data["contact"] = dict(contact)
    return data


def _half_height(p: dict) -> float:
    return p["size"][2] / 2 if p["shape"] == "box" else p["size"][1] / 2


def write_part(data: dict, directory) -> Path:
    """Writes ``<directory>/<name>.yaml`` with ``yaml.safe_dump`` (a short comment header saying
    it was generated, with method/seed/index) and returns the path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    name = data["name"]
    m = _NAME.match(name)
    origin = (
        f"method {m['method']}, seed {m['seed']}, index {int(m['index'])}"
        if m
        else f"method {data.get('grasp_method')}"
    )
    header = (
        f"# Generated by drake_kitting.kitting.part_family ({origin}): a random part of the\n"
        "# grasp method's declared envelope (docs/part_family.md). Regenerated from the seed;\n"
        "# no per-part tuning (no task, grip_scale or place_residual).\n"
    )
    path = directory / f"{name}.yaml"
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
    path.write_text(header + body)
    return path


def generate_family(method: str, n: int, seed: int, directory) -> list[Path]:
    """Writes ``n`` part files (indices 0..n-1) and loads each through ``load_part`` (raising
    ``InputError`` if any is invalid); returns their paths. ``method`` is one of METHODS."""
    _check_method(method)
    paths = []
    for index in range(n):
        path = write_part(generate_part(method, seed, index), directory)
        load_part(path)
        paths.append(path)
    return paths


# --- the table ------------------------------------------------------------------------------


def _range(r, unit: str = "", fmt: str = "g") -> str:
    return f"{r[0]:{fmt}}–{r[1]:{fmt}}{unit}"


def envelope_table() -> str:
    """A markdown table "parts it handles" (as the paper's Figure 7): per method the shapes,
    footprint, height, mass, grasp offset, friction and features; the narrowings below it."""
    head = (
        "| grasp method | shapes | footprint x × y [mm] | height [mm] | mass [g] "
        "| grasp offset from COM [mm] | friction μs | features |\n"
        "|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    notes = []
    for method in METHODS:
        env = ENVELOPE[method]
        shapes = ", ".join(SHAPE_NAMES[s] for s in env["shapes"])
        if method in ("pinch_2", "pinch_3"):
            shapes += (
                f"; pinched {_range(env['grasp_width_mm'])} mm across faces "
                f"{_range(env['face_length_mm'])} mm long, {_range(env['face_height_mm'])} mm tall"
            )
            offset = f"≤ {env['com_offset_mm'][1]:g} (horizontal)"
        else:
            shapes += "; solid or hollow" if env["hollow"] else ""
            peel = peel_offset_mm(method, env["mass_g"][1])
            offset = (
                f"≤ {env['com_offset_mm'][1]:g} (horizontal; the spot ≥ "
                f"{env['edge_margin_mm']:g} inside its face's edges"
                + (
                    f"; m g d ≤ {hg.SEAL_PEEL_LIMIT:g} F r: ≤ {peel:.1f} at {env['mass_g'][1]:g} g)"
                    if peel < env["com_offset_mm"][1]
                    else ")"
                )
            )
        foot = f"{_range(env['footprint_x_mm'])} × {_range(env['footprint_y_mm'])}"
        rows.append(
            f"| {method} | {shapes} | {foot} | {_range(env['height_mm'])} "
            f"| {_range(env['mass_g'])} | {offset} | {_range(env['mu_static'])} "
            f"| {', '.join(env['features'])} |\n"
        )
        for n in env["narrowed"]:
            notes.append(
                f"* {method}, {n['what']}: {n['drawn']} instead of {n['asked']}: {n['why']}.\n"
            )
    text = head + "".join(rows)
    if notes:
        text += "\nNarrowed from issue 13's envelope:\n\n" + "".join(notes)
    return text


__all__ = [
    "ENVELOPE",
    "METHODS",
    "METHOD_ID",
    "envelope_table",
    "feature_area_limits",
    "generate_family",
    "generate_part",
    "mass_properties",
    "part_name",
    "pinch_clear_above",
    "pinch_contact_flex",
    "pinch_grasp_height",
    "pinch_hand",
    "pinch_holds_thin_edge",
    "pinch_min_grasp_height",
    "pinch_reach_below",
    "pinch_squeeze",
    "write_part",
]
