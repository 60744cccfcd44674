"""Benchmark of the station alone (issue 2): 4 s of a scripted move-down / suck / lift / move.

Runs the raw data layer — plant, suction, pad sensors, drivers and the palm camera at its default
frame rate, enabled throughout — under ``ScriptedMotion``, and reports the real-time factor
(simulated / wall time; median over repeats), the time per plant step, and the peak resident
memory of the process. Run: ``drake-kitting bench-station`` or
``python -m drake_kitting.bench.station``.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import time

import numpy as np

from drake_kitting.bench.rig import build_rig
from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import load_scenario, pose6
from drake_kitting.robot import hand_geometry as hg

DURATION = 4.0


def scripted_pick(camera: bool = True, scenario=None):
    """The benchmark's rig: the default scenario's part, sucked by finger 3's large cup."""
    s = scenario or load_scenario()
    spec = load_part(s.parts[0].part)
    grasp = pose6(s.pick_surface_pose).multiply(np.asarray(spec.grasp_point))
    up = grasp + [0, 0, 0.12]
    seat = pose6(s.fixture_pose).multiply([0.06, 0.04, 0.0])
    over = np.array([seat[0], seat[1], up[2]])
    k = hg.cup_names().index("finger_3_cup_large")
    valve = np.zeros(6)
    valve[k] = 1.0
    return build_rig(
        s,
        "finger_3_cup_large_lip",
        [0.0, 0.5, 0.8, 1.4, 2.4, 3.0, DURATION],
        [
            grasp + [0, 0, 0.03],
            grasp - [0, 0, 0.002],
            grasp - [0, 0, 0.002],
            up,
            over,
            over - [0, 0, 0.08],
            over - [0, 0, 0.08],
        ],
        suction=((0.0, np.zeros(6)), (0.6, valve), (3.2, np.zeros(6))),
        camera_on=camera,
        with_camera=camera,
    )


def bench_station(repeats: int = 3, json_path: str | None = None) -> dict:
    """Median real-time factor of the scripted 4 s pick, with and without the camera."""
    out: dict = {"duration_s": DURATION, "repeats": repeats}
    for camera in (True, False):
        rtf, cpu_rtf, frames = [], [], 0
        for _ in range(repeats):
            rig = scripted_pick(camera=camera)
            t0, c0 = time.perf_counter(), time.process_time()
            rig.advance(DURATION)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rtf.append(DURATION / wall)
            cpu_rtf.append(DURATION / cpu)
            if camera:
                frames = int(rig.port("camera_frame_count")[0])
        key = "rtf_scripted_pick" + ("" if camera else "_no_camera")
        out[key] = statistics.median(rtf)
        out[key + "_spread"] = [min(rtf), max(rtf)]
        out[key.replace("rtf", "cpu_rtf")] = statistics.median(cpu_rtf)
        out[key.replace("rtf", "step_ms")] = 1000.0 * DURATION / out[key] / (DURATION / 0.001)
        if camera:
            out["camera_frames"] = frames
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if json_path:
        with open(json_path, "w") as f:
            json.dump(out, f, indent=2)
    return out


def print_report(r: dict) -> None:
    print(f"scripted 4 s pick, median of {r['repeats']} runs")
    print(
        f"  with camera ({r['camera_frames']} frames): real-time factor "
        f"{r['rtf_scripted_pick']:.2f} (spread {r['rtf_scripted_pick_spread'][0]:.2f}–"
        f"{r['rtf_scripted_pick_spread'][1]:.2f}), {r['step_ms_scripted_pick']:.2f} ms per step; "
        f"CPU-time real-time factor {r['cpu_rtf_scripted_pick']:.2f}"
    )
    print(
        f"  without camera: real-time factor {r['rtf_scripted_pick_no_camera']:.2f}, "
        f"{r['step_ms_scripted_pick_no_camera']:.2f} ms per step; "
        f"CPU-time real-time factor {r['cpu_rtf_scripted_pick_no_camera']:.2f}"
    )
    print(f"  peak memory {r['peak_rss_mb']:.0f} MB")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    print_report(bench_station(a.repeats, a.json))
