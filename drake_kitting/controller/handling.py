"""How hard to squeeze and how hard to accelerate a held part, from the part's data (issue 13).

The phase library is one for every part; these rules adapt its phases to a part's mass, centre
of mass, friction and grasp, so that a new part needs its data only (the pinch-axis rule is
:func:`pinch_across_seat_y`, the 3-finger place rule :func:`pinch_3_place_task`, its descent
:func:`upright_pads`, its slide's brake :func:`lift_brake_scale`).

**The corner-push rule** (suction, the place by guide contact). The library's slide into the
guide's corner pushes towards the −y wall twice as fast as towards −x, so that a part with flat
sides squares its face on that wall before it is dragged along it (the 10 cm case pushed
diagonally wedged its yaw error into the corner: 10 of 20 Monte Carlo draws seated). A part
with a round footprint (``kitting/trial.round_footprint``: one upright cylinder) has no face to
square; pressed on one wall it tips against it and the push along the wall cannot drag it, so
it is pushed along the corner's diagonal (``Task.with_diagonal_corner_push``; measured in
docs/design_notes.md, session 16). Our addition; the paper places only a box by contact.

**The risen-slide rule** (the same round parts). Pushed at its top along the floor, a part tips
over its own leading edge before it slides once μ h_p ≳ a (h_p the push's height, a its centre
of mass's distance to that edge), and a cylinder that meets one wall first then tips against it
instead of sliding along it (Monte Carlo errors start it 6-26 mm from each wall). So its
slides run 2 mm off the floor: it hangs from the cup, only
the walls touch it and only their friction resists the slide along them; it is then set back
down by the rise, the arm held still across, pushed into the corner on the floor as the library
pushes a box (from where the risen slides left it, a millimetre or two), and released
(docs/design_notes.md, session 22). Boxes keep the floor: it squares their faces on the walls;
a box that tips before it slides (``kitting/trial.tip_ratio``: μ_s h_p / a at least the rules'
``risen_tip_ratio``) is slid risen too, pushed as the library pushes a box. The rule inserts
its phases before a parameter overlay (whose values for them apply) and holds the slides' height
after it, on the overlay's values (``Task.with_risen_slide_phases``, ``Task.with_slides_risen``).

**The squeeze rule** (pinch). A pinch holds a part by friction on its two pinched faces. It
holds while

    2 μ N ≥ SF · m (g + a)

with N the squeeze on each face, μ the friction between pad and part, m the part's mass, a the
largest acceleration the arm gives it and SF a safety factor. The phase library's holding
phases squeeze N₀ = k_p · f_fng_ref on a side (eq. 4's set-point: the push-in of the side's
single finger, finger 3 in the 3-finger pinch, either finger in the 2-finger pinch), so a part
needs the multiple

    s = clip(SF · m (g + a) / (2 μ N₀), 1, S_MAX)

of it (``Task.with_grip_scale``). Held by two facing pads (the 2-finger pinch), the part can
also turn about the line between them, which only the pads' torsional friction resists: with its
centre of mass d_h along the faces and d_v below that line, it holds while

    2 μ N r_t ≥ SF · m (g |d_h| + a |d_v|)

with r_t = ⅔ r_p the torsion radius of a pad's patch (r_p the pad's radius, or the distance from
the grasp point to the face's nearer edge where that is less); s is then the larger of the two
multiples. Measured on seed 7000's 95 g part held 6 mm off and 8 mm over its centre of mass
(μ 0.29): at s = 1.05 it turned 10° about the pads in the transfer and landed 6.1 mm off; at
the rule's s = 1.79 it turned 0.1° (1.41 mm off: the step's drift in the grip, docs/
design_notes.md). μ is Drake's combination of the two materials' dynamic friction,
2 μ_part μ_pad / (μ_part + μ_pad) (SAP uses the dynamic coefficient). The paper sets grip
forces by hand per phase; this rule is our addition, so that a new part needs only its mass
and friction. A part file's ``grip_scale`` overrides it (a user's choice, not needed by any
shipped or generated part).

**The acceleration rule** (suction). A part held by one cup hangs on the cup's compliant mount:
a horizontal acceleration a of the part, whose centre of mass lies h below the lip, loads the
mount with a moment m a h, which tilts it by m a h / k_tilt (k_tilt the mount's catalogue tilt
stiffness), swings the part and can twist it in the cup. The torsion about the cup's axis,
m a d (d the centre of mass's horizontal offset from the cup), must stay below what the seal's
friction holds, μ F r (F the cup's holding force, r its radius). The holding phases' speed
limit ramps up and brakes no harder than

    a_hold = min(k_tilt θ_d / (m h),  μ F r / (SF m d))

(θ_d a design tilt of the mount, well inside its range), and no harder than the seal can
carry the part's weight and inertia without peeling: the moment on the lip, m g d from the
weight plus at most m a (d + h) from an acceleration (a lift adds to g along d, a transfer acts
at h), must stay below a fraction η (``peel_ratio``) of the seal's moment F r, so

    a_peel = (η F r − m g d) / (m (d + h)).

The lot is clipped to [A_MIN, A_MAX], and no harder than the phase's own ``a_max`` /
``d_max``. Measured on a generated 137 g box held 10 mm off its centre of mass
(docs/design_notes.md): moved at the transfer's full rate it swung 14° and turned 22° in the
cup; ramped at 6 m/s² it was seated within 0.5 mm. The peel bound, on the small cup (F r =
4.1 mN m): parts whose weight and transfer loaded the seal with 0.74 and 0.76 F r held, with
0.77 and 0.84 F r they peeled off (docs/design_notes.md, session 19), so η = 0.7. A part whose
weight alone loads it beyond ``hand_geometry.SEAL_PEEL_LIMIT`` F r peels however slowly it is
moved: the part family does not draw one.

**The push rule** (suction, the slide into the guide's corner). The slide pushes the held part
at the cup, h_p over the seat (the grasp point's height), into walls h_w tall. Pushed against a
wall, the part tips about the wall's top edge once the push's moment outweighs its weight's:

    F (h_p − h_w) > m g a

with a the horizontal distance from its centre of mass to its face on that wall. The slide
stops at f_hnd = r_d / K_fh (eq. 1), and its firm push (the axis of the larger r_d / K_fh: the
−y wall, the one that squares the part) tipped light, tall parts over the wall and left them
tipped (seed 15000's 53 g, 30 mm tall box: 4°, 2.3 mm up, placed 3.19 mm off). The library's
slide is tuned on the 10 cm case, which tips at 1.23 N; a part that tips at a smaller
F_tip = m g a / (h_p − h_w) gets the firm axis's row of K_fh times

    s = clip(F_ref / F_tip, 1, S_PUSH)

(``Task.with_corner_push_scales``), so that its push stops at F_tip / F_ref of the library's (a
round part, pushed along the diagonal by the corner-push rule, keeps both axes alike). The
other axis is judged alike against the library's push on it, F_ref times the ratio of its stop
to the firm one's (0.48 N towards −x). A part that tips below F_ref also meets the firm axis's
wall no faster than the other axis moves (40 mm/s, not 80; r_d and K_fh scaled together, the
stop kept): met at 80 mm/s, light, tall parts tipped 1.5–2° on the wall at the impact, and
tipped, their drag along it read as the other axis's stop, so the slide ended 2.3–3.2 mm short
(seed 17000's 001 and 026); a 24 g, 12 mm tall box rode onto the wall (54.6 mm off). No
axis's gain exceeds S_PUSH times the firm axis's library gain (x at 2.4×, 1.2, rang: a
10.5 g box timed out in the slide). The rule
needs no calibration of f_hnd in newtons, only this ratio. F_ref = 1.2 N leaves the case at the
library's push: the push must also beat the drag of the part along the other wall (the case's
reads f_hnd y 0.10–0.13 against the library's stop at 0.2), and with F_ref = 2 N (the case at
1.63×, stop 0.12) the case's Monte Carlo (seed 0, 20 draws) seated 19, one 8.3 mm short. A
lighter part drags lighter. r_d (the free and the drag speed) is unchanged, so ε_arm still judges
the end of the motion: slowing the slide instead (r_d halved, a push as light but slower)
seated 1 of 8 failures. S_PUSH bounds the force loop's gain: every part's y gain at 4× (no rule)
timed out 5 of seed 15000's 50 parts and lost 2 seals that the library seats, and an 11 g box
at 4× landed 1.17 mm off (0.31 at 2.5×); the slow axis (x) made firmer too rang (K_fh 2.0: a
0.44 s limit cycle, the slide timed out) or made the failures worse. Our addition; the paper
pushes its box at fixed gains.

**The lift-brake rule** (3-finger pinch, the low place's slide along the wall). The slide
along the side wall (``slide_along_guide_side_pinch_3``, of the low place's two tasks) pushes
the part at the pads, h_p over the seat, along the wall across the pinch axis into the other
wall. That wall meets the part's standoffs or feet below its 6 mm top, and the push's moment
F (h_p − h_c) about that contact (h_c ≤ h_w) rolls the part about the pinch axis, which the
pads do not sense: the roll lifts its centre and the hand (the slide's z yields), read as
f_hnd z. Eq. (1)'s force term on the slide's axis, v_y = r_d,y + K_fh,yy f_y + K_fh,yz f_z,
stops the push at the lift reading f_z* = |r_d,y| / K_fh,yz (the brake): the firmer the brake,
the sooner the roll stops the push (seed 17000's 009 with the slowdown descent: at the library's
0.1 rolled 6.6° and 7 mm up the wall, f_z 0.44 < f_z* 0.5; at 0.2 seated). But f_z is eq.
(6)'s vertical share of the pads' push-in, and every push-in along the pinch axis has that
share: the slide also holds
the part δ = |r_d,x| / K_xa,x = 0.5 mm into the wall across the pinch axis, which the pads read
as f_x,hold ≈ k_p δ cos φ / 2 and as

    f_z,hold ≈ k_p δ sin|φ| / 2

(φ the fingers' flex at contact: the pads' normals tilt with it; one cup on one face, two on
the other, averaged over the six), present through the whole free slide. The push then runs at
|r_d,y| − K_fh,yz f_z,hold, and below ε_arm the goal judgement reads it as rest: the PCB
(φ = −29.6°, f_x 0.31 and f_z 0.15 read) at K_fh,yz 0.2 slid at 20 mm/s against ε_arm 30 and the
slide ended 7 mm short of the wall (docs/design_notes.md, session 21). Both sides of the brake
scale with sin|φ|: the lift of a roll is read through the same vertical share as the hold. So
the rule keeps the brake per newton of vertical load on the pads, K_fh,yz sin|φ|, at the
library's at the reference flex φ_ref (just below the PCB's, on which the library's 0.1 is
tuned, so the PCB keeps it): the slide's brake row times

    s = clip(sin φ_ref / sin|φ|, 1, S_BRAKE)

(``Task.with_lift_brake_scale``; s > 1 exactly where the upright-descent rule swaps the
descent, :func:`upright_pads`). A narrow pinch, whose pads stand nearly upright (23-29 mm:
sin|φ| 0.10-0.16), reads the roll's lift and the hold 3-5 times less than the PCB: it gets the
firmer brake, and its free slide stays as far above ε_arm as the PCB's. S_BRAKE = 2 (0.2, the
brake measured on seeds 15000 and 17000; a firmer one is not measured) bounds the loop's gain.
A part pinched as wide as the PCB keeps the library's brake, and with it the roll the
wall may give it at the Experiment-2 errors (seed 17000's 009, 73 mm: docs/design_notes.md).
Only the low place's slide is adapted: the risen place's (``pinch_3``) keeps the library's.
Our addition; the paper's K_fh is set per phase by hand.
"""

from __future__ import annotations

import math

from drake_kitting.config.params import HandlingRules
from drake_kitting.robot import hand_geometry as hg

GRAVITY = 9.81
#: The rules' constants (``config/params.py: HandlingRules``; an overlay's ``rules:`` changes
#: them). The squeeze rule designs for the largest acceleration of a held part [m/s²]: the pinch
#: test lifts the PCB at 5 m/s² (tests/test_pinch.py); a safety factor on the friction the
#: squeeze must hold; the hand's largest squeeze as a multiple of the library's (the pads'
#: push-in range). The acceleration rule's design tilt of a cup's mount [rad] (its range is
#: ±0.35) and its limits [m/s²]: the slowest it asks for, and "no limit" for parts whose centre
#: of mass sits right under the cup.
RULES = HandlingRules()
DESIGN_ACCELERATION = RULES.design_acceleration
SAFETY_FACTOR = RULES.safety_factor
MAX_SCALE = RULES.max_scale
DESIGN_TILT = RULES.design_tilt
A_MIN, A_MAX = RULES.a_min, RULES.a_max
#: The push rule's design tipping force [N] (just below the 10 cm case's 0.10 kg · g · 30 mm /
#: 24 mm = 1.23 N: the case keeps the library's push) and its largest multiple of the slide's
#: firm-axis force gain.
PUSH_TIP_FORCE = RULES.push_tip_force
PUSH_MAX_SCALE = RULES.push_max_scale
#: The lift-brake rule's reference flex [rad] (just below the PCB's −29.6°: the PCB keeps the
#: library's brake) and its largest multiple of the library's brake.
LIFT_BRAKE_FLEX = RULES.lift_brake_flex
LIFT_BRAKE_MAX_SCALE = RULES.lift_brake_max_scale
#: The 3-finger low place's task (:func:`pinch_3_place_task`), whose descent the upright-descent
#: rule and whose slide along the wall the lift-brake rule adapt.
LOW_PLACE_TASK = "pinch_3_wall_by_wall"
#: The upright-descent rule (:func:`upright_pads`): the low place's descent, read by the pads'
#: push-in only, and the library's phase that replaces it (phases/library.yaml).
LOW_PLACE_DESCENT = "descend_to_guide_bottom_by_push_pinch_3"
UPRIGHT_DESCENT = "descend_to_guide_bottom_by_slowdown_pinch_3"
#: The risen-slide rule (the module's docstring): the library's phases that lift a round part
#: off the seat's floor before its slides into the corner, and set it down and seat it after.
RISEN_SLIDE_RISE = "rise_off_guide_bottom_large_cup"
RISEN_SLIDE_AFTER = ("set_down_in_guide_corner_large_cup", "seat_in_guide_corner_large_cup")


def pad_part_friction(mu_part: float, mu_pad: float = hg.PAD_FRICTION) -> float:
    """Drake's combined friction of two surfaces: 2 μ₁ μ₂ / (μ₁ + μ₂)."""
    return 2.0 * mu_part * mu_pad / (mu_part + mu_pad)


def library_squeeze(task) -> float:
    """N₀ [N]: the squeeze on a side in the task's holding phases (the largest f_fng_ref, which is
    the push-in of a side's single finger, times k_p); 0 if no phase holds a grip."""
    return hg.PUSH_STIFFNESS * max((max(p.f_fng_ref) for _, p in task.phases), default=0.0)


def squeeze_scale(
    task,
    mass: float,
    mu_part: float,
    rules: HandlingRules = RULES,
    torsion: tuple[float, float, float] | None = None,
) -> float:
    """s, the multiple of the task's squeeze a part of ``mass`` [kg] and dynamic friction
    ``mu_part`` needs (the module's rule, with ``rules``' constants); 1 for a task that holds
    no grip. ``torsion`` = (d_h, d_v, r_p) [m] for a part held by two facing pads: its centre of
    mass along the faces and below the pads' line, and the pads' patch radius."""
    n0 = library_squeeze(task)
    if n0 <= 0.0:
        return 1.0
    mu = pad_part_friction(mu_part)
    need = rules.safety_factor * mass * (GRAVITY + rules.design_acceleration)
    s = need / (2.0 * mu * n0)
    if torsion is not None:
        d_h, d_v, r_p = torsion
        moment = mass * (GRAVITY * abs(d_h) + rules.design_acceleration * abs(d_v))
        if r_p > 0.0:
            s = max(s, rules.safety_factor * moment / (2.0 * mu * n0 * (2.0 / 3.0) * r_p))
    return min(max(s, 1.0), rules.max_scale)


def hold_acceleration(
    mass: float,
    com_below_lip: float,
    com_offset: float,
    mu_part: float,
    cup: int,
    rules: HandlingRules = RULES,
) -> float:
    """a_hold [m/s²], the acceleration rule for a part of ``mass`` [kg] held by cup ``cup`` (0
    large, 1 small) with its centre of mass ``com_below_lip`` [m] below the lip and
    ``com_offset`` [m] off the cup's axis (the module's rule, with ``rules``' constants)."""
    limits = [rules.a_max]
    if com_below_lip > 0.0:
        limits.append(hg.TILT_STIFFNESS * rules.design_tilt / (mass * com_below_lip))
    if com_offset > 0.0:
        seal = hg.CUP_HOLD_FORCE[cup] * hg.CUP_RADIUS[cup]  # F r
        torsion = pad_part_friction(mu_part) * seal
        limits.append(torsion / (rules.safety_factor * mass * com_offset))
        spare = rules.peel_ratio * seal - mass * GRAVITY * com_offset
        limits.append(spare / (mass * (com_offset + max(com_below_lip, 0.0))))
    return max(rules.a_min, min(limits))


def tip_force(mass: float, lever: float, push_height: float, wall_height: float) -> float:
    """F_tip [N], the push at ``push_height`` [m] over the seat that tips a part of ``mass``
    [kg] over a wall ``wall_height`` [m] tall, its centre of mass ``lever`` [m] from its face
    on the wall (the push rule); inf for a push at or below the wall's top."""
    rise = push_height - wall_height
    if rise <= 0.0:
        return math.inf
    return mass * GRAVITY * max(lever, 0.0) / rise


def corner_push_scale(
    mass: float,
    lever: float,
    push_height: float,
    wall_height: float,
    rules: HandlingRules = RULES,
    reference: float | None = None,
) -> float:
    """s, the multiple of a slide axis's force gain K_fh for a part of ``mass`` [kg] pushed at
    ``push_height`` [m] into a wall ``wall_height`` [m] tall, its centre of mass ``lever`` [m]
    from its face on the wall (the push rule, with ``rules``' constants); ``reference`` [N]:
    the library's push on that axis (default F_ref, the firm axis's)."""
    f_ref = rules.push_tip_force if reference is None else reference
    f_tip = tip_force(mass, lever, push_height, wall_height)
    if f_tip <= 0.0:
        return rules.push_max_scale
    return min(max(f_ref / f_tip, 1.0), rules.push_max_scale)


def pinch_across_seat_y(grasp_yaw_deg: float) -> bool:
    """The pinch-axis rule (3-finger pinch, placed by guide contact): whether a part grasped at
    ``grasp_yaw_deg`` (its file's grasp yaw about its own z, the seat's when it is seated) is
    pinched across the seat's y rather than its x.

    The pads read a wall across the pinch axis by their push-in, the other wall only by their
    tilt; the place pushes the well-read wall first, then slides along it (``phases/tasks/
    pinch_3.yaml``). Pushed towards both at once, a part that met the weakly read wall first
    was pressed on it unchecked and stalled on its friction up to 12 mm short of the other
    (docs/design_notes.md)."""
    yaw = math.radians(grasp_yaw_deg)
    return abs(math.sin(yaw)) > abs(math.cos(yaw))


def pinch_3_place_task(face_bottom: float | None, wall_height: float) -> str:
    """The 3-finger place rule (guide contact): the task that places a part whose pinched faces
    begin ``face_bottom`` [m] over its bottom (``config.part.pinched_face_bottom``) in a guide
    whose walls are ``wall_height`` [m] tall.

    Faces that begin above the walls (a board or block on standoffs) leave only the standoffs or
    feet to meet the walls: placed low, one wall at a time (``pinch_3_wall_by_wall``, the PCB's
    place), the walls stop them at their bottom edge; risen over the walls' tops (``pinch_3``, then
    6 mm) they go over the walls too (measured on seed 2000's generated parts: not seated 3–57
    mm; placed low, 3 of 5 seated). Faces that reach the seat, with the
    fingertips beside them 6–8 mm over the part's bottom, ride on the walls' tops if kept low, so
    they are risen (``pinch_3``; docs/design_notes.md). The low place's descent is adapted by
    :func:`upright_pads`."""
    if face_bottom is not None and face_bottom > wall_height:
        return LOW_PLACE_TASK
    return "pinch_3"


def upright_pads(contact_flex: float | None, rules: HandlingRules = RULES) -> bool:
    """The upright-descent rule (3-finger low place): whether pads meeting the faces at
    ``contact_flex`` [rad] (None: not known) stand more upright than at φ_ref, the lift-brake
    rule's reference flex (just below the PCB's −29.6°).

    The low place's descent ends at the touch-down, which the pads' push-in reads through its
    vertical share sin|φ| (eq. (6): the pads' normals tilt with the fingers' flex φ). More upright
    pads (a 23–29 mm pinch: sin|φ| 0.10–0.16, the PCB's 0.49) read it 3–5 times less, and the arm
    drove on 5–8 mm with the pads sliding up the faces (docs/design_notes.md, sessions 20–21).
    Their descent is the library's :data:`UPRIGHT_DESCENT` instead (``Task.with_phase_swapped``),
    which also reads the tilt term (the larger reading) and ends at the arm's slowdown; the PCB
    keeps the push-in-only :data:`LOW_PLACE_DESCENT`."""
    return contact_flex is not None and abs(math.sin(contact_flex)) < math.sin(
        rules.lift_brake_flex
    )


def lift_brake_scale(contact_flex: float, rules: HandlingRules = RULES) -> float:
    """s, the multiple of the low place's lift brake (the K_fh entries that brake the slide
    along the wall by f_hnd z) for a 3-finger pinch whose fingers meet the part's faces at
    ``contact_flex`` [rad] (the lift-brake rule, with ``rules``' constants): the brake per
    newton of vertical load on the pads, K_fh sin|φ|, kept at the library's at φ_ref."""
    share = abs(math.sin(contact_flex))
    reference = math.sin(rules.lift_brake_flex)
    if share <= 0.0:
        return rules.lift_brake_max_scale
    return min(max(reference / share, 1.0), rules.lift_brake_max_scale)
