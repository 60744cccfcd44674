"""The palm camera (raw data layer): an ``RgbdSensor`` that renders only when asked to.

``RgbdSensor``'s output ports render lazily, when evaluated. ``CameraShutter`` evaluates it at the
camera's frame rate *only while its ``camera_enable`` input is on* (the controller turns it on in
vision phases, i_VFB = 1) and holds the last frame; so a whole kitting cycle renders only during
the phases that look.

The renderer lives in a *second* ``SceneGraph`` (``render_scene_graph``) that mirrors the plant's
perception geometry, its frame poses read from the plant's (sampled) body poses. A render engine
registered with the plant's own SceneGraph has its poses pushed on every pose update, i.e. every
contact query of every plant step (≈ 0.25 ms a step here) although frames are taken at 60 Hz; the
mirror's poses are computed only when a frame is rendered.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    MakeRenderEngineVtk,
    PerceptionProperties,
    RenderCameraCore,
    RenderEngineVtkParams,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageRgba8U, RgbdSensor

from drake_kitting.config.scenario import CameraConfig

RENDERER = "drake_kitting_vtk"


def camera_info(config: CameraConfig) -> CameraInfo:
    """The pinhole intrinsics of the palm camera: the true camera's (``focal_scale`` applied,
    ``CameraConfig.true_fov_y_deg``), which renders; the phases' K_cam are the nominal one's
    (``CameraConfig.nominal_focal_px``)."""
    return CameraInfo(config.width, config.height, np.radians(config.true_fov_y_deg()))


def add_renderer(scene_graph: SceneGraph) -> None:
    """Register the cameras' renderer on ``scene_graph``: VTK with its defaults, as RENDERER."""
    scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))


def render_camera_core(config: CameraConfig) -> RenderCameraCore:
    """RENDERER with ``config``'s intrinsics and clipping range (sensor = camera frame)."""
    return RenderCameraCore(
        RENDERER, camera_info(config), ClippingRange(config.near, config.far), RigidTransform()
    )


def make_rgbd_sensor(parent_id, X_PC: RigidTransform, config: CameraConfig) -> RgbdSensor:
    """An RgbdSensor at ``X_PC`` in the geometry frame ``parent_id``, rendered by RENDERER with
    ``config``'s intrinsics: the palm camera, and the teaching and benchmark scenes' cameras."""
    core = render_camera_core(config)
    return RgbdSensor(
        parent_id,
        X_PC,
        ColorRenderCamera(core, False),
        DepthRenderCamera(core, DepthRange(config.near, config.far)),
    )


class _MirrorPoses(LeafSystem):
    """Plant body poses → the frame poses of the render SceneGraph's mirrored bodies."""

    def __init__(self, plant, frames):
        super().__init__()
        self._frames = list(frames)  # (body index, render frame id)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: Value(FramePoseVector()), self._calc
        )

    def _calc(self, context, output):
        poses = self._poses.Eval(context)
        fpv = output.get_mutable_value()
        for body_index, frame_id in self._frames:
            fpv.set_value(frame_id, poses[body_index])


def add_render_scene_graph(builder, plant, scene_graph) -> tuple[SceneGraph, dict]:
    """A SceneGraph holding the renderer and a copy of the plant's perception geometry.

    Returns it and a map from plant body index to its frame id there (world: the world frame).
    """
    render_sg = builder.AddSystem(SceneGraph())
    render_sg.set_name("render_scene_graph")
    add_renderer(render_sg)
    source = render_sg.RegisterSource("plant_mirror")
    inspector = scene_graph.model_inspector()
    world = plant.world_body().index()
    frame_of = {world: render_sg.world_frame_id()}
    for gid in inspector.GetAllGeometryIds(Role.kPerception):
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
        instance = GeometryInstance(
            inspector.GetPoseInFrame(gid), inspector.GetShape(gid), inspector.GetName(gid)
        )
        instance.set_perception_properties(
            PerceptionProperties(inspector.GetPerceptionProperties(gid))
        )
        if body.index() not in frame_of:
            frame_of[body.index()] = render_sg.RegisterFrame(
                source, GeometryFrame(f"{body.name()}_{int(body.index())}")
            )
        if body.index() == world:
            render_sg.RegisterAnchoredGeometry(source, instance)
        else:
            render_sg.RegisterGeometry(source, frame_of[body.index()], instance)
    mirror = builder.AddSystem(
        _MirrorPoses(plant, [(b, f) for b, f in frame_of.items() if b != world])
    )
    mirror.set_name("render_pose_mirror")
    builder.Connect(plant.get_body_poses_output_port(), mirror.get_input_port())
    builder.Connect(mirror.get_output_port(), render_sg.get_source_pose_port(source))
    return render_sg, frame_of


def add_palm_camera(builder, plant, scene_graph, config: CameraConfig):
    """Add the render SceneGraph and an RgbdSensor on the hand's ``palm_camera`` frame.

    Returns (sensor, render SceneGraph).
    """
    render_sg, frame_of = add_render_scene_graph(builder, plant, scene_graph)
    frame = plant.GetFrameByName("palm_camera", plant.GetModelInstanceByName("hand"))
    sensor = make_rgbd_sensor(
        frame_of[frame.body().index()], frame.GetFixedPoseInBodyFrame(), config
    )
    sensor.set_name("palm_camera")
    builder.AddSystem(sensor)
    builder.Connect(render_sg.get_query_output_port(), sensor.query_object_input_port())
    return sensor, render_sg


class CameraShutter(LeafSystem):
    """Samples ``color_image`` at ``rate_hz`` while ``camera_enable`` > 0.5; holds the last frame.

    Output ``camera_image`` (ImageRgba8U; black before the first frame), ``camera_frame_count``
    (1: frames taken so far — the number of renders this shutter caused).
    """

    def __init__(self, config: CameraConfig):
        super().__init__()
        blank = ImageRgba8U(config.width, config.height)
        self._image_in = self.DeclareAbstractInputPort("color_image", Value(blank))
        self._enable = self.DeclareVectorInputPort("camera_enable", 1)
        self._frame = self.DeclareAbstractState(Value(blank))
        self._count = self.DeclareDiscreteState(1)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / config.rate_hz, 0.0, self._shoot)
        self.DeclareStateOutputPort("camera_image", self._frame)
        self.DeclareStateOutputPort("camera_frame_count", self._count)

    def _shoot(self, context, state):
        if self._enable.Eval(context)[0] <= 0.5:
            return
        image = self._image_in.Eval(context)
        state.get_mutable_abstract_state(int(self._frame)).set_value(image)
        counter = state.get_mutable_discrete_state(int(self._count))
        counter.SetAtIndex(0, counter.GetAtIndex(0) + 1.0)
