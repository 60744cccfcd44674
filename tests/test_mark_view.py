"""The mark seen past the held part (kitting/mark_view.py) and the size-scaled reference of the
feature extractor (station/vision.py)."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_kitting import paths
from drake_kitting.config.part import load_part
from drake_kitting.config.phases import load_task
from drake_kitting.kitting.mark_view import (
    MarkView,
    held_silhouette,
    mark_view,
    shifted_offset,
    with_mark_view,
)
from drake_kitting.station.vision import FeatureSpec, extract_features

FOCAL = 156.4  # the default palm camera's focal length [px] (320 x 240, 75° vertical)
BAR = 0.5 * math.hypot(0.024, 0.006)  # the guide mark's half-diagonal [m]
PINCH_2 = load_task(paths.task_file("pinch_2"))
SMALL = load_task(paths.task_file("small_suction"))


def _view(task):
    return next(p for _, p in task.phases if p.reference == "mark" and p.tool_point == "camera")


def test_the_held_peg_lies_beside_the_optical_axis_and_the_mark_moves_off_it():
    peg = load_part("plastic_peg")
    box = held_silhouette(PINCH_2, peg, _view(PINCH_2), FOCAL)
    # Held at the pinch centre, 30 mm along +x_P from the camera: on the image's +u side.
    assert box[0] < box[2] and box[2] > 0 and box[1] < 0 < box[3]
    v = mark_view(PINCH_2, peg, FOCAL, (320, 240), BAR)
    assert v.du < 0 and v.dv == 0  # the mark is looked at on the far side, away from the peg
    r = FOCAL * (BAR + 0.004 + 0.010 * math.sqrt(2)) / v.depth
    assert v.du + r <= box[0] + 1e-9  # clear of the silhouette, error bound included
    assert v.dx == pytest.approx(v.du * v.depth / FOCAL)


def test_a_part_clear_of_the_axis_moves_nothing():
    part = load_part("resin_part_1cm")  # under finger 3's small cup, far from the camera
    assert mark_view(SMALL, part, FOCAL, (320, 240), BAR) == MarkView()
    assert with_mark_view(SMALL, MarkView()) is SMALL


def test_the_shifted_offset_puts_the_mark_off_the_camera_axis_by_the_shift():
    offset = [0, 0, 0.13, 180, 0, -90]
    moved = shifted_offset(offset, -0.04, 0.01)
    X_MT = RigidTransform(RollPitchYaw(*np.radians(moved[3:6])), moved[0:3])
    p_TM = X_MT.inverse().translation()  # the mark in the camera frame
    assert p_TM == pytest.approx([-0.04, 0.01, 0.13])


def test_with_mark_view_moves_the_view_and_the_by_mark_offsets_alike():
    v = MarkView(dx=-0.03, dy=0.0, du=-36.0, dv=0.0, depth=0.13)
    moved = dict(with_mark_view(PINCH_2, v).phases)
    for name, p in PINCH_2.phases:
        q = moved[name]
        if p.reference == "mark" and p.tool_point == "camera":
            assert q.offset == pytest.approx(shifted_offset(p.offset, -0.03, 0.0))
        elif p.reference == "place_by_mark":
            assert q.mark_offset == pytest.approx(shifted_offset(p.mark_offset, -0.03, 0.0))
            assert q.offset == p.offset
        else:
            assert q == p


def _disc_image(radius, centre=(200.0, 120.0)):
    img = np.full((240, 320, 4), 255, np.uint8)
    yy, xx = np.mgrid[0:240, 0:320]
    img[(xx - centre[0]) ** 2 + (yy - centre[1]) ** 2 <= radius**2, :3] = 0
    return img


def test_the_shifted_reference_scales_with_the_features_size():
    """Seen twice as large (a camera twice as close, or a focal length twice as long), the
    reference lies twice as far from the image centre: the same place in the feature's sizes."""
    size = math.sqrt(math.pi) * 10.0  # a 10 px disc's sqrt(area)
    spec = FeatureSpec(
        kind="dark_blob",
        tolerance=60,
        min_area_px=20,
        max_area_px=20000,
        reference_shift_px=[-30.0, 0.0],
        reference_size_px=size,
    )
    small = extract_features(_disc_image(10.0), spec)
    large = extract_features(_disc_image(20.0), spec)
    centre_u = 319 / 2.0
    ref_small = small.centroid_px[0] - small.du - centre_u
    ref_large = large.centroid_px[0] - large.du - centre_u
    assert ref_small == pytest.approx(-30.0, rel=0.02)
    assert ref_large == pytest.approx(-60.0, rel=0.02)
