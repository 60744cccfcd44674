"""Scoring (kitting/scoring.py): the placement error, and no yaw for a part round about z."""

import math

import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_kitting.config.part import load_part
from drake_kitting.kitting.scoring import placement_error, round_about_z


def _part(tmp_path, name, geometry):
    f = tmp_path / f"{name}.yaml"
    f.write_text(
        f"name: {name}\ngrasp_method: large_suction\nmass: 0.05\n"
        f"geometry:\n{geometry}\ngrasp_point: [0, 0, 0.02]\n"
    )
    return load_part(f)


def test_an_upright_cylinder_is_round_a_box_or_an_offset_cylinder_is_not(tmp_path):
    cyl = _part(
        tmp_path, "cyl", "  - {shape: cylinder, size: [0.02, 0.02], pose: [0, 0, 0.01, 0, 0, 30]}"
    )
    box = _part(
        tmp_path, "box", "  - {shape: box, size: [0.04, 0.04, 0.02], pose: [0, 0, 0.01, 0, 0, 0]}"
    )
    two = _part(
        tmp_path,
        "two",
        "  - {shape: cylinder, size: [0.02, 0.02], pose: [0, 0, 0.01, 0, 0, 0]}\n"
        "  - {shape: box, size: [0.01, 0.01, 0.004], pose: [0.01, 0, 0.002, 0, 0, 0]}",
    )
    assert round_about_z(cyl)
    assert not round_about_z(box)
    assert not round_about_z(two)
    assert round_about_z(load_part("resin_case_10cm")) is False


def test_a_round_parts_turn_about_its_axis_does_not_count_its_tilt_does():
    seat = RigidTransform([0.4, 0.2, 0.0])
    turned = seat @ RigidTransform(RollPitchYaw(0, 0, math.radians(5)), [0.0003, 0, 0])
    tilted = seat @ RigidTransform(RollPitchYaw(math.radians(2), 0, math.radians(5)), [0, 0, 0])
    assert placement_error(turned, seat) == pytest.approx((0.3, 5.0))
    assert placement_error(turned, seat, round_part=True) == pytest.approx((0.3, 0.0), abs=1e-6)
    assert placement_error(tilted, seat, round_part=True)[1] == pytest.approx(2.0, abs=1e-6)
