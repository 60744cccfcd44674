"""The palm camera (raw data layer): an ``RgbdSensor`` that renders only when asked to.

``RgbdSensor``'s output ports render lazily, when evaluated. ``CameraShutter`` evaluates it at the
camera's frame rate *only while its ``camera_enable`` input is on* (the controller turns it on in
vision phases, i_VFB = 1) and holds the last frame; so a whole kitting cycle renders only during
the phases that look.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageRgba8U, RgbdSensor

from drake_kitting.station.scenario import CameraConfig

RENDERER = "drake_kitting_vtk"


def camera_info(config: CameraConfig) -> CameraInfo:
    """The pinhole intrinsics of the palm camera."""
    return CameraInfo(config.width, config.height, np.radians(config.fov_y_deg))


def add_palm_camera(builder, plant, scene_graph, config: CameraConfig) -> RgbdSensor:
    """Add the renderer and an RgbdSensor on the hand's ``palm_camera`` frame."""
    if not scene_graph.HasRenderer(RENDERER):
        scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
    frame = plant.GetFrameByName("palm_camera", plant.GetModelInstanceByName("hand"))
    core = RenderCameraCore(
        RENDERER, camera_info(config), ClippingRange(config.near, config.far), RigidTransform()
    )
    sensor = RgbdSensor(
        plant.GetBodyFrameIdOrThrow(frame.body().index()),
        frame.GetFixedPoseInBodyFrame(),
        ColorRenderCamera(core, False),
        DepthRenderCamera(core, DepthRange(config.near, config.far)),
    )
    sensor.set_name("palm_camera")
    builder.AddSystem(sensor)
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor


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
