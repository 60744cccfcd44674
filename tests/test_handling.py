"""The handling rules (controller/handling.py): a pinch's squeeze and a suction part's
acceleration, from the part's data."""

import math
import re

import numpy as np
import pytest

from drake_kitting import paths
from drake_kitting.config.part import load_part
from drake_kitting.config.phases import load_task
from drake_kitting.controller.handling import (
    DESIGN_ACCELERATION,
    GRAVITY,
    MAX_SCALE,
    SAFETY_FACTOR,
    library_squeeze,
    pad_part_friction,
    pinch_across_seat_y,
    squeeze_scale,
)
from drake_kitting.kitting.trial import grip_scale, part_task_path
from drake_kitting.robot import hand_geometry as hg

PINCH_3 = load_task(paths.task_file("pinch_3"))


def test_pad_friction_is_the_hand_models():
    sdf = (paths.MODELS_DIR / "hand" / "three_finger_hand.sdf").read_text()
    cups = re.findall(r"<collision name=\"cup_collision\">.*?</collision>", sdf, re.S)
    assert cups
    for c in cups:
        assert float(re.search(r"<drake:mu_dynamic>([\d.]+)<", c).group(1)) == hg.PAD_FRICTION


def test_library_squeeze_is_the_single_fingers_set_point():
    # finger 3's 1.5 mm of push-in on its side of the 3-finger pinch, at k_p.
    assert library_squeeze(PINCH_3) == pytest.approx(hg.PUSH_STIFFNESS * 0.0015)
    assert squeeze_scale(load_task(paths.task_file("large_suction")), 1.0, 0.5) == 1.0


def test_the_rule_holds_the_part_with_its_safety_factor():
    n0 = library_squeeze(PINCH_3)
    for mass, mu in ((0.2, 0.35), (0.3, 0.3), (0.25, 0.6)):
        s = squeeze_scale(PINCH_3, mass, mu)
        held = 2.0 * pad_part_friction(mu) * s * n0
        assert held == pytest.approx(SAFETY_FACTOR * mass * (GRAVITY + DESIGN_ACCELERATION))


def test_the_rule_grows_with_mass_falls_with_friction_and_is_clipped():
    light, heavy = squeeze_scale(PINCH_3, 0.15, 0.4), squeeze_scale(PINCH_3, 0.3, 0.4)
    assert 1.0 < light < heavy
    assert squeeze_scale(PINCH_3, 0.3, 0.8) < heavy
    assert squeeze_scale(PINCH_3, 0.005, 0.4) == 1.0
    assert squeeze_scale(PINCH_3, 5.0, 0.3) == MAX_SCALE


def test_shipped_parts_take_the_rule_and_an_override_wins(tmp_path):
    pcb, brass = load_part("pcb"), load_part("brass_block")
    assert grip_scale(PINCH_3, pcb) == 1.0  # 22 g: the library's squeeze holds it
    assert 2.5 < grip_scale(load_task(part_task_path(brass)), brass) < 3.5  # 274 g brass
    text = (paths.PARTS_DIR / "brass_block.yaml").read_text()
    f = tmp_path / "brass_block.yaml"
    f.write_text(text + "\ngrip_scale: 1.7\n")
    assert grip_scale(PINCH_3, load_part(f)) == 1.7


def test_the_acceleration_rule_bounds_the_mounts_tilt_and_the_cups_torsion():
    from drake_kitting.controller.handling import A_MAX, A_MIN, DESIGN_TILT, hold_acceleration

    # Centre of mass 20 mm below the lip, on the axis: the tilt bound alone.
    a = hold_acceleration(0.1, 0.02, 0.0, 0.5, cup=0)
    assert 0.1 * a * 0.02 == pytest.approx(hg.TILT_STIFFNESS * DESIGN_TILT)
    # Right under the lip and on the axis: no bound but the cap.
    assert hold_acceleration(0.1, 0.0, 0.0, 0.5, cup=0) == A_MAX
    # Off the axis on the small cup: the seal's torsion binds.
    a = hold_acceleration(0.01, 0.0, 0.01, 0.5, cup=1)
    held = pad_part_friction(0.5) * hg.CUP_HOLD_FORCE[1] * hg.CUP_RADIUS[1]
    assert SAFETY_FACTOR * 0.01 * a * 0.01 == pytest.approx(held)
    # Heavier or further off: never faster; never below the floor.
    assert hold_acceleration(0.2, 0.02, 0.0, 0.5, 0) < hold_acceleration(0.1, 0.02, 0.0, 0.5, 0)
    assert hold_acceleration(5.0, 0.04, 0.015, 0.3, 1) == A_MIN


def test_the_acceleration_rule_keeps_the_seal_from_peeling():
    """The peel bound: weight plus the rule's acceleration load the small cup's seal with at
    most η F r; a part whose weight alone is past η F r gets the floor."""
    from drake_kitting.controller.handling import A_MIN, RULES, hold_acceleration

    seal = hg.CUP_HOLD_FORCE[1] * hg.CUP_RADIUS[1]
    m, d, h = 0.018, 0.009, 0.003  # m g d = 0.39 F r, as a generated part's
    a = hold_acceleration(m, h, d, 0.8, cup=1)
    assert m * GRAVITY * d + m * a * (d + h) == pytest.approx(RULES.peel_ratio * seal)
    assert a < hold_acceleration(m, h, d, 0.8, cup=1, rules=RULES.__class__(peel_ratio=1.0))
    assert hold_acceleration(0.02, 0.003, 0.015, 0.8, cup=1) == A_MIN  # 0.72 F r by weight


def test_the_part_family_draws_no_part_its_cup_cannot_carry(tmp_path):
    """The generator's peel bound: m g d ≤ SEAL_PEEL_LIMIT F r for every small-suction part."""
    from drake_kitting.kitting.part_family import generate_family, peel_offset_mm

    assert peel_offset_mm("small_suction", 20.0) < 12.0 < peel_offset_mm("small_suction", 10.0)
    seal = hg.CUP_HOLD_FORCE[1] * hg.CUP_RADIUS[1]
    for f in generate_family("small_suction", 50, 15000, tmp_path):  # 2 were past it
        part = load_part(f)
        d = math.hypot(*(part.grasp_point[i] - part.com[i] for i in (0, 1)))
        assert part.mass * GRAVITY * d <= hg.SEAL_PEEL_LIMIT * seal * 1.001


def test_with_hold_acceleration_caps_the_suction_holding_phases_only():
    task = load_task(paths.task_file("large_suction"))
    capped = dict(task.with_hold_acceleration(3.0).phases)
    for name, p in task.phases:
        c = capped[name]
        if not p.hold_vacuum:
            assert c == p
            continue
        assert c.a_max == (3.0 if p.a_max <= 0 else min(p.a_max, 3.0))
        # Its ramp passes twice ε_arm before it may end: a slow ramp is not "at rest".
        assert c.min_duration >= max(p.min_duration, 2.0 * p.eps_arm / c.a_max) - 1e-12
        assert c.a_max * c.min_duration >= 2.0 * c.eps_arm - 1e-12
        if any(p.r_d):
            assert c.d_max == p.d_max  # a force-driven phase brakes on its own terms
        else:
            assert 0.0 < c.d_max <= 3.0
    assert any(p.hold_vacuum and not any(p.r_d) for _, p in task.phases)


@pytest.mark.parametrize(
    ("yaw", "across_y"), [(0.0, False), (90.0, True), (-90.0, True), (180.0, False), (30.0, False)]
)
def test_pinch_axis_rule_reads_the_grasp_yaw(yaw, across_y):
    assert pinch_across_seat_y(yaw) is across_y


def test_pinch_axis_along_y_swaps_x_and_y_of_the_place_phases_only():
    """Task.with_pinch_axis_along_y: in every r_d_frame: place phase, r_d's x and y and the rows
    and columns of K_xa and K_fh swapped; every other phase and field as it was."""
    task = load_task(paths.PHASES_DIR / "tasks" / "pinch_3.yaml")
    turned = task.with_pinch_axis_along_y()
    assert turned.phase_names == task.phase_names
    swapped = 0
    for (name, a), (_, b) in zip(task.phases, turned.phases, strict=True):
        if a.r_d_frame != "place":
            assert b == a, name
            continue
        swapped += 1
        assert b.r_d[0:2] == a.r_d[1::-1] and b.r_d[2:] == a.r_d[2:], name
        for K_a, K_b in ((a.K_xa, b.K_xa), (a.K_fh, b.K_fh)):
            assert K_b[0][0] == K_a[1][1] and K_b[1][1] == K_a[0][0], name
            assert K_b[2:] == [[r[1], r[0], *r[2:]] for r in K_a[2:]], name
        assert b.offset == a.offset and b.eps_arm == a.eps_arm, name
    assert swapped >= 3  # the two slides and the set-down
    side = dict(turned.phases)["slide_to_guide_side_pinch_3"]
    assert side.r_d[0:2] == [0.0, -0.05] and side.K_fh[1][1] == 0.25 and side.K_xa[0][0] == 10.0


def test_the_pinch_axis_rule_turns_the_task_of_parts_pinched_across_y():
    """resolve(): the steel bracket (grasp yaw 90) gets the turned place; the PCB (0) does not."""
    from drake_kitting.kitting.trial import TrialSpec, resolve

    bracket = dict(resolve(TrialSpec(part="steel_bracket")).task.phases)
    assert bracket["slide_to_guide_side_pinch_3"].r_d[0:2] == [0.0, -0.05]
    pcb = dict(resolve(TrialSpec(part="pcb")).task.phases)
    assert pcb["slide_to_guide_side_pinch_3"].r_d[0:2] == [-0.05, 0.0]


def _standoff_part(tmp_path, standoff: float, width: float | None = None):
    """A 60 x 40 x 6 mm block on four 3 mm standoffs ``standoff`` [m] tall, pinched across x;
    with ``width`` [m], a 60 mm x ``width`` block pinched across its width (grasp yaw 90°)."""
    import yaml

    from drake_kitting.config.part import load_part as load

    board_z = standoff + 0.003
    across = 0.04 if width is None else width
    legs = [
        {"shape": "cylinder", "size": [0.003, standoff], "pose": [x, y, standoff / 2, 0, 0, 0]}
        for x in (-0.027, 0.027)
        for y in (-(across / 2 - 0.003), across / 2 - 0.003)
    ]
    name = f"standoff_{standoff * 1e3:.0f}_{across * 1e3:.0f}"
    data = {
        "name": name,
        "grasp_method": "pinch_3",
        "mass": 0.05,
        "geometry": [
            {"shape": "box", "size": [0.06, across, 0.006], "pose": [0, 0, board_z, 0, 0, 0]}
        ]
        + legs,
        "grasp_point": [0.0, 0.0, board_z],
        "grasp_width": 0.06 if width is None else width,
        "grasp_yaw_deg": 0.0 if width is None else 90.0,
        "visual_feature": {"kind": "color_blob", "color_rgb": [230, 115, 25]},
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return load(path)


def test_the_place_rule_places_parts_on_standoffs_low_and_the_rest_risen(tmp_path):
    """Pinched faces that begin above the guide's 6 mm walls: one wall at a time, low; faces
    that reach the seat: risen over the walls."""
    from drake_kitting.config.part import pinched_face_bottom
    from drake_kitting.controller.handling import pinch_3_place_task
    from drake_kitting.station.fixture import guide_wall_height

    assert guide_wall_height() == pytest.approx(0.006)  # models/scene/place_fixture.sdf
    tall, short = _standoff_part(tmp_path, 0.012), _standoff_part(tmp_path, 0.004)
    assert pinched_face_bottom(tall) == pytest.approx(0.012, abs=0.001)
    assert pinched_face_bottom(short) == pytest.approx(0.004, abs=0.001)
    assert part_task_path(tall).stem == "pinch_3_wall_by_wall"
    assert part_task_path(short).stem == "pinch_3"
    assert pinch_3_place_task(None, 0.006) == "pinch_3"
    assert pinch_3_place_task(0.012, 0.006) == "pinch_3_wall_by_wall"
    assert pinch_3_place_task(0.004, 0.006) == "pinch_3"
    for name, task in (("pcb", "pinch_3_wall_by_wall"), ("steel_bracket", "pinch_3")):
        part = load_part(name)
        assert not part.task and part_task_path(part).stem == task
    assert pinched_face_bottom(load_part("resin_case_10cm")) is None  # not a pinch


def test_the_upright_descent_rule_swaps_the_low_places_descent_where_the_pads_stand_upright(
    tmp_path,
):
    """The low place's descent reads the touch-down by the pads' push-in only; where the pads
    meet the faces more upright than at φ_ref (their push-in reads it less), the library's
    descent that also ends at the arm's slowdown replaces it, under its own name. The PCB keeps
    the push-in-only descent."""
    from drake_kitting.config.params import params_from_data
    from drake_kitting.config.phases import load_phase_library
    from drake_kitting.controller.handling import (
        LIFT_BRAKE_FLEX,
        LOW_PLACE_DESCENT,
        UPRIGHT_DESCENT,
        upright_pads,
    )
    from drake_kitting.kitting.trial import TrialSpec, resolve

    assert upright_pads(math.radians(-10.0)) and upright_pads(-0.99 * LIFT_BRAKE_FLEX)
    assert not upright_pads(math.radians(-29.6))  # the PCB's flex
    assert not upright_pads(None)  # flex not known
    library = load_phase_library()
    pushed, slowed = library[LOW_PLACE_DESCENT], library[UPRIGHT_DESCENT]
    assert not pushed.f_hnd_tilt and pushed.eps_arm == 0.003
    assert slowed.f_hnd_tilt and slowed.f_hnd_z_larger and slowed.eps_arm == 0.01
    low = load_task(paths.task_file("pinch_3_wall_by_wall"))
    assert low.with_phase_swapped("no_such_phase", UPRIGHT_DESCENT, library) is low
    # A 60 mm block on standoffs (flex -25°): the slowdown descent, where the push-in one was.
    tall = _standoff_part(tmp_path, 0.012)
    task = resolve(TrialSpec(part=tall.name), part=tall).task
    assert task.name == "pinch_3_wall_by_wall"
    assert task.phase_names == [
        UPRIGHT_DESCENT if n == LOW_PLACE_DESCENT else n for n in low.phase_names
    ]
    descent = dict(task.phases)[UPRIGHT_DESCENT]
    assert descent.f_hnd_tilt and descent.eps_arm == 0.01
    # Swapped before the overlay: an overlay's values for the swapped-in phase apply to it.
    overlay = params_from_data({"phases": {UPRIGHT_DESCENT: {"eps_arm": 0.02}}}, "<overlay>")
    tuned = resolve(TrialSpec(part=tall.name, params=overlay), part=tall).task
    assert dict(tuned.phases)[UPRIGHT_DESCENT].eps_arm == 0.02
    # The PCB (-29.6°) keeps the push-in-only descent, as loaded.
    pcb = dict(resolve(TrialSpec(part="pcb")).task.phases)
    assert UPRIGHT_DESCENT not in pcb
    assert pcb[LOW_PLACE_DESCENT] == dict(low.phases)[LOW_PLACE_DESCENT]


def test_the_lift_brake_rule_keeps_the_brake_per_newton_of_vertical_load(tmp_path):
    """The low place's slide along the wall is braked by f_hnd z (K_fh row y, column z), which
    the pads read through their normals' vertical share, sin|flex|: the PCB, on which the
    library's brake is tuned, keeps it; a narrow block on standoffs, whose nearly upright pads
    read a vertical load 5 times less, gets the firmer brake (K_fh sin|flex| the library's, at
    most S_BRAKE times it). Only the brake entries of the low place's slide change."""
    from drake_kitting.config.phases import load_phase_library
    from drake_kitting.controller.handling import (
        LIFT_BRAKE_FLEX,
        LIFT_BRAKE_MAX_SCALE,
        LOW_PLACE_DESCENT,
        UPRIGHT_DESCENT,
        lift_brake_scale,
    )
    from drake_kitting.kitting.part_family import pinch_contact_flex
    from drake_kitting.kitting.trial import TrialSpec, lift_brake_scale_for, resolve

    low = load_task(paths.task_file("pinch_3_wall_by_wall"))
    slide = "slide_along_guide_side_pinch_3"
    library = dict(low.phases)[slide].K_fh
    assert library[1][2] == pytest.approx(0.1)
    # The rule: the brake per newton of vertical load kept, clipped to [1, S_BRAKE].
    assert lift_brake_scale(-LIFT_BRAKE_FLEX) == pytest.approx(1.0)
    assert lift_brake_scale(math.radians(-45.0)) == 1.0
    assert lift_brake_scale(math.radians(-3.0)) == LIFT_BRAKE_MAX_SCALE == 2.0
    flex = math.radians(-20.0)
    assert lift_brake_scale(flex) * math.sin(-flex) == pytest.approx(math.sin(LIFT_BRAKE_FLEX))
    # The PCB (70 mm across: flex -29.6°, just beyond the reference) keeps the library's brake.
    pcb = load_part("pcb")
    assert pinch_contact_flex("pinch_3", 70.0) == pytest.approx(math.radians(-29.6), abs=0.005)
    assert lift_brake_scale_for(pcb, low) == 1.0
    pcb_task = resolve(TrialSpec(part="pcb")).task
    assert pcb_task.name == "pinch_3_wall_by_wall"
    assert pcb_task.phase_names == low.phase_names  # the push-in-only descent, as before
    assert dict(pcb_task.phases)[slide].K_fh == library
    # A block 25 mm across on 10 mm standoffs (pinched across the seat's y, so its slide along
    # the wall runs along x: the brake is row x's): the descent that ends at the arm's slowdown
    # (the upright-descent rule) and twice the brake, every other gain kept.
    narrow = _standoff_part(tmp_path, 0.010, width=0.025)
    assert part_task_path(narrow).stem == "pinch_3_wall_by_wall"
    assert lift_brake_scale_for(narrow, low) == LIFT_BRAKE_MAX_SCALE
    narrow_task = resolve(TrialSpec(part=narrow.name), part=narrow).task
    phases = narrow_task.phases
    descent = dict(phases)[UPRIGHT_DESCENT]
    assert descent.f_hnd_tilt and descent.f_hnd_z_larger and descent.eps_arm == 0.01
    turned = low.with_phase_swapped(
        LOW_PLACE_DESCENT, UPRIGHT_DESCENT, load_phase_library()
    ).with_pinch_axis_along_y()
    assert narrow_task.phase_names == turned.phase_names
    K = dict(turned.phases)[slide].K_fh
    assert K[0][2] == pytest.approx(0.1)
    braked = [
        [2.0 * k if (i, j) == (0, 2) else k for j, k in enumerate(row)] for i, row in enumerate(K)
    ]
    assert np.allclose(dict(phases)[slide].K_fh, braked)
    for (name, p), (_, q) in zip(phases, turned.phases, strict=True):
        if name != slide:
            assert p.K_fh == q.K_fh, name
    # The risen place (faces that reach the seat) keeps the library's brake.
    risen = _standoff_part(tmp_path, 0.003, width=0.025)
    assert part_task_path(risen).stem == "pinch_3"
    over_floor = "slide_along_guide_side_over_floor_pinch_3"
    kept = dict(resolve(TrialSpec(part=risen.name), part=risen).task.phases)[over_floor].K_fh
    assert kept == dict(PINCH_3.with_pinch_axis_along_y().phases)[over_floor].K_fh


def test_the_risen_place_slides_the_part_low_on_the_walls_with_the_fingertips_over_them():
    """The risen 3-finger place (task pinch_3): its slides run the part's bottom (the rise less
    the first slide's drop) low enough that it meets the 6 mm walls below their tops even when
    the descent ended 1.5 mm over the seat's bottom and the drop is 1 mm short (seed 15000's
    parts rode onto the walls at 5.6-5.9 mm), and high enough off the floor that the
    fingertips, which the grasp-height rule puts the walls' clearance over them with the part
    on the floor (kitting/part_family.py), pass over the walls."""
    from drake_kitting.kitting.part_family import GUIDE_WALL_HEIGHT, WALL_CLEARANCE
    from drake_kitting.station.fixture import guide_wall_height

    phases = dict(PINCH_3.phases)
    rise = -phases["rise_clear_of_guide_walls_pinch_3"].offset[2]
    drop = phases["slide_to_guide_side_pinch_3"].offset[2]
    assert phases["slide_along_guide_side_over_floor_pinch_3"].offset[2] == 0.0  # same height
    bottom = rise - drop  # [m] over the seat's bottom
    wall = guide_wall_height()
    assert GUIDE_WALL_HEIGHT == pytest.approx(wall * 1e3)
    assert 0.0 < bottom and bottom + 0.0015 + 0.001 <= wall - 0.001
    assert WALL_CLEARANCE * 1e-3 + bottom >= 0.002


def test_the_risen_place_ends_its_descent_at_the_arms_slowdown():
    """The risen place's descent ends as the arm slows at the touch-down (ε_arm 10 mm/s, well
    below the free descent's K_xa z times its 6.5 mm below the seat): at 3 mm/s the arm crept on
    for 0.4-0.8 s with the part on the floor and the pads slid up its faces (session 22). The
    low place's push-in-only descent (the PCB's) keeps 3 mm/s."""
    from drake_kitting.config.phases import load_phase_library
    from drake_kitting.controller.handling import LOW_PLACE_DESCENT

    descent = dict(PINCH_3.phases)["descend_to_guide_bottom_pinch_3"]
    free = descent.K_xa[2][2] * -descent.offset[2]  # [m/s] the descent's speed at the given seat
    assert descent.eps_arm == 0.01 and free >= 5 * descent.eps_arm
    assert descent.f_hnd_z_larger
    assert load_phase_library()[LOW_PLACE_DESCENT].eps_arm == 0.003


def test_the_torsion_term_holds_a_two_pad_part_against_its_turn_about_the_pads():
    """Held by two facing pads, a part off its centre of mass needs the squeeze whose pads'
    torsional friction 2 μ N ⅔ r_p holds its moment with the safety factor; centred, only the
    weight's term counts."""
    pinch_2 = load_task(paths.task_file("pinch_2"))
    n0 = library_squeeze(pinch_2)
    mass, mu, d_h, d_v, r_p = 0.095, 0.29, 0.006, 0.008, 0.006
    s = squeeze_scale(pinch_2, mass, mu, torsion=(d_h, d_v, r_p))
    held = 2.0 * pad_part_friction(mu) * s * n0 * (2.0 / 3.0) * r_p
    moment = mass * (GRAVITY * d_h + DESIGN_ACCELERATION * d_v)
    assert held == pytest.approx(SAFETY_FACTOR * moment)
    assert s > squeeze_scale(pinch_2, mass, mu)  # the turn, not the weight, sets it
    assert squeeze_scale(pinch_2, mass, mu, torsion=(0.0, 0.0, r_p)) == squeeze_scale(
        pinch_2, mass, mu
    )
    assert squeeze_scale(pinch_2, mass, mu, torsion=(-d_h, -d_v, r_p)) == pytest.approx(s)
    # The shipped peg is held at its centre's line: the rule leaves it at the library's squeeze.
    peg = load_part("plastic_peg")
    assert grip_scale(load_task(part_task_path(peg)), peg) == 1.0


# --- the corner-push rule ---------------------------------------------------------------------


def test_a_round_part_is_pushed_into_the_corner_along_its_diagonal(tmp_path):
    """Upright cylinders (one vertical cylinder primitive) get the suction slide's r_d x and y
    at their mean magnitude; parts with flat sides keep the library's push, harder towards the
    first wall; no other phase changes."""
    import yaml

    from drake_kitting.kitting import part_family
    from drake_kitting.kitting.trial import (
        TrialSpec,
        corner_push_scales_for,
        resolve,
        risen_slide_for,
        round_footprint,
    )

    slide, side = "slide_into_guide_corner_large_cup", "push_to_guide_side_large_cup"
    library = dict(load_task(paths.PHASES_DIR / "tasks" / "large_suction.yaml").phases)
    x, y = library[slide].r_d[:2]
    assert abs(y) > abs(x) > 0.0  # the library squares the part on its first wall
    assert library[side].r_d[0] == 0.0 and library[side].r_d[1] == y  # the -y wall alone first
    cylinder = box = boss = None
    for path in part_family.generate_family("large_suction", 30, 9000, tmp_path):
        text = yaml.safe_load(path.read_text())["description"]
        floor = not risen_slide_for(load_part(path))  # a box that tips is slid risen
        if "upright cylinder" in text and cylinder is None:
            cylinder = path
        elif "box with a boss (round)" in text and boss is None and floor:
            boss = path
        elif text.split(":")[1].strip().startswith("box,") and box is None and floor:
            box = path
    assert cylinder and box and boss
    for path, round_ in ((cylinder, True), (box, False), (boss, False)):
        part = load_part(path)
        assert round_footprint(part) is round_
        task = resolve(TrialSpec(part=str(path))).task
        phases = dict(task.phases)
        r_d = phases[slide].r_d
        r_side = phases[side].r_d
        if round_:  # both slides into the corner along its diagonal (the side push's too)
            m = (abs(x) + abs(y)) / 2
            assert r_d[:2] == [math.copysign(m, x), math.copysign(m, y)]
            assert r_side[:2] == [math.copysign(abs(y) / 2, x), math.copysign(abs(y) / 2, y)]
        elif corner_push_scales_for(part, task)[1] == 1.0:
            assert r_d[:2] == [x, y] and r_side[:2] == [0.0, y]
        else:  # the push rule: a part that tips meets the first wall at x's speed
            assert r_d[:2] == [x, math.copysign(abs(x), y)]
            assert r_side[:2] == [0.0, math.copysign(abs(x), y)]
        if round_:  # risen off the floor: no press (the risen-slide rule, below)
            assert r_d[2] == r_side[2] == 0.0
        else:
            assert r_d[2:] == library[slide].r_d[2:] and r_side[2:] == library[side].r_d[2:]
        assert r_d[3:] == library[slide].r_d[3:] and r_side[3:] == library[side].r_d[3:]
    round_task = resolve(TrialSpec(part=str(cylinder))).task
    flat_task = resolve(TrialSpec(part=str(box))).task
    flat = dict(flat_task.phases)
    changed = [n for n, p in round_task.phases if n in flat and p.r_d != flat[n].r_d]
    assert changed == [side, slide]
    assert not round_footprint(load_part("resin_case_10cm"))


def test_a_round_part_is_slid_into_the_corner_off_the_floor_and_set_down_there(tmp_path):
    """The risen-slide rule: a round part's task gains the library's rise before the first
    slide into the corner, and its set-down and seating push after the last; the slides hold the
    height they start at (z by position, the rise's gain, no press or z force gain) and keep
    their x-y pushes and tare; the set-down goes back down by the rise, held still across; the
    seating push is the library's slide on the floor, tared afresh. A part with flat sides keeps
    the library's slides on the floor."""
    from drake_kitting.config.phases import load_phase_library
    from drake_kitting.controller.handling import RISEN_SLIDE_AFTER, RISEN_SLIDE_RISE
    from drake_kitting.kitting.trial import TrialSpec, resolve, round_footprint

    slide, side = "slide_into_guide_corner_large_cup", "push_to_guide_side_large_cup"
    task = load_task(paths.PHASES_DIR / "tasks" / "large_suction.yaml")
    library = load_phase_library()
    risen = task.with_risen_slide_phases(RISEN_SLIDE_RISE, RISEN_SLIDE_AFTER, library)
    risen = risen.with_slides_risen(RISEN_SLIDE_RISE)
    names = task.phase_names
    k = names.index(side)
    expected = [*names[:k], RISEN_SLIDE_RISE, side, slide, *RISEN_SLIDE_AFTER, *names[k + 2 :]]
    assert risen.phase_names == expected
    before, after = dict(task.phases), dict(risen.phases)
    k_z = library[RISEN_SLIDE_RISE].K_xa[2][2]
    assert library[RISEN_SLIDE_RISE].offset[2] < 0.0  # up (the approach is +z)
    for name in (side, slide):
        p, q = before[name], after[name]
        assert q.reference == "current" and q.K_xa[2][2] == k_z > 0.0 and q.r_d[2] == 0.0
        assert q.K_fh[2] == [0.0] * 6 and p.K_fh[2][2] > 0.0 and p.r_d[2] < 0.0
        assert q.r_d[:2] == p.r_d[:2] and q.K_fh[:2] == p.K_fh[:2]
        assert (q.f_hnd_tare, q.f_hnd_tare_carry) == (p.f_hnd_tare, p.f_hnd_tare_carry)
    set_down, seat = (after[n] for n in RISEN_SLIDE_AFTER)
    rise = after[RISEN_SLIDE_RISE]
    # Back down by the rise, by position (the touch-down's push-in again).
    assert set_down.reference == rise.reference == "current"
    assert set_down.offset[2] == -rise.offset[2] and set_down.K_xa[2][2] > 0.0
    # Held still across: no push, no force gain (landing levels the part, read as a push).
    assert set_down.r_d == [0.0] * 6 and set_down.K_fh == [[0.0] * 6] * 6
    assert set_down.K_xa[0][0] == set_down.K_xa[1][1] == 0.0
    # Then the library's slide on the floor, tared afresh on it.
    p = before[slide]
    assert (seat.reference, seat.r_d, seat.K_fh, seat.K_xa) == (p.reference, p.r_d, p.K_fh, p.K_xa)
    assert seat.f_hnd_tare and not seat.f_hnd_tare_carry
    # Resolved for a round part, an overlay's values reach the inserted phases (they are
    # inserted before it), and the slides are risen on the overlay's values (after it).
    from drake_kitting.config.params import params_from_data
    from drake_kitting.kitting import part_family

    cylinder = next(
        p
        for p in part_family.generate_family("large_suction", 30, 9000, tmp_path)
        if round_footprint(load_part(p))
    )
    overlay = params_from_data(
        {
            "phases": {
                RISEN_SLIDE_RISE: {"K_xa": [10, 10, 20, 8, 8, 8]},
                RISEN_SLIDE_AFTER[0]: {"eps_arm": 0.02},
                RISEN_SLIDE_AFTER[1]: {"min_duration": 0.08},
                slide: {"K_fh": [0.7, 0.4, 0.05, 0, 0, 0]},
            }
        },
        "<overlay>",
    )
    plain = dict(resolve(TrialSpec(part=str(cylinder))).task.phases)
    tuned = dict(resolve(TrialSpec(part=str(cylinder), params=overlay)).task.phases)
    assert plain[RISEN_SLIDE_RISE].K_xa[2][2] == k_z and tuned[RISEN_SLIDE_RISE].K_xa[2][2] == 20
    assert tuned[RISEN_SLIDE_AFTER[0]].eps_arm == 0.02 != plain[RISEN_SLIDE_AFTER[0]].eps_arm
    assert tuned[RISEN_SLIDE_AFTER[1]].min_duration == 0.08
    assert plain[RISEN_SLIDE_AFTER[1]].min_duration != 0.08
    for name in (side, slide):  # z held at the overlaid rise's gain, with no press
        assert tuned[name].K_xa[2][2] == 20 and tuned[name].K_fh[2] == [0.0] * 6
    assert tuned[slide].K_fh[0][0] == 0.7 != plain[slide].K_fh[0][0]
    # Only where the rule applies: the flat-sided shipped case keeps its slides on the floor.
    case = load_part("resin_case_10cm")
    assert not round_footprint(case)
    assert resolve(TrialSpec(part="resin_case_10cm")).task.phase_names == names
    # A task without a suction slide into the corner is left as it is.
    pinch_2 = load_task(paths.task_file("pinch_2"))
    assert pinch_2.with_risen_slide_phases(RISEN_SLIDE_RISE, RISEN_SLIDE_AFTER, library) is (
        pinch_2
    )
    assert pinch_2.with_slides_risen(RISEN_SLIDE_RISE) is pinch_2


def test_a_box_that_tips_before_it_slides_is_slid_risen_but_not_along_the_diagonal(tmp_path):
    """The risen-slide rule by tipping ratio: a box whose μ_s h_p / a (its grasp point's height
    over the bottom, its centre of mass's distance to the nearer wall-side edge) reaches the
    rules' risen_tip_ratio gets the rise, the set-down and the seating push, its slides held off
    the floor; a box below it keeps the floor; neither gets the round parts' diagonal push. A
    narrower box of the same height and friction tips more readily."""
    from drake_kitting.config.params import params_from_data
    from drake_kitting.controller.handling import RISEN_SLIDE_RISE
    from drake_kitting.kitting.trial import TrialSpec, resolve, risen_slide_for, tip_ratio

    narrow, wide = (
        load_part(_box_part(tmp_path, n, 0.05, w)) for n, w in (("narrow", 0.02), ("wide", 0.06))
    )
    assert tip_ratio(narrow) == pytest.approx(3.0 * tip_ratio(wide)) and tip_ratio(wide) > 0.0
    slide = "slide_into_guide_corner_large_cup"
    between = float(tip_ratio(narrow) + tip_ratio(wide)) / 2
    overlay = params_from_data({"rules": {"risen_tip_ratio": between}}, "<overlay>")
    never = params_from_data({"rules": {"risen_tip_ratio": 1e6}}, "<overlay>")
    assert risen_slide_for(narrow, overlay.rules) and not risen_slide_for(wide, overlay.rules)
    assert risen_slide_for(narrow) and not risen_slide_for(wide)  # the rules' own ratio
    for part, risen in ((narrow, True), (wide, False)):
        spec = TrialSpec(part=part.name, params=never)
        floor = dict(resolve(spec, part=part).task.phases)[slide]
        phases = dict(resolve(TrialSpec(part=part.name, params=overlay), part=part).task.phases)
        assert (RISEN_SLIDE_RISE in phases) is risen
        assert phases[slide].r_d[:2] == floor.r_d[:2]  # the library's push, not the diagonal
        assert (phases[slide].reference == "current") is risen
        assert (phases[slide].r_d[2] == 0.0) is risen and floor.r_d[2] < 0.0


# --- the push rule ----------------------------------------------------------------------------


def test_the_push_rule_balances_the_tipping_moment_about_the_walls_edge():
    from drake_kitting.controller.handling import (
        PUSH_MAX_SCALE,
        PUSH_TIP_FORCE,
        corner_push_scale,
        tip_force,
    )

    # 80 g, its centre of mass 22 mm from the wall, pushed 30 mm up over a 6 mm wall.
    f = tip_force(0.08, 0.022, 0.030, 0.006)
    assert f * (0.030 - 0.006) == pytest.approx(0.08 * GRAVITY * 0.022)
    s = corner_push_scale(0.08, 0.022, 0.030, 0.006)
    assert 1.0 < s < PUSH_MAX_SCALE
    assert s == pytest.approx(PUSH_TIP_FORCE / f)  # its push stops at f / F_ref of the library's
    # Heavier, wider or pushed lower: a lighter scale, never below the library's gain.
    assert corner_push_scale(0.1, 0.022, 0.030, 0.006) < s
    assert corner_push_scale(0.08, 0.03, 0.030, 0.006) < s
    assert corner_push_scale(0.08, 0.022, 0.020, 0.006) < s
    assert corner_push_scale(0.3, 0.03, 0.02, 0.006) == 1.0
    # A push at or below the wall's top cannot tip the part over it; a feather is clipped.
    assert corner_push_scale(0.01, 0.01, 0.005, 0.006) == 1.0
    assert corner_push_scale(0.005, 0.01, 0.04, 0.006) == PUSH_MAX_SCALE


def _box_part(tmp_path, name: str, mass: float, size: float, shape: str = "box"):
    """The 10 cm case's file as a ``size`` wide, 30 mm tall box (or upright cylinder) of
    ``mass`` [kg], its centre of mass at its middle."""
    text = (paths.PARTS_DIR / "resin_case_10cm.yaml").read_text()
    text = text.replace("name: resin_case_10cm", f"name: {name}")
    text = text.replace("mass: 0.10", f"mass: {mass}")
    text = text.replace("com: [0.0, 0.0, 0.0199]", "com: [0.0, 0.0, 0.015]")
    if shape == "box":
        text = text.replace("size: [0.100, 0.060, 0.030]", f"size: [{size}, {size}, 0.030]")
    else:
        text = text.replace("shape: box", "shape: cylinder")
        text = text.replace("size: [0.100, 0.060, 0.030]", f"size: [{size / 2}, 0.030]")
    f = tmp_path / f"{name}.yaml"
    f.write_text(text)
    return f


def test_the_push_rule_stops_the_slide_sooner_on_each_axis_a_part_tips_over(tmp_path):
    """A part that tips over the wall's edge below F_ref gets the slide's firm axis (y, towards
    the first wall) stopped sooner and met no faster than the other axis moves; the other axis
    (x) is judged against the library's push on it (F_ref times the ratio of the stops), and
    nothing else in its task changes; a heavy part and a round one keep the library's slide."""
    from drake_kitting.controller.handling import PUSH_MAX_SCALE, PUSH_TIP_FORCE, tip_force
    from drake_kitting.kitting.trial import (
        TrialSpec,
        corner_push_scales_for,
        resolve,
        round_footprint,
    )
    from drake_kitting.station.fixture import guide_wall_height

    slide, side = "slide_into_guide_corner_large_cup", "push_to_guide_side_large_cup"
    task = load_task(paths.task_file("large_suction"))
    assert task.corner_push_axis() == (1, -1.0)
    (stop_x, stop_y), signs, _ = task.corner_push_stops()
    assert signs == (-1.0, -1.0) and stop_x < stop_y
    h_w = guide_wall_height()
    # The 10 cm case (100 g, 30 mm from its centre to its -y face, 50 mm to its -x face,
    # sucked on its top), which the slide was tuned on, keeps the library's push; F_ref is just
    # below its tipping force over the -y wall.
    case = load_part("resin_case_10cm")
    assert corner_push_scales_for(case, task) == (1.0, 1.0)
    assert 0.95 < tip_force(0.10, 0.030, 0.030, h_w) / PUSH_TIP_FORCE < 1.05
    # A 45 mm wide box of 60 g tips over the -y wall below F_ref, not over the -x wall below
    # the x push's 0.4 F_ref; a 40 mm one of 50 g tips below both; one of 400 g below neither.
    light = _box_part(tmp_path, "light_box", 0.06, 0.045)
    s_x, s_y = corner_push_scales_for(load_part(light), task)
    f_tip = tip_force(0.06, 0.0225, 0.030, h_w)
    assert s_x == 1.0 and 1.0 < s_y < PUSH_MAX_SCALE
    assert f_tip > PUSH_TIP_FORCE * stop_x / stop_y
    assert s_y == pytest.approx(PUSH_TIP_FORCE / f_tip)
    small = _box_part(tmp_path, "small_box", 0.05, 0.040)
    sx_small, sy_small = corner_push_scales_for(load_part(small), task)
    f_small = tip_force(0.05, 0.020, 0.030, h_w)
    assert sx_small == pytest.approx(PUSH_TIP_FORCE * (stop_x / stop_y) / f_small)
    assert 1.0 < sx_small < sy_small == PUSH_MAX_SCALE
    heavy = _box_part(tmp_path, "heavy_box", 0.40, 0.045)
    assert corner_push_scales_for(load_part(heavy), task) == (1.0, 1.0)
    light_task = resolve(TrialSpec(part=str(light))).task
    heavy_task = resolve(TrialSpec(part=str(heavy))).task
    small_task = resolve(TrialSpec(part=str(small))).task
    lib, got = dict(task.phases)[slide], dict(light_task.phases)[slide]
    assert dict(heavy_task.phases)[slide].K_fh == lib.K_fh
    assert dict(heavy_task.phases)[slide].r_d == lib.r_d
    # The firm axis: met at the other axis's speed, stopped s_y times sooner.
    assert abs(got.r_d[1]) == pytest.approx(abs(lib.r_d[0])) and got.r_d[1] < 0.0
    assert got.r_d[0] == lib.r_d[0] and got.r_d[2:] == lib.r_d[2:]
    assert got.K_fh[0] == lib.K_fh[0] and got.K_fh[2:] == lib.K_fh[2:]
    stop, stop_lib = abs(got.r_d[1]) / got.K_fh[1][1], abs(lib.r_d[1]) / lib.K_fh[1][1]
    assert stop == pytest.approx(stop_lib / s_y)
    # The slow axis: its speed kept, stopped sx_small times sooner.
    small_slide = dict(small_task.phases)[slide]
    assert small_slide.r_d[0] == lib.r_d[0]
    assert abs(small_slide.r_d[0]) / small_slide.K_fh[0][0] == pytest.approx(stop_x / sx_small)
    # The side push (y alone, first): the same firm axis, met and stopped alike; its x
    # force-free row (no push on it) unchanged.
    side_lib, side_got = dict(task.phases)[side], dict(light_task.phases)[side]
    assert side_got.r_d[1] == got.r_d[1] and side_got.r_d[0] == side_lib.r_d[0] == 0.0
    assert side_got.K_fh[1] == got.K_fh[1] and side_got.K_fh[0] == side_lib.K_fh[0]
    assert dict(small_task.phases)[side].K_fh[0] == side_lib.K_fh[0]
    pairs = zip(light_task.phases, heavy_task.phases, strict=True)
    changed = [n for (n, p), (_, q) in pairs if p.K_fh != q.K_fh or p.r_d != q.r_d]
    assert changed == [side, slide]
    # The light box as an upright cylinder: pushed along the diagonal, both axes alike.
    cylinder = load_part(_box_part(tmp_path, "light_cylinder", 0.06, 0.045, "cylinder"))
    assert round_footprint(cylinder)
    assert corner_push_scales_for(cylinder, task) == (1.0, 1.0)


@pytest.mark.parametrize("part", ["pcb", "steel_bracket", "brass_block"])
def test_the_3_finger_grip_is_eased_to_nothing_before_the_fingers_open(part):
    """Every 3-finger task eases the push-in of all three fingers to zero, the palm held, in
    the phase before the release: opened from the grip, the pair 1-2 (half of finger 3's
    push-in each) left the faces first and finger 3 pushed the part off the walls."""
    from drake_kitting.kitting.trial import TrialSpec, resolve

    task = resolve(TrialSpec(part=part)).task
    names = task.phase_names
    k = names.index("release_pinch_3")
    relax = task.phases[k - 1][1]
    assert names[k - 1] == "relax_grip_pinch_3"
    assert list(relax.f_fng_ref) == [0.0, 0.0, 0.0]  # after the squeeze rule too
    assert relax.reference == "current" and relax.offset == [0.0] * 6
    # Per finger (no sides): each push-in decays in proportion, so all pads leave together.
    grip = dict(task.phases)["lift_pinch_3"]
    assert relax.k_ff == grip.k_ff and grip.grip_sides and relax.grip_sides == []
    assert relax.tool_point == "palm"  # the pinch centre moves as the fingers ease
