"""``drake-kitting bench``: the project's speed figures in one run (issue 6, first version).

Medians over repeats, and their spread, of: the controller tick (all Figure-2 blocks and the
converters, no physics), camera feature extraction (320×240 and 640×480), a palm-camera render
and a station step at rest, the real-time factor of a full kitting cycle (the 1 cm part's task,
which looks through the camera, and the 10 cm case's with no camera built; over wall time and
over CPU time), the bound the plant alone sets on it (the case's cycle replayed on the plant and
SceneGraph alone, ``bench/plant.py``), Monte Carlo throughput with 1 and 2 worker
processes, and the peak memory of this process.
"""

from __future__ import annotations

import json
import resource
import statistics
import time

import numpy as np

from drake_kitting.bench.common import bench_trial_spec, host_python_speed_us


def _render_and_step(repeats: int) -> dict:
    from pydrake.systems.analysis import Simulator

    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.station.build import fix_default_inputs, make_station

    st = make_station(load_scenario())
    sim = Simulator(st.diagram)
    ctx = sim.get_mutable_context()
    fix_default_inputs(st, ctx)
    sim.AdvanceTo(0.05)
    steps = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.AdvanceTo(ctx.get_time() + 0.001)
        steps.append(1000.0 * (time.perf_counter() - t0))
    sensor = st.diagram.GetSubsystemByName("palm_camera")
    renders = []
    for _ in range(max(10, repeats // 20)):
        sim.AdvanceTo(ctx.get_time() + 0.001)  # new poses: the next render is not cached
        sc = sensor.GetMyContextFromRoot(ctx)
        t0 = time.perf_counter()
        sensor.color_image_output_port().Eval(sc)
        renders.append(1000.0 * (time.perf_counter() - t0))
    return {
        "plant_step_ms_median": statistics.median(steps),
        "plant_step_ms_p90": float(np.percentile(steps, 90)),
        "render_ms_median": statistics.median(renders),
        "render_ms_p90": float(np.percentile(renders, 90)),
    }


def _rtf(part: str, camera: bool, repeats: int) -> tuple[float, float]:
    """Median real-time factors of a full kitting cycle of ``part``: simulated time over wall
    time, and over this process's CPU time (steadier on a shared machine; the renderer's
    threads count in it)."""
    from drake_kitting.kitting.trial import build_trial, run_trial

    wall, cpu = [], []
    for _ in range(repeats):
        spec = bench_trial_spec(part, camera)
        built = build_trial(spec)
        c0 = time.process_time()
        record, trial = run_trial(spec, trial=built)
        simulated = trial.context.get_time()
        cpu.append(simulated / (time.process_time() - c0))
        wall.append(simulated / record.wall_time_s)
    return statistics.median(wall), statistics.median(cpu)


def _mc_rate(workers: int, trials: int) -> float:
    from drake_kitting.kitting.montecarlo import run_montecarlo

    t0 = time.perf_counter()
    run_montecarlo(["resin_case_10cm"], trials=trials, seed=0, workers=workers)
    return 60.0 * trials / (time.perf_counter() - t0)


def _scheduler_give_up_s() -> float:
    """Seconds ``montecarlo --scheduler`` takes to give up on a loopback port where nothing
    listens (README: within the 10 s connect timeout, then exit 2)."""
    import socket

    from drake_kitting.errors import InputError
    from drake_kitting.kitting.montecarlo import connect_scheduler

    with socket.socket() as s:  # a free port, closed again
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.perf_counter()
    try:
        connect_scheduler(f"127.0.0.1:{port}")
    except InputError:
        return time.perf_counter() - t0
    raise RuntimeError(f"a Dask scheduler answered on 127.0.0.1:{port}")


def run_bench(quick: bool = False, json_path: str | None = None) -> dict:
    from drake_kitting.bench.plant import bench_plant_floor
    from drake_kitting.bench.tick import bench_controller_tick, framework_overhead
    from drake_kitting.bench.vision import bench_vision

    n = 1 if quick else 3
    out: dict = {"quick": quick, "host_python_us": host_python_speed_us()}
    tick = bench_controller_tick(500 if quick else 3000)
    out["controller_tick_us_median"] = tick["controller_tick_us_median"]
    out["controller_tick_us_typical_median"] = tick.get("controller_tick_us_typical_median")
    out.update(framework_overhead())
    out.update(bench_vision(50 if quick else 200))
    out.update(_render_and_step(200 if quick else 1000))
    out["rtf_full_cycle"], out["cpu_rtf_full_cycle"] = _rtf("resin_part_1cm", True, n)
    out["rtf_full_cycle_no_camera"], out["cpu_rtf_full_cycle_no_camera"] = _rtf(
        "resin_case_10cm", False, n
    )
    # The physics floor: the same case cycle's plant replayed alone (bench/plant.py).
    floor = bench_plant_floor("resin_case_10cm", variants={"2 ms": {"time_step": 0.002}})
    out["rtf_plant_only"] = floor["rtf_plant_only"]
    out["plant_share_of_run"] = floor["plant_share_of_run"]
    out["plant_only_step_ms_median"] = floor["plant_step_ms_median"]
    # Timed checks that were unit tests (issue 15): the recorded run's RTF beside its replay's,
    # and the 2 ms plant against the 1 ms one, on the same inputs.
    out["rtf_run_replayed"] = floor["rtf_run"]
    out["rtf_plant_only_2ms"] = floor["variants"]["2 ms"]["rtf_plant_only"]
    out["plant_only_2ms_speedup"] = out["rtf_plant_only_2ms"] / out["rtf_plant_only"]
    trials = 2 if quick else 4
    out["mc_trials_per_min_1"] = _mc_rate(1, trials)
    out["mc_trials_per_min_2"] = _mc_rate(2, 2 * trials)
    out["mc_speedup_2_workers"] = out["mc_trials_per_min_2"] / out["mc_trials_per_min_1"]
    out["scheduler_give_up_s"] = _scheduler_give_up_s()
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if json_path:
        with open(json_path, "w") as f:
            json.dump(out, f, indent=2)
    return out


def print_bench(r: dict) -> None:
    rows = [
        ("host: python3 -m timeit sum(range(1000))", r["host_python_us"], "µs", ""),
        ("controller tick (every term), median", r["controller_tick_us_median"], "µs", "≤ 100"),
        (
            "controller tick (typical phase), median",
            r["controller_tick_us_typical_median"],
            "µs",
            "≤ 100",
        ),
        ("  pydrake's cost per Python event", r["framework_us_per_python_event"], "µs", ""),
        ("  pydrake's cost per input Eval", r["framework_us_per_input_eval"], "µs", ""),
        ("feature extraction 320×240, median", r["vision_ms_median"], "ms", "≤ 1"),
        ("feature extraction 640×480, median", r["vision_640_ms_median"], "ms", ""),
        ("palm-camera render, median", r["render_ms_median"], "ms", ""),
        ("station step at rest, median", r["plant_step_ms_median"], "ms", ""),
        ("full cycle RTF (1 cm part, camera)", r["rtf_full_cycle"], "", "≥ 1 (aim 2)"),
        ("full cycle RTF (10 cm case, no camera)", r["rtf_full_cycle_no_camera"], "", "≥ 1"),
        ("  the same over CPU time (1 cm, camera)", r["cpu_rtf_full_cycle"], "", ""),
        ("  the same over CPU time (10 cm, no camera)", r["cpu_rtf_full_cycle_no_camera"], "", ""),
        ("  its plant alone, replayed: RTF", r["rtf_plant_only"], "", "bound on the above"),
        ("  its plant's share of the run's wall time", r["plant_share_of_run"], "", "< 1"),
        ("  the recorded run itself: RTF", r["rtf_run_replayed"], "", "< its replay's"),
        ("  2 ms plant's speed-up, replayed", r["plant_only_2ms_speedup"], "×", "≥ 1.3"),
        ("Monte Carlo, 1 worker", r["mc_trials_per_min_1"], "trials/min", ""),
        ("Monte Carlo, 2 workers", r["mc_trials_per_min_2"], "trials/min", "≥ 1.7 × 1 worker"),
        (
            "Monte Carlo, unreachable --scheduler: exit",
            r["scheduler_give_up_s"],
            "s",
            "≤ 11 (10 s connect timeout, README)",
        ),
        ("peak memory", r["peak_rss_mb"], "MB", "≤ 1500"),
    ]
    for name, value, unit, target in rows:
        print(f"{name:<42} {value:>10.3f} {unit:<11} {target}")
