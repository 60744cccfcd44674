"""The station demo: simulate the scripted pick and write a picture of the final state.

Until the kitting task lands (issue 4) this is the README's "main job": it exercises the whole raw
data layer — arm, hand, suction, pad sensors, palm camera — and renders an overview picture with
a fixed scene camera (VTK, the same renderer as the palm camera).
"""

from __future__ import annotations

import time

import cv2
import numpy as np
from pydrake.geometry import ColorRenderCamera, Meshcat
from pydrake.math import RigidTransform, RotationMatrix

from drake_kitting.bench.station import DURATION, scripted_pick
from drake_kitting.config.scenario import CameraConfig, load_scenario
from drake_kitting.station.camera import render_camera_core


def look_at(eye, target) -> RigidTransform:
    """Camera pose at ``eye`` looking at ``target`` (camera z forward, y down, world z up)."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.column_stack([x, y, z])), eye)


def render_overview(rig, path: str, width: int = 800, height: int = 600) -> None:
    """Render the scene from a fixed viewpoint into a PNG file."""
    sg = rig.station.render_scene_graph
    core = render_camera_core(
        CameraConfig(width=width, height=height, fov_y_deg=50.0, near=0.05, far=5.0)
    )
    X_WC = look_at(eye=[1.25, -0.75, 0.75], target=[0.45, 0.0, 0.05])
    query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(rig.context))
    image = query.RenderColorImage(ColorRenderCamera(core, False), sg.world_frame_id(), X_WC)
    rgba = np.asarray(image.data)
    cv2.imwrite(path, cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGR))


def run_station_demo(
    scenario_path=None, duration: float = DURATION, picture="station.png", meshcat: bool = False
) -> dict:
    scenario = load_scenario(scenario_path)
    rig = scripted_pick(camera=True, scenario=scenario)
    if meshcat:
        print("meshcat:", Meshcat().web_url())
    z0 = rig.part_pose().translation()[2]
    t0 = time.perf_counter()
    lifted = 0.0
    for t in np.arange(0.5, duration + 1e-9, 0.5):
        rig.advance(float(t))
        lifted = max(lifted, rig.part_pose().translation()[2] - z0)
    wall = time.perf_counter() - t0
    render_overview(rig, picture)
    return {
        "sim_time_s": duration,
        "wall_time_s": wall,
        "real_time_factor": duration / wall,
        "part_lift_m": lifted,
    }
