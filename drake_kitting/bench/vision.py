"""Time the palm camera feature extraction against the paper's 1 ms budget per frame.

Run ``python -m drake_kitting.bench.vision [--repeats N] [--frame synthetic|rendered]``;
it prints a JSON dict. Only :func:`~drake_kitting.station.vision.extract_features` is timed (the
render, ~3 ms per 320×240 frame with VTK, happens once before timing).

Frames: ``synthetic`` (default, no renderer needed) is the place fixture as the palm camera sees
it 0.1 m above: a dark conveyor with an illumination gradient, a white patch with the black Ø20 mm
guide mark off-centre, a red part rotated 20°, and Gaussian sensor noise (σ = 3 grey levels).
``rendered`` is a similar scene rendered by Drake's ``RenderEngineVtk`` through an ``RgbdSensor``
(fov_y 75°), at each resolution.
"""

import argparse
import json
import math
import time

import cv2
import numpy as np

from drake_kitting.station.vision import FeatureSpec, extract_features

FOV_Y_DEG = 75.0
FOV_Y = math.radians(FOV_Y_DEG)
DEPTH = 0.1  # m, camera to the fixture top
MARK_RADIUS = 0.010  # m
PART_SIZE = (0.030, 0.012)  # m
PART_YAW = math.radians(20.0)
PART_RGB = (200, 40, 30)


def _focal(height: int) -> float:
    return (height / 2.0) / math.tan(FOV_Y / 2.0)


def guide_mark_spec(width: int, height: int) -> FeatureSpec:
    """The dark guide-mark spec, area limits scaled to the resolution."""
    scale = (width * height) / (320 * 240)
    return FeatureSpec(
        kind="dark_blob", tolerance=80.0, min_area_px=50.0 * scale, max_area_px=20000.0 * scale
    )


def part_spec(width: int, height: int) -> FeatureSpec:
    """The red part's top face spec."""
    scale = (width * height) / (320 * 240)
    return FeatureSpec(
        kind="color_blob",
        color_rgb=[float(c) for c in PART_RGB],
        tolerance=50.0,
        min_area_px=50.0 * scale,
        max_area_px=20000.0 * scale,
    )


def synthetic_frame(width: int = 320, height: int = 240, seed: int = 0) -> np.ndarray:
    """An H×W×4 uint8 RGBA frame of the place fixture (see the module docstring)."""
    rng = np.random.default_rng(seed)
    f = _focal(height) / DEPTH  # px per m
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    ramp = np.linspace(50.0, 75.0, width)[None, :] * np.ones((height, 1))
    img = np.empty((height, width, 4), np.uint8)
    img[..., :3] = ramp[..., None].astype(np.uint8)
    img[..., 3] = 255
    patch = 0.040 * f
    cv2.rectangle(
        img,
        (int(cx - patch), int(cy - patch)),
        (int(cx + patch), int(cy + patch)),
        (235, 235, 235, 255),
        -1,
    )
    shift = 8
    mark_c = (cx + 0.004 * f, cy + 0.003 * f)
    cv2.circle(
        img,
        tuple(int(round(c * (1 << shift))) for c in mark_c),
        int(round(MARK_RADIUS * f * (1 << shift))),
        (10, 10, 10, 255),
        -1,
        cv2.LINE_AA,
        shift,
    )
    part_c = np.array([cx - 0.065 * f, cy + 0.040 * f])
    a = np.array([math.cos(PART_YAW), math.sin(PART_YAW)]) * PART_SIZE[0] * f / 2
    b = np.array([-math.sin(PART_YAW), math.cos(PART_YAW)]) * PART_SIZE[1] * f / 2
    corners = np.array([part_c + a + b, part_c - a + b, part_c - a - b, part_c + a - b])
    pts = np.round(corners * (1 << shift)).astype(np.int32)
    cv2.fillPoly(img, [pts], (*PART_RGB, 255), cv2.LINE_AA, shift)
    noise = rng.normal(0.0, 3.0, (height, width, 1))
    img[..., :3] = np.clip(img[..., :3] + noise, 0, 255).astype(np.uint8)
    return img


def rendered_frames(sizes=((320, 240), (640, 480))) -> dict:
    """The same kind of scene rendered by Drake (RenderEngineVtk), one RGBA frame per size."""
    from pydrake.geometry import Box, Cylinder
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from drake_kitting.config.scenario import CameraConfig
    from drake_kitting.station.camera import add_renderer, make_rgbd_sensor

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    add_renderer(scene_graph)
    world = plant.world_body()
    rgba = lambda *c: np.array([*c, 1.0])  # noqa: E731
    plant.RegisterVisualGeometry(
        world,
        RigidTransform([0, 0, -0.03]),
        Box(0.5, 0.5, 0.02),
        "conveyor",
        rgba(0.25, 0.25, 0.25),
    )
    plant.RegisterVisualGeometry(
        world, RigidTransform([0, 0, -0.01]), Box(0.08, 0.08, 0.02), "patch", rgba(0.95, 0.95, 0.95)
    )
    plant.RegisterVisualGeometry(
        world,
        RigidTransform([0.004, -0.003, 0.0005]),
        Cylinder(MARK_RADIUS, 0.001),
        "mark",
        rgba(0.02, 0.02, 0.02),
    )
    plant.RegisterVisualGeometry(
        world,
        RigidTransform(RotationMatrix.MakeZRotation(-PART_YAW), [-0.065, -0.040, -0.015]),
        Box(PART_SIZE[0], PART_SIZE[1], 0.010),
        "part",
        rgba(*(c / 255.0 for c in PART_RGB)),
    )
    plant.Finalize()
    X_WC = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0.0, 0.0, DEPTH + 0.001])
    sensors = {}
    for w, h in sizes:
        config = CameraConfig(width=w, height=h, fov_y_deg=FOV_Y_DEG, near=0.01, far=2.0)
        sensor = builder.AddSystem(make_rgbd_sensor(scene_graph.world_frame_id(), X_WC, config))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        sensors[(w, h)] = sensor
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return {
        size: np.array(s.color_image_output_port().Eval(s.GetMyContextFromRoot(context)).data)
        for size, s in sensors.items()
    }


def _time_ms(rgba: np.ndarray, spec: FeatureSpec, repeats: int) -> np.ndarray:
    for _ in range(min(20, repeats)):
        extract_features(rgba, spec)
    out = np.empty(repeats)
    for k in range(repeats):
        t0 = time.perf_counter_ns()
        extract_features(rgba, spec)
        out[k] = (time.perf_counter_ns() - t0) * 1e-6
    return out


def bench_vision(repeats: int = 200, frame: str = "synthetic") -> dict:
    """Median and 10/90 percentiles [ms] of ``extract_features`` at 320×240 and 640×480.

    Keys: ``vision_ms_median``, ``vision_ms_p10``, ``vision_ms_p90`` (guide mark, 320×240),
    ``vision_640_ms_median`` (and ``_p10``, ``_p90``), ``vision_color_ms_median`` (red part,
    320×240), plus ``frame``, ``repeats``, ``cv2_threads`` and whether both features were found.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1; got {repeats}")
    if frame == "synthetic":
        frames = {(w, h): synthetic_frame(w, h) for w, h in ((320, 240), (640, 480))}
    elif frame == "rendered":
        frames = rendered_frames()
    else:
        raise ValueError(f"frame must be 'synthetic' or 'rendered'; got {frame!r}")
    small, large = frames[(320, 240)], frames[(640, 480)]
    t_small = _time_ms(small, guide_mark_spec(320, 240), repeats)
    t_large = _time_ms(large, guide_mark_spec(640, 480), repeats)
    t_color = _time_ms(small, part_spec(320, 240), repeats)
    mark = extract_features(small, guide_mark_spec(320, 240))
    part = extract_features(small, part_spec(320, 240))
    return {
        "vision_ms_median": float(np.median(t_small)),
        "vision_ms_p10": float(np.percentile(t_small, 10)),
        "vision_ms_p90": float(np.percentile(t_small, 90)),
        "vision_640_ms_median": float(np.median(t_large)),
        "vision_640_ms_p10": float(np.percentile(t_large, 10)),
        "vision_640_ms_p90": float(np.percentile(t_large, 90)),
        "vision_color_ms_median": float(np.median(t_color)),
        "mark_found": bool(mark.valid),
        "part_found": bool(part.valid),
        "part_yaw_deg": float(math.degrees(part.dyaw)) if part.valid else None,
        "frame": frame,
        "repeats": int(repeats),
        "cv2_threads": int(cv2.getNumThreads()),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--frame", choices=("synthetic", "rendered"), default="synthetic")
    args = parser.parse_args(argv)
    print(json.dumps(bench_vision(args.repeats, args.frame), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
