"""Teaching a part's visual feature: where the palm camera must be for the feature to be centred.

The pick-side camera error of eq. (5) (Abe et al. §3.3) is "the hand's grasp point vs. the
part's grasp point" in the image. Our feature extractor (``station/vision.py``) finds the
feature blob's centroid and axis, not the grasp point, and the two differ (the 1 cm part's
suction spot is 7 mm off its silhouette's centre; a PCB's components occlude part of the board).
So, as a real cell is taught once per part type, we *teach* each part: render the part alone on
the belt with the palm camera's intrinsics, looking down along the grasp frame's approach axis,
and move the virtual camera until the feature is centred. The result, ``X_PF``, is the camera's
aim point on the feature in the part frame (axes: the grasp frame's), and the feature's image
yaw there. The upper system passes ``X_PF`` to the controller (``feature_point``) beside the
grasp point; a vision phase at the pick then aims the camera at the given pick pose ∘ X_PF, the
visual feedback centres the feature, and what that correction was corrects the pick pose
(``pick_by_view``, ``controller/abstraction.py``).

Taught at the height of the task's view phase (its offset along the approach; default
:data:`TEACH_HEIGHT`): the centroid of an uneven feature moves with the height through
perspective (the 1 cm part's boss and sides: 0.29 mm at 60 mm, 0.35 at 100, 0.16 at 140).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_kitting.config.part import PartSpec, grasp_pose_in_part
from drake_kitting.config.part_sdf import part_sdf
from drake_kitting.config.scenario import CameraConfig
from drake_kitting.errors import InputError
from drake_kitting.paths import register_package
from drake_kitting.station.camera import add_renderer, camera_info, make_rgbd_sensor
from drake_kitting.station.fixture import cell_model_url
from drake_kitting.station.vision import FeatureSpec, extract_features, wrap_period

#: Camera height above the feature while teaching [m].
TEACH_HEIGHT = 0.10
#: Stop when the feature is centred within this many pixels (a PCB's many component edges make
#: its centroid alias by about ±0.25 px under sub-pixel moves: 0.15 mm at 0.1 m).
CENTRED_PX = 0.25
#: Sub-pixel shifts [px] (each axis; their grid) over which the taught centroid is averaged.
DEALIAS_PX = (-0.375, -0.125, 0.125, 0.375)


@dataclass
class TaughtFeature:
    """A part's taught visual feature."""

    #: The camera's aim point on the feature, in the part frame; axes those of the grasp frame
    #: (z down along the approach), so ``X_WP_given @ X_PF`` is the camera's target at the view.
    X_PF: RigidTransform
    #: The feature blob's axis angle in the image at the taught view [rad] (``reference_yaw``).
    yaw: float
    #: Whether the blob has a defined axis (elongated enough; else yaw is not used).
    yaw_defined: bool
    #: Blob area in pixels at the taught view.
    area_px: float
    #: Renders it took.
    renders: int


def feature_spec(part: PartSpec) -> FeatureSpec:
    """The part file's visual feature as the extractor's :class:`FeatureSpec`."""
    f = part.visual_feature
    return FeatureSpec(
        kind=f.kind,
        color_rgb=list(f.color_rgb),
        tolerance=float(f.tolerance),
        min_area_px=float(f.min_area_px),
        max_area_px=float(f.max_area_px),
    )


_TARGET_SDF = """<?xml version="1.0"?>
<sdf version="1.9"><model name="calibration_disc"><link name="disc">
  <visual name="v"><pose>0 0 0.0005 0 0 0</pose>
    <geometry><cylinder><radius>0.01</radius><length>0.001</length></cylinder></geometry>
    <material><diffuse>0 0 0 1</diffuse></material></visual>
</link></model></sdf>"""
_DISC = FeatureSpec(kind="dark_blob", tolerance=60.0, min_area_px=20.0, max_area_px=1e5)


class _Scene:
    """The belt, one free body on it, and a camera fixed in world looking down along ``R``."""

    def __init__(self, sdf: str, camera: CameraConfig, R: RotationMatrix, z_camera: float):
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        parser = Parser(plant)
        register_package(parser)
        (conveyor,) = parser.AddModels(url=cell_model_url("conveyor"))
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("belt_top", conveyor))
        (instance,) = parser.AddModelsFromString(sdf, "sdf")
        self.body = plant.get_body(plant.GetBodyIndices(instance)[0])
        plant.Finalize()
        add_renderer(scene_graph)
        self.X_WC = RigidTransform(R, [0.0, 0.0, z_camera])
        self.sensor = builder.AddSystem(
            make_rgbd_sensor(scene_graph.world_frame_id(), self.X_WC, camera)
        )
        builder.Connect(scene_graph.get_query_output_port(), self.sensor.query_object_input_port())
        self.plant = plant
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.info = camera_info(camera)

    def look(self, p_WB, spec: FeatureSpec):
        """Put the body at ``p_WB`` (no rotation); the features found and the depth there."""
        plant_context = self.plant.GetMyContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(plant_context, self.body, RigidTransform(p_WB))
        sensor_context = self.sensor.GetMyContextFromRoot(self.context)
        rgba = self.sensor.color_image_output_port().Eval(sensor_context).data
        found = extract_features(rgba, spec)
        depth = math.nan
        if found.valid:
            u, v = found.centroid_px
            d = self.sensor.depth_image_32F_output_port().Eval(sensor_context).data
            depth = float(d[min(round(v), d.shape[0] - 1), min(round(u), d.shape[1] - 1), 0])
        return found, depth


@functools.cache
def _optical_centre(camera_key: tuple) -> tuple[float, float]:
    camera = CameraConfig(*camera_key)
    down = RotationMatrix.MakeXRotation(math.pi)
    scene = _Scene(_TARGET_SDF, camera, down, TEACH_HEIGHT)
    found, _ = scene.look([0.0, 0.0, 0.0], _DISC)
    if not found.valid:  # pragma: no cover - the disc is always in view
        raise RuntimeError("camera calibration: the calibration disc was not seen")
    return found.centroid_px


def optical_centre(camera: CameraConfig) -> tuple[float, float]:
    """The renderer's optical centre in pixels, measured: a disc on the optical axis, seen.

    Why measured: Drake's VTK renderer draws the optical axis at ``(W/2 - 1, H/2 - 1)`` in
    OpenCV pixel coordinates (pixel centres at integers), half a pixel from ``CameraInfo``'s
    ``center_x/center_y`` = ``(W - 1)/2``; 0.3 mm at 0.1 m with the default camera. A real
    camera's principal point is calibrated, too. Every feature spec's ``reference_px`` is set
    to it (``kitting/trial.py``), so centring a feature puts it on the optical axis.
    """
    key = tuple(getattr(camera, f.name) for f in dataclasses.fields(camera))
    return _optical_centre(key)


def teach_feature(
    part: PartSpec,
    camera: CameraConfig,
    height: float = TEACH_HEIGHT,
    max_renders: int = 8,
    view_yaw: float = 0.0,
) -> TaughtFeature:
    """Render ``part`` on the belt and centre the palm camera on its feature (see module doc).

    ``view_yaw`` [rad]: the camera turned about its optical axis from the grasp frame's axes,
    as the task's view phase turns it (its offset's yaw); the taught yaw is the feature's
    image angle in that view. ``X_PF`` keeps the grasp frame's axes.
    Raises :class:`InputError` naming the part file's ``visual_feature`` when the feature is not
    found in the part's own picture (a part file whose feature cannot be seen is bad input).
    """
    X_PG = grasp_pose_in_part(part)
    R_G = X_PG.rotation()
    R = R_G @ RotationMatrix.MakeZRotation(view_yaw)  # the camera's axes
    g_z = float(X_PG.translation()[2])
    # The camera is fixed in world, looking down along the grasp frame's approach axis (+z_C =
    # z_G); the part is moved under it: the same relative views as moving the camera, and the
    # belt is uniform around it.
    scene = _Scene(part_sdf(part, "taught_part"), camera, R, height + g_z)
    spec = feature_spec(part)
    spec.reference_px = list(optical_centre(camera))
    focal = (scene.info.focal_x(), scene.info.focal_y())
    # The camera's aim in the part frame, started at the grasp point.
    aim = X_PG.translation().copy()
    depth = height
    for renders in range(1, max_renders + 1):  # noqa: B007 (reported)
        # p_WP = p_WC - p_PC with R_WP = I; its z is 0: the part rests on the belt top.
        found, z = scene.look(scene.X_WC.translation() - (aim - R.col(2) * height), spec)
        if not found.valid:
            raise InputError(
                part.name,
                "visual_feature",
                f"the part's feature is not found in its own picture from {height * 1e3:.0f} mm "
                "above the grasp point (check kind, color_rgb, tolerance, min/max_area_px)",
            )
        if math.isfinite(z) and z > 0.0:
            depth = z
        if abs(found.du) <= CENTRED_PX and abs(found.dv) <= CENTRED_PX:
            break
        # Move the aim so that the centroid comes to the optical axis (pinhole, at its depth).
        step = np.array([found.du * depth / focal[0], found.dv * depth / focal[1], 0.0])
        aim = aim + R.multiply(step)
    # De-alias: the centroid of a rendered blob jumps by up to ~1 px as its edges cross pixel
    # centres (the 1 cm part's taught aim moved 0.1..0.9 mm, 0.2..1.5 px, for camera focal
    # scales 0.9..1.2, non-monotonically; its alignment in the cell, at another sub-pixel
    # phase, then stopped that far from the taught aim). Average the centroid's offset from
    # the optical axis over a grid of sub-pixel shifts of the part (each shift's own image
    # motion, pinhole at `depth`, subtracted) and move the aim by that mean.
    offsets, yaws = [], []
    for a in DEALIAS_PX:
        for b in DEALIAS_PX:
            shift = np.array([a * depth / focal[0], b * depth / focal[1], 0.0])
            # Aiming at aim + R·shift moves the feature's image by -(a, b) px.
            seen, _ = scene.look(
                scene.X_WC.translation() - (aim + R.multiply(shift) - R.col(2) * height), spec
            )
            renders += 1
            if seen.valid:
                offsets.append((seen.du + a, seen.dv + b))
                yaws.append(wrap_period(seen.dyaw - found.dyaw, found.yaw_period))
    if offsets:
        mean_du, mean_dv = np.mean(offsets, axis=0)
        aim = aim + R.multiply(
            np.array([mean_du * depth / focal[0], mean_dv * depth / focal[1], 0.0])
        )
    # F: on the centred camera's optical axis, at the grasp point's height (the camera is
    # `height` above it along -z_G, as at the view phase); `depth` is unused beyond the steps.
    p_PF = aim
    # The yaw de-aliased likewise: the mean over the shifts (each near the centred render's).
    yaw = found.dyaw + spec.reference_yaw + (float(np.mean(yaws)) if yaws else 0.0)
    return TaughtFeature(
        X_PF=RigidTransform(R_G, p_PF),
        yaw=float(yaw),
        yaw_defined=bool(found.yaw_defined),
        area_px=float(found.area_px),
        renders=renders,
    )
