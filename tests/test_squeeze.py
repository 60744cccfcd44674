"""The squeeze rule (controller/squeeze.py): a pinch's squeeze from the part's mass and friction."""

import re

import pytest

from drake_kitting import paths
from drake_kitting.config.part import load_part
from drake_kitting.config.phases import load_task
from drake_kitting.controller.squeeze import (
    DESIGN_ACCELERATION,
    GRAVITY,
    MAX_SCALE,
    SAFETY_FACTOR,
    library_squeeze,
    pad_part_friction,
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
