"""Palm camera feature extraction (Δcam of eq. 5): synthetic images and a real Drake render."""

import math

import cv2
import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.common.yaml import yaml_load_typed
from pydrake.geometry import (
    Box,
    ClippingRange,
    ColorRenderCamera,
    Cylinder,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageRgba8U, RgbdSensor

from drake_kitting.errors import InputError
from drake_kitting.station.vision import (
    CameraFeatureExtractor,
    Features,
    FeatureSpec,
    extract_features,
    fit_plane,
    pixels_per_meter,
    validate_feature_spec,
    wrap_half_pi,
    wrap_period,
)

W, H = 320, 240
SHIFT = 8  # fractional bits for sub-pixel cv2 drawing
DARK = FeatureSpec(kind="dark_blob", tolerance=80.0, min_area_px=50.0, max_area_px=20000.0)


def red_blob(**fields) -> FeatureSpec:
    """The red patch drawn by :func:`rotated_rect`, as a colour-blob feature."""
    return FeatureSpec(kind="color_blob", color_rgb=[200.0, 40.0, 30.0], tolerance=40.0, **fields)


def _fx(value: float) -> int:
    return int(round(value * (1 << SHIFT)))


def disc_on_patch(center, radius, background=40, size=(W, H)) -> np.ndarray:
    """A black disc on a white patch on a dark 'conveyor' (RGBA), drawn anti-aliased."""
    w, h = size
    img = np.full((h, w, 4), 255, np.uint8)
    img[..., :3] = background
    cv2.rectangle(img, (w // 4, h // 6), (3 * w // 4, 5 * h // 6), (255, 255, 255, 255), -1)
    cv2.circle(
        img,
        (_fx(center[0]), _fx(center[1])),
        _fx(radius),
        (0, 0, 0, 255),
        -1,
        cv2.LINE_AA,
        SHIFT,
    )
    return img


def rect_corners(center, length, width, angle) -> np.ndarray:
    """The 4 corners [px] of a rectangle, long side at ``angle`` from +u towards +v."""
    a = np.array([math.cos(angle), math.sin(angle)]) * length / 2
    b = np.array([-math.sin(angle), math.cos(angle)]) * width / 2
    c = np.asarray(center, float)
    return np.array([c + a + b, c - a + b, c - a - b, c + a - b])


def rotated_rect(center, length, width, angle, color=(200, 40, 30), background=128):
    """A filled rectangle, long side at ``angle`` from +u towards +v, on a grey background."""
    img = np.full((H, W, 4), 255, np.uint8)
    img[..., :3] = background
    corners = rect_corners(center, length, width, angle)
    pts = np.round(corners * (1 << SHIFT)).astype(np.int32)
    cv2.fillPoly(img, [pts], (*color, 255), cv2.LINE_AA, SHIFT)
    return img


# ---------------------------------------------------------------- synthetic images


@pytest.mark.parametrize("center", [(160.0, 120.0), (171.3, 103.7), (140.55, 131.25)])
def test_disc_centroid(center):
    f = extract_features(disc_on_patch(center, 14.0), DARK)
    assert f.valid
    assert abs(f.centroid_px[0] - center[0]) < 0.5
    assert abs(f.centroid_px[1] - center[1]) < 0.5
    # Default reference: the image centre ((W-1)/2, (H-1)/2), Drake's principal point.
    assert f.du == pytest.approx(f.centroid_px[0] - (W - 1) / 2)
    assert f.dv == pytest.approx(f.centroid_px[1] - (H - 1) / 2)
    assert f.area_px == pytest.approx(math.pi * 14.0**2, rel=0.1)  # cv2 draws the rim too
    # A disc has no major axis: yaw is reported as 0, flagged undefined.
    assert not f.yaw_defined and f.dyaw == 0.0
    np.testing.assert_allclose(f.as_vector(), [1.0, f.du, f.dv, 0.0, 0.0])


def test_reference_px():
    spec = FeatureSpec(kind="dark_blob", tolerance=80.0, reference_px=[150.0, 110.0])
    f = extract_features(disc_on_patch((171.3, 103.7), 12.0), spec)
    assert f.valid
    assert f.du == pytest.approx(21.3, abs=0.5)
    assert f.dv == pytest.approx(-6.3, abs=0.5)


@pytest.mark.parametrize("deg", [0.0, 7.5, 30.0, 45.0, -20.0, 80.0, -89.0, 90.0])
def test_rotated_rectangle_yaw(deg):
    spec = red_blob(min_area_px=100.0, max_area_px=10000.0)
    center = (151.4, 128.8)
    f = extract_features(rotated_rect(center, 70.0, 28.0, math.radians(deg)), spec)
    assert f.valid and f.yaw_defined
    assert abs(f.centroid_px[0] - center[0]) < 0.5
    assert abs(f.centroid_px[1] - center[1]) < 0.5
    assert abs(math.degrees(wrap_half_pi(f.dyaw - math.radians(deg)))) < 1.0
    assert -math.pi / 2 < f.dyaw <= math.pi / 2


def test_yaw_relative_to_reference_is_wrapped():
    spec = red_blob(reference_yaw=math.radians(80.0))
    f = extract_features(rotated_rect((160, 120), 70.0, 28.0, math.radians(-85.0)), spec)
    # -85° - 80° = -165° ≡ +15° for an axis (no head or tail).
    assert math.degrees(f.dyaw) == pytest.approx(15.0, abs=1.0)


def test_color_blob_ignores_other_colours():
    spec = FeatureSpec(kind="color_blob", color_rgb=[30.0, 60.0, 220.0], tolerance=40.0)
    img = rotated_rect((100, 120), 80.0, 40.0, 0.3)  # red, larger
    cv2.circle(img, (230, 90), 15, (30, 60, 220, 255), -1)  # blue, the feature
    f = extract_features(img, spec)
    assert f.valid
    assert f.centroid_px == pytest.approx((230.0, 90.0), abs=0.5)
    # RGB (3-channel) input gives the same answer.
    f3 = extract_features(np.ascontiguousarray(img[..., :3]), spec)
    assert f3.centroid_px == pytest.approx(f.centroid_px)


def test_a_colour_blob_split_by_its_own_edge_line_is_one_blob():
    """A step of the part's own colour renders its edge as a line a pixel or two wide outside
    the tolerance; the mask's closing (``CLOSE_KERNEL``) keeps the part one blob, with the
    centroid and area of the whole (without it the larger piece alone: a 9 px jump)."""
    spec = red_blob(min_area_px=100.0, max_area_px=20000.0)
    whole = extract_features(rotated_rect((160.0, 120.0), 90.0, 40.0, 0.0), spec)
    for width in (1, 2):
        img = rotated_rect((160.0, 120.0), 90.0, 40.0, 0.0)
        img[:, 180 : 180 + width, :3] = (120, 30, 25)  # the step's shaded edge, out of tolerance
        f = extract_features(img, spec)
        assert f.valid
        assert f.centroid_px == pytest.approx(whole.centroid_px, abs=0.6)
        assert f.area_px == pytest.approx(whole.area_px, rel=0.01)
        pieces = cv2.connectedComponents(cv2.inRange(img[..., :3], (160, 0, 0), (240, 80, 70)))[0]
        assert pieces - 1 == 2  # the thresholded mask alone has two blobs


def test_largest_within_limits():
    img = disc_on_patch((130.0, 120.0), 20.0)
    cv2.circle(img, (200, 120), 8, (0, 0, 0, 255), -1)
    assert extract_features(img, DARK).centroid_px == pytest.approx((130.0, 120.0), abs=0.5)
    small_only = FeatureSpec(kind="dark_blob", tolerance=80.0, min_area_px=50.0, max_area_px=600)
    assert extract_features(img, small_only).centroid_px == pytest.approx((200.0, 120.0), abs=0.5)


def test_noise_specks_do_not_matter():
    rng = np.random.default_rng(1)
    img = disc_on_patch((171.3, 103.7), 14.0, background=255)
    specks = rng.random((H, W)) < 0.01
    img[specks, :3] = 0
    f = extract_features(img, DARK)
    assert f.valid
    assert f.centroid_px == pytest.approx((171.3, 103.7), abs=0.5)


def _assert_none(f: Features):
    assert not f.valid
    np.testing.assert_array_equal(f.as_vector(), np.zeros(5))


def test_no_feature_black_image():
    # Blackout: everything is "dark", one component that fills the frame (border, too large).
    _assert_none(extract_features(np.zeros((H, W, 4), np.uint8), DARK))
    color = FeatureSpec(kind="color_blob", color_rgb=[0.0, 0.0, 0.0], tolerance=20.0)
    _assert_none(extract_features(np.zeros((H, W, 4), np.uint8), color))


def test_no_feature_blank_image():
    _assert_none(extract_features(np.full((H, W, 4), 255, np.uint8), DARK))
    grey = np.full((H, W, 4), 128, np.uint8)
    red = red_blob()
    _assert_none(extract_features(grey, red))


def test_no_feature_cut_by_border():
    img = np.full((H, W, 4), 255, np.uint8)
    cv2.circle(img, (6, 120), 14, (0, 0, 0, 255), -1)  # left edge
    _assert_none(extract_features(img, DARK))
    img = np.full((H, W, 4), 255, np.uint8)
    cv2.circle(img, (160, H - 3), 14, (0, 0, 0, 255), -1)  # bottom edge
    _assert_none(extract_features(img, DARK))


def test_no_feature_too_small_or_too_large():
    img = disc_on_patch((160.0, 120.0), 3.0)  # ~28 px < 50
    _assert_none(extract_features(img, DARK))
    big = FeatureSpec(kind="dark_blob", tolerance=80.0, min_area_px=10.0, max_area_px=200.0)
    _assert_none(extract_features(disc_on_patch((160.0, 120.0), 14.0), big))


def test_rejects_wrong_image_type():
    with pytest.raises(ValueError):
        extract_features(np.zeros((H, W), np.uint8), DARK)
    with pytest.raises(ValueError):
        extract_features(np.zeros((H, W, 4), np.float32), DARK)


def test_wrap_half_pi():
    for a in np.linspace(-7.0, 7.0, 101):
        w = wrap_half_pi(a)
        assert -math.pi / 2 < w <= math.pi / 2
        assert math.sin(2 * (w - a)) == pytest.approx(0.0, abs=1e-9)  # same axis
    assert wrap_half_pi(math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_half_pi(-math.pi / 2) == pytest.approx(math.pi / 2)


def test_disc_in_sensor_noise():
    """The disc is found under Gaussian sensor noise (σ = 3 grey levels). Extraction's speed
    (≤ 1 ms at 320×240) is a figure of ``drake-kitting bench`` (``bench/vision.py``)."""
    img = disc_on_patch((171.3, 103.7), 14.0)
    img[..., :3] = np.clip(
        img[..., :3].astype(np.int16) + np.random.default_rng(0).normal(0, 3, (H, W, 1)), 0, 255
    ).astype(np.uint8)
    f = extract_features(img, DARK)
    assert f.valid
    # 0.5 px, as for the clean disc: σ = 3 against a 255-level edge moves it far less (0.05 px).
    assert f.centroid_px == pytest.approx((171.3, 103.7), abs=0.5)


# ---------------------------------------------------------------- spec loading and validation


def test_yaml_load_and_validate():
    spec = yaml_load_typed(
        schema=FeatureSpec,
        data="""
kind: color_blob
color_rgb: [200, 40, 30]
tolerance: 40
min_area_px: 100
max_area_px: 5000
reference_px: [150.5, 118]
reference_yaw: 0.1
""",
    )
    assert spec.color_rgb == [200.0, 40.0, 30.0] and spec.reference_px == [150.5, 118.0]
    validate_feature_spec(spec, "part.yaml", "visual_feature")
    validate_feature_spec(FeatureSpec(), "part.yaml", "visual_feature")  # defaults are valid


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"kind": "edge"}, "kind"),
        ({"kind": "color_blob", "color_rgb": [1.0, 2.0]}, "color_rgb"),
        ({"kind": "color_blob", "color_rgb": [1.0, 2.0, 300.0]}, "color_rgb"),
        ({"tolerance": -1.0}, "tolerance"),
        ({"tolerance": math.nan}, "tolerance"),
        ({"min_area_px": 0.0}, "min_area_px"),
        ({"min_area_px": math.inf}, "min_area_px"),
        ({"min_area_px": 100.0, "max_area_px": 50.0}, "max_area_px"),
        ({"max_area_px": math.inf}, "max_area_px"),
        ({"reference_px": [1.0]}, "reference_px"),
        ({"reference_px": [1.0, 2.0, 3.0]}, "reference_px"),
        ({"reference_px": [1.0, math.nan]}, "reference_px"),
        ({"reference_yaw": math.inf}, "reference_yaw"),
    ],
)
def test_validate_rejects(changes, field):
    spec = FeatureSpec(**changes)
    with pytest.raises(InputError) as err:
        validate_feature_spec(spec, "parts/pcb.yaml", "visual_feature")
    assert err.value.file == "parts/pcb.yaml"
    assert err.value.field == f"visual_feature.{field}"
    assert "\n" not in str(err.value)


def test_pixels_per_meter():
    info = CameraInfo(W, H, math.radians(75.0))
    ppm = pixels_per_meter(info, 0.1)
    assert ppm == pytest.approx([info.focal_x() / 0.1, info.focal_y() / 0.1])
    assert ppm[1] == pytest.approx((H / 2) / math.tan(math.radians(37.5)) / 0.1)
    with pytest.raises(ValueError):
        pixels_per_meter(info, 0.0)


# ---------------------------------------------------------------- real Drake render


class CountingImagePassThrough(LeafSystem):
    """Forwards an ImageRgba8U and counts how often its output was computed (= renders)."""

    def __init__(self):
        super().__init__()
        self.count = 0
        self._in = self.DeclareAbstractInputPort("color_image", AbstractValue.Make(ImageRgba8U()))
        self.DeclareAbstractOutputPort(
            "color_image", lambda: AbstractValue.Make(ImageRgba8U()), self._calc
        )

    def _calc(self, context, output):
        self.count += 1
        output.set_value(self._in.Eval(context))


CAMERA_HEIGHT = 0.101  # above the box top; the disc top is at 1 mm, so the depth is 0.100 m
DEPTH = 0.100
DISC_RADIUS = 0.010
RATE_HZ = 60.0


def _down_camera(builder, scene_graph, info, height):
    """An RgbdSensor (renderer "vtk") at ``height`` over the world origin, looking straight
    down (z_C = -z_W, x_C = x_W, y_C = -y_W), wired to ``scene_graph``; returns it and X_WC."""
    core = RenderCameraCore("vtk", info, ClippingRange(0.01, 2.0), RigidTransform())
    X_WC = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0.0, 0.0, height])
    sensor = builder.AddSystem(
        RgbdSensor(
            scene_graph.world_frame_id(),
            X_WC,
            ColorRenderCamera(core, False),
            DepthRenderCamera(core, DepthRange(0.01, 2.0)),
        )
    )
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor, X_WC


def build_rendered_scene():
    """Black Ø20 mm disc (free body, no gravity) on a white box, RgbdSensor 0.1 m above it."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    white = np.array([1.0, 1.0, 1.0, 1.0])
    plant.RegisterVisualGeometry(
        plant.world_body(), RigidTransform([0, 0, -0.01]), Box(0.2, 0.2, 0.02), "patch", white
    )
    disc = plant.AddRigidBody(
        "disc", SpatialInertia.SolidCylinderWithMass(0.01, DISC_RADIUS, 0.001, [0, 0, 1])
    )
    plant.RegisterVisualGeometry(
        disc,
        RigidTransform([0, 0, 0.0005]),
        Cylinder(DISC_RADIUS, 0.001),
        "disc",
        np.array([0.0, 0.0, 0.0, 1.0]),
    )
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])  # the disc stays put
    plant.Finalize()

    info = CameraInfo(W, H, math.radians(75.0))
    sensor, _ = _down_camera(builder, scene_graph, info, CAMERA_HEIGHT)
    counter = builder.AddSystem(CountingImagePassThrough())
    builder.Connect(sensor.color_image_output_port(), counter.get_input_port())
    spec = FeatureSpec(kind="dark_blob", tolerance=80.0, min_area_px=50.0, max_area_px=20000.0)
    extractor = builder.AddSystem(CameraFeatureExtractor(spec, rate_hz=RATE_HZ))
    builder.Connect(counter.get_output_port(), extractor.GetInputPort("color_image"))
    builder.ExportInput(extractor.GetInputPort("enable"), "enable")
    builder.ExportOutput(extractor.GetOutputPort("camera_features"), "camera_features")
    diagram = builder.Build()
    return diagram, plant, disc, counter, info


@pytest.fixture(scope="module")
def rendered_scene():
    return build_rendered_scene()


def _run(rendered_scene, enable: float, disc_y: float, periods: int = 3):
    diagram, plant, disc, counter, _ = rendered_scene
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("enable").FixValue(context, [enable])
    plant.SetFreeBodyPose(plant.GetMyContextFromRoot(context), disc, RigidTransform([0, disc_y, 0]))
    counter.count = 0
    simulator.Initialize()
    simulator.AdvanceTo(periods / RATE_HZ + 1e-4)
    return simulator, diagram.GetOutputPort("camera_features").Eval(context).copy(), counter.count


def test_drake_render_moves_by_predicted_pixels(rendered_scene):
    info = rendered_scene[4]
    _, at0, renders = _run(rendered_scene, 1.0, 0.0)
    assert renders >= 3
    _, at5, _ = _run(rendered_scene, 1.0, 0.005)
    assert at0[0] == 1.0 and at5[0] == 1.0
    # On the optical axis (within a pixel: VTK's rasterisation is within half a pixel).
    assert abs(at0[1]) < 1.0 and abs(at0[2]) < 1.0
    predicted = info.focal_y() * 0.005 / DEPTH  # ~7.8 px
    assert predicted == pytest.approx(pixels_per_meter(info, DEPTH)[1] * 0.005)
    # +5 mm in world y is -5 mm in camera y (the camera looks down): v decreases.
    dv = at5[2] - at0[2]
    # 10 %: a wrong focal length or depth fails; the render moves 7.818 px for 7.819 here.
    assert dv == pytest.approx(-predicted, rel=0.10)
    assert abs(at5[1] - at0[1]) < 0.1 * predicted


def test_drake_no_render_when_disabled(rendered_scene):
    simulator, out, renders = _run(rendered_scene, 0.0, 0.0, periods=4)
    assert renders == 0
    np.testing.assert_array_equal(out, np.zeros(5))
    # Turning it on renders at the next update; turning it off reads valid = 0 at once.
    diagram = rendered_scene[0]
    context = simulator.get_mutable_context()
    port = diagram.GetInputPort("enable")
    port.FixValue(context, [1.0])
    # The first update after switching on only arms (a held frame may predate the switch).
    simulator.AdvanceTo(context.get_time() + 1.0 / RATE_HZ)
    assert rendered_scene[3].count == 0
    assert diagram.GetOutputPort("camera_features").Eval(context)[0] == 0.0
    simulator.AdvanceTo(context.get_time() + 1.0 / RATE_HZ)
    assert rendered_scene[3].count >= 1
    assert diagram.GetOutputPort("camera_features").Eval(context)[0] == 1.0
    port.FixValue(context, [0.0])
    assert diagram.GetOutputPort("camera_features").Eval(context)[0] == 0.0


def test_extractor_selects_the_feature_by_enable_value():
    """enable = k looks for specs[k - 1]; switching k reports nothing stale from the other."""
    img = disc_on_patch((150.0, 110.0), 12.0)
    red = FeatureSpec(
        kind="color_blob",
        color_rgb=[200, 40, 30],
        tolerance=40.0,
        min_area_px=50.0,
        max_area_px=20000.0,
    )
    cv2.rectangle(img, (200, 60), (230, 80), (200, 40, 30, 255), -1)
    extractor = CameraFeatureExtractor([DARK, red], rate_hz=RATE_HZ)
    assert [s.kind for s in extractor.specs] == ["dark_blob", "color_blob"]
    context = extractor.CreateDefaultContext()
    image = ImageRgba8U(W, H)
    image.mutable_data[:] = img
    extractor.GetInputPort("color_image").FixValue(context, image)
    enable = extractor.GetInputPort("enable")
    out = extractor.GetOutputPort("camera_features")
    simulator = Simulator(extractor, context)
    enable.FixValue(context, [1.0])
    simulator.AdvanceTo(2.5 / RATE_HZ)
    valid, du, dv, _, _ = out.Eval(context)
    assert valid == 1.0
    assert (du, dv) == pytest.approx((150.0 - 159.5, 110.0 - 119.5), abs=0.2)
    # The part's feature (2): nothing (not the disc) until an update after the one that arms.
    enable.FixValue(context, [2.0])
    assert out.Eval(context)[0] == 0.0
    simulator.AdvanceTo(context.get_time() + 1.0 / RATE_HZ)
    assert out.Eval(context)[0] == 0.0
    simulator.AdvanceTo(context.get_time() + 1.0 / RATE_HZ)
    valid, du, dv, _, _ = out.Eval(context)
    assert valid == 1.0
    assert (du, dv) == pytest.approx((215.0 - 159.5, 70.0 - 119.5), abs=0.6)


@pytest.mark.parametrize("deg", [-40.0, -12.5, 0.0, 7.5, 30.0, 44.0])
def test_square_yaw_modulo_quarter_turn(deg):
    """A square has no major axis: its yaw comes from its 4-fold moment, modulo 90°."""
    spec = red_blob(min_area_px=30.0, max_area_px=10000.0)
    f = extract_features(rotated_rect((151.4, 128.8), 20.0, 19.2, math.radians(deg)), spec)
    assert f.valid and f.yaw_defined
    assert f.yaw_period == pytest.approx(math.pi / 2)
    assert -math.pi / 4 < f.dyaw <= math.pi / 4
    assert abs(math.degrees(wrap_period(f.dyaw - math.radians(deg), math.pi / 2))) < 1.0


def test_disc_has_no_square_yaw():
    for radius in (6.0, 10.0, 20.0):
        f = extract_features(disc_on_patch((160.3, 120.6), radius), DARK)
        assert f.valid and not f.yaw_defined and f.dyaw == 0.0


@pytest.mark.parametrize("angle_deg", [0.0, 20.0, 47.0, 90.0])
def test_a_shifted_reference_scales_with_the_dark_blob_s_covered_area(angle_deg):
    """The shift of a reference (the mark seen beside a held part) scales with the feature's
    size as seen; a dark bar's blended edge pixels are weighed by how much of them it covers
    (the threshold alone dropped them: the guide mark read 3.3 % small, 2.1 mm of a 63 mm
    shift)."""
    length, width = 28.8, 7.2  # the guide mark from 126 mm
    # Drawn 8 times finer and averaged down: each edge pixel's grey is the share it covers.
    k = 8
    fine = np.full((H * k, W * k, 4), 255, np.uint8)
    angle = math.radians(angle_deg)
    corners = rect_corners([150.3, 118.6], length, width, angle) + 0.5  # pixel centres
    pts = np.round(corners * k * (1 << SHIFT)).astype(np.int32)
    cv2.fillPoly(fine, [pts], (0, 0, 0, 255), cv2.LINE_8, SHIFT)
    img = cv2.resize(fine, (W, H), interpolation=cv2.INTER_AREA)
    # Its size as drawn (the fine raster's own edges make it 1-3 % larger than length · width).
    true_size = math.sqrt(float(np.sum(255.0 - img[..., 0])) / 255.0)
    spec = FeatureSpec(
        kind="dark_blob",
        tolerance=60.0,
        min_area_px=20.0,
        max_area_px=5000.0,
        reference_shift_px=[-76.0, 0.0],
        reference_size_px=true_size,
    )
    f = extract_features(img, spec)
    assert f.valid
    # The threshold's pixel count is short of the bar's area, the coverage is not.
    assert math.sqrt(f.area_px) / true_size < 0.98  # 0.90-0.97 measured
    # du = u − (u_centre + scale · shift): the scale the shift was applied with.
    scale = (f.centroid_px[0] - f.du - (W - 1) / 2.0) / -76.0
    assert scale == pytest.approx(1.0, abs=0.003)  # the shift as the bar's true size gives it


def test_a_yaw_window_picks_the_bar_not_a_larger_blob_of_another_shape():
    """The guide mark (a bar) beside a larger dark blob (a hollow part's shadowed inside): the
    largest blob is the other; within ``max_yaw_error`` of the bar's angle, the bar."""
    img = np.full((H, W, 4), 255, np.uint8)
    cv2.rectangle(img, (200, 60), (216, 76), (0, 0, 0, 255), -1)  # 17 x 17 px, no major axis
    angle = math.radians(20.0)
    corners = rect_corners([120.0, 150.0], 28.0, 7.0, angle)
    cv2.fillPoly(img, [np.round(corners).astype(np.int32)], (0, 0, 0, 255))
    spec = FeatureSpec(kind="dark_blob", tolerance=60.0, min_area_px=20.0, max_area_px=5000.0)
    assert extract_features(img, spec).centroid_px[0] > 190.0  # the larger square
    bar = FeatureSpec(**{**spec.__dict__, "reference_yaw": angle, "max_yaw_error": 0.2})
    f = extract_features(img, bar)
    assert f.valid and abs(f.centroid_px[0] - 120.0) < 1.0 and abs(f.centroid_px[1] - 150.0) < 1.0
    assert abs(f.dyaw) < 0.05
    # Turned out of the window, the bar is not the feature either.
    off = FeatureSpec(**{**spec.__dict__, "reference_yaw": angle + 0.5, "max_yaw_error": 0.2})
    assert not extract_features(img, off).valid


# ---------------------------------------------------------------- the fixture's plane (depth)

PLANE_TILT = math.radians(1.5)  # the fixture's roll, about world x
PLANE_DEPTH = 0.130  # the camera's height over the plane's point under it
PLANE_GATE = 0.004


def build_plane_scene(focal_scale: float = 1.0):
    """A white plate rolled 1.5° with a black bar on it, a 6 mm wall and a grey box 30 mm nearer
    (the held part) in view, seen by an RgbdSensor 130 mm above, looking straight down; the
    extractor fits the plate with the pinhole ``focal_scale`` times the true one. Returns the
    diagram, the true camera info and X_WC."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    X_WF = RigidTransform(RotationMatrix.MakeXRotation(PLANE_TILT), [0.0, 0.0, 0.0])
    world = plant.world_body()

    def box(name, xyz, size, rgba):
        plant.RegisterVisualGeometry(world, X_WF @ RigidTransform(xyz), Box(*size), name, rgba)

    box("plate", [0, 0, -0.0075], [0.3, 0.3, 0.015], np.array([1.0, 1.0, 1.0, 1.0]))
    box("bar", [0.005, 0.004, 0.00025], [0.024, 0.006, 0.0005], np.array([0.0, 0.0, 0.0, 1.0]))
    box("wall", [-0.045, 0.0, 0.003], [0.008, 0.2, 0.006], np.array([0.9, 0.9, 0.9, 1.0]))
    box("held", [0.03, -0.025, 0.045], [0.03, 0.03, 0.03], np.array([0.5, 0.5, 0.5, 1.0]))
    plant.Finalize()
    info = CameraInfo(W, H, math.radians(60.0))
    sensor, X_WC = _down_camera(builder, scene_graph, info, PLANE_DEPTH)
    # The bar (along x_W: image angle 0), not the held box's or the wall's shaded sides.
    spec = FeatureSpec(
        kind="dark_blob",
        tolerance=60.0,
        min_area_px=20.0,
        max_area_px=5000.0,
        max_yaw_error=0.2,
        plane_gate_m=PLANE_GATE,
    )
    extractor = builder.AddSystem(
        CameraFeatureExtractor(
            spec,
            rate_hz=RATE_HZ,
            focal_px=info.focal_x() * focal_scale,
            centre_px=((W - 1) / 2.0, (H - 1) / 2.0),
        )
    )
    builder.Connect(sensor.color_image_output_port(), extractor.GetInputPort("color_image"))
    builder.Connect(sensor.depth_image_32F_output_port(), extractor.GetInputPort("depth_image"))
    builder.ExportInput(extractor.GetInputPort("enable"), "enable")
    builder.ExportOutput(extractor.GetOutputPort("camera_plane"), "camera_plane")
    return builder.Build(), info, X_WC, X_WF


def _plane_seen(focal_scale: float = 1.0, enable: float = 1.0):
    diagram, info, X_WC, X_WF = build_plane_scene(focal_scale)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("enable").FixValue(context, [enable])
    simulator.AdvanceTo(2.5 / RATE_HZ)
    return diagram.GetOutputPort("camera_plane").Eval(context).copy(), X_WC, X_WF


def test_the_fixture_s_plane_is_read_from_the_depth_image_past_a_held_part_and_a_wall():
    """The plate's true plane in the camera frame: n = R_CW z_F (away from the camera), d its
    distance. The held part (30 mm nearer), the wall's top (6 mm up) and the bar (0.5 mm proud)
    must not pull it."""
    plane, X_WC, X_WF = _plane_seen()
    assert plane[0] == 1.0
    n_true = X_WC.rotation().inverse() @ -X_WF.rotation().matrix()[:, 2]
    d_true = float(n_true @ (X_WC.inverse() @ X_WF.translation()))
    assert np.degrees(np.arccos(np.clip(plane[1:4] @ n_true, -1, 1))) < 0.05
    assert plane[4] == pytest.approx(d_true, abs=5e-5)
    assert d_true == pytest.approx(PLANE_DEPTH * math.cos(PLANE_TILT), abs=1e-9)  # as meant


def test_a_wrong_focal_length_tilts_the_plane_but_keeps_its_depth_on_the_optical_axis():
    """Back-projected with a focal 20 % long, the plane's slope reads 20 % steep, while where it
    crosses the optical axis (d / n_z) stays: the height the controller uses is measured along
    the axis, whatever the camera's scale error."""
    true, _, _ = _plane_seen(1.0)
    wrong, _, _ = _plane_seen(1.2)
    assert wrong[0] == 1.0
    assert wrong[4] / wrong[3] == pytest.approx(true[4] / true[3], abs=5e-5)
    slope = lambda p: math.hypot(p[1], p[2]) / p[3]  # noqa: E731
    assert slope(true) == pytest.approx(math.tan(PLANE_TILT), rel=0.01)
    assert slope(wrong) == pytest.approx(1.2 * slope(true), rel=0.01)


def test_no_plane_without_the_feature_or_a_depth_image():
    plane, _, _ = _plane_seen(enable=0.0)
    np.testing.assert_array_equal(plane, np.zeros(5))
    f = extract_features(rotated_rect((160.0, 120.0), 40.0, 12.0, 0.3, color=(0, 0, 0)), DARK)
    np.testing.assert_array_equal(
        fit_plane(np.full((H, W), np.inf), f, 0.004, 200.0, (159.5, 119.5)), np.zeros(5)
    )
    np.testing.assert_array_equal(
        fit_plane(np.full((H, W), 0.1), Features.none(), 0.004, 200.0, (159.5, 119.5)), np.zeros(5)
    )
