"""Teaching a part's visual feature (kitting/teach.py): rendered with Drake's VTK renderer."""

import dataclasses
import math

import pytest

from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import CameraConfig
from drake_kitting.errors import InputError
from drake_kitting.kitting.teach import optical_centre, teach_feature

CAMERA = CameraConfig()


def test_optical_centre_is_measured_half_a_pixel_off_camera_info():
    """A disc on the optical axis: Drake's VTK draws it at (W/2 - 1, H/2 - 1), not (W-1)/2."""
    u, v = optical_centre(CAMERA)
    # Exact here; 0.05 px is a tenth of the half pixel this tells apart.
    assert (u, v) == pytest.approx((CAMERA.width / 2 - 1, CAMERA.height / 2 - 1), abs=0.05)
    odd = dataclasses.replace(CAMERA, width=321, height=241)
    assert optical_centre(odd) == pytest.approx((159.5, 119.5), abs=0.05)


@pytest.mark.parametrize("name", ["brass_block", "resin_case_10cm"])
def test_symmetric_part_is_taught_at_its_centre(name):
    taught = teach_feature(load_part(name), CAMERA)
    x, y, _ = taught.X_PF.translation()
    assert abs(x) < 5e-5 and abs(y) < 5e-5


def test_off_centre_grasp_point_taught_at_the_silhouette():
    """The 1 cm part: grasp point at x = -7 mm, its 40 x 10 mm silhouette centred at x = 0."""
    part = load_part("resin_part_1cm")
    taught = teach_feature(part, CAMERA)
    x, y, z = taught.X_PF.translation()
    assert part.grasp_point[0] == pytest.approx(-0.007)
    # Within 0.5 mm of the footprint's centre (the boss's perspective pulls it towards +x).
    assert 0.0 <= x < 5e-4 and abs(y) < 5e-5
    assert z == pytest.approx(part.grasp_point[2])
    assert taught.yaw_defined  # a 4:1 bar has an axis
    # Its grasp yaw is -90 deg: the bar lies along the grasp frame's (the image's) y axis.
    assert part.grasp_yaw_deg == pytest.approx(-90.0)
    assert abs(taught.yaw) == pytest.approx(math.pi / 2, abs=0.01)  # exact here; 0.6° < 1° scored


def test_feature_not_seen_is_bad_part_input():
    part = load_part("brass_block")
    part.visual_feature.color_rgb = [0.0, 0.0, 255.0]  # nothing blue in the picture
    with pytest.raises(InputError, match="visual_feature"):
        teach_feature(part, CAMERA)


def test_taught_aim_is_de_aliased_across_focal_lengths():
    """The blob centroid jumps by ~1 px as its edges cross pixel centres; the teach averages over
    sub-pixel shifts. Without it the 1 cm part's aim spread 0.70 mm over these focal scales
    (0.89 mm at 1.008 vs 0.35 at 1.0); with it 0.22 mm."""
    part = load_part("resin_part_1cm")
    half = math.radians(CAMERA.fov_y_deg) / 2.0
    xs = []
    for scale in (1.0, 1.008, 1.1, 1.2):
        fov = math.degrees(2.0 * math.atan(math.tan(half) / scale))
        taught = teach_feature(part, dataclasses.replace(CAMERA, fov_y_deg=fov))
        xs.append(taught.X_PF.translation()[0])
    assert max(xs) - min(xs) < 3e-4


def test_view_turned_off_the_pixel_rows_teaches_the_same_aim_at_every_focal_length():
    """Viewed along the pixel rows, the 1 cm bar's binary edges flip whole rows at once; turned
    -15° about the optical axis (its task's view), its aim spreads ~0.01 mm over focal scales
    (0.28 mm unturned) and its image angle is the unturned one minus the turn."""
    part = load_part("resin_part_1cm")
    half = math.radians(CAMERA.fov_y_deg) / 2.0
    straight = teach_feature(part, CAMERA)
    xs, yaws = [], []
    for scale in (0.8, 1.0, 1.008, 1.2):
        fov = math.degrees(2.0 * math.atan(math.tan(half) / scale))
        camera = dataclasses.replace(CAMERA, fov_y_deg=fov)
        taught = teach_feature(part, camera, view_yaw=math.radians(-15.0))
        xs.append(taught.X_PF.translation()[0])
        yaws.append(math.degrees(taught.yaw))
        # X_PF keeps the grasp frame's axes whatever the view's turn.
        assert (
            taught.X_PF.rotation()
            .InvertAndCompose(straight.X_PF.rotation())
            .IsNearlyIdentity(1e-12)
        )
    assert max(xs) - min(xs) < 5e-5
    # The image angle (a major axis: modulo 180°) is the unturned one plus 15°.
    assert all(
        abs((y - math.degrees(straight.yaw) - 15.0 + 90.0) % 180.0 - 90.0) < 0.1 for y in yaws
    )
