"""``drake-kitting bench``: the project's speed figures in one run (issues 6 and 14).

Medians over repeats, and their spread, of: the controller tick (all Figure-2 blocks and the
converters, no physics), camera feature extraction (320×240 and 640×480), a palm-camera render
and a station step at rest, the real-time factor of a full kitting cycle with the camera for
each Experiment-2 part (and of the 10 cm case's cycle with no camera built; over wall time and
over CPU time), the bound the plant alone sets on it (the case's cycle replayed on the plant and
SceneGraph alone, ``bench/plant.py``), Monte Carlo throughput with 1 and 2 worker
processes, and the peak memory of this process.

Issue 14: every figure that depends on the physics is measured on the default physics
(``scenarios/default.yaml``) and, side by side in the same run (interleaved repeats), on the
reference physics (``scenarios/reference.yaml``: 1 ms SAP, sampled output ports), and printed
beside its target. ``drake-kitting bench --fidelity`` (``bench/fidelity.py``) checks that the
two physics give the same answers.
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


#: The Experiment-2 parts, whose full cycle with the camera the issue's RTF target is about.
EXPERIMENT_2_PARTS = ("resin_case_10cm", "resin_part_1cm", "pcb")
#: Targets (issue 14): full-cycle RTF with the camera per Experiment-2 part; Monte Carlo
#: throughput with 2 workers, twice issue 14's starting point (10.7 trials/min).
TARGET_RTF = 1.0
TARGET_MC_2 = 2.0 * 10.7


def _reference():
    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.paths import SCENARIOS_DIR

    return load_scenario(SCENARIOS_DIR / "reference.yaml")


def _rtf_once(part: str, camera: bool, scenario=None) -> tuple[float, float]:
    """One full kitting cycle of ``part``: simulated time over wall time, and over this
    process's CPU time (steadier on a shared machine; the renderer's threads count in it)."""
    import dataclasses

    from drake_kitting.kitting.trial import build_trial, run_trial

    spec = dataclasses.replace(bench_trial_spec(part, camera), scenario=scenario)
    built = build_trial(spec)
    built.station.attach(built.simulator)
    c0 = time.process_time()
    record, trial = run_trial(spec, trial=built)
    simulated = trial.context.get_time()
    return simulated / record.wall_time_s, simulated / (time.process_time() - c0)


def _rtf(part: str, camera: bool, repeats: int, scenario=None) -> tuple[float, float]:
    """Median real-time factors (wall, CPU) of ``repeats`` full kitting cycles of ``part``."""
    runs = [_rtf_once(part, camera, scenario) for _ in range(repeats)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def _rtf_side_by_side(parts, repeats: int) -> dict:
    """Full cycles with the camera, default and reference physics alternating, per part."""
    reference = _reference()
    runs: dict = {}
    for _ in range(repeats):
        for part in parts:
            for name, scenario in (("default", None), ("reference", reference)):
                runs.setdefault((part, name), []).append(_rtf_once(part, True, scenario))
    out = {}
    for (part, name), values in runs.items():
        suffix = "_reference" if name == "reference" else ""
        out[f"rtf_camera_{part}{suffix}"] = statistics.median(v[0] for v in values)
        out[f"cpu_rtf_camera_{part}{suffix}"] = statistics.median(v[1] for v in values)
    return out


def _mc_rate(workers: int, trials: int, scenario=None) -> float:
    from drake_kitting.kitting.montecarlo import run_montecarlo

    t0 = time.perf_counter()
    run_montecarlo(["resin_case_10cm"], trials=trials, seed=0, workers=workers, scenario=scenario)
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
    from drake_kitting.bench.fidelity import physics_of
    from drake_kitting.bench.plant import bench_plant_floor
    from drake_kitting.bench.tick import bench_controller_tick, framework_overhead
    from drake_kitting.bench.vision import bench_vision
    from drake_kitting.config.scenario import load_scenario

    n = 1 if quick else 3
    out: dict = {"quick": quick, "host_python_us": host_python_speed_us()}
    tick = bench_controller_tick(500 if quick else 3000)
    out["controller_tick_us_median"] = tick["controller_tick_us_median"]
    out["controller_tick_us_typical_median"] = tick.get("controller_tick_us_typical_median")
    out.update(framework_overhead())
    out.update(bench_vision(50 if quick else 200))
    out.update(_render_and_step(200 if quick else 1000))
    out["physics_default"] = physics_of(load_scenario())
    out["physics_reference"] = physics_of(_reference())
    # Issue 14's RTF target: each Experiment-2 part's full cycle with the camera, on both.
    out.update(_rtf_side_by_side(EXPERIMENT_2_PARTS, n))
    out["rtf_full_cycle"] = out["rtf_camera_resin_part_1cm"]
    out["cpu_rtf_full_cycle"] = out["cpu_rtf_camera_resin_part_1cm"]
    out["rtf_full_cycle_no_camera"], out["cpu_rtf_full_cycle_no_camera"] = _rtf(
        "resin_case_10cm", False, n
    )
    # The physics floor: the same case cycle's plant replayed alone (bench/plant.py), and on
    # the reference physics (the same recorded inputs).
    floor = bench_plant_floor(
        "resin_case_10cm", variants={"reference": {}, "2 ms": {"time_step": 0.002}}
    )
    out["rtf_plant_only"] = floor["rtf_plant_only"]
    out["rtf_plant_only_reference"] = floor["variants"]["reference"]["rtf_plant_only"]
    out["plant_share_of_run"] = floor["plant_share_of_run"]
    out["plant_only_step_ms_median"] = floor["plant_step_ms_median"]
    # Timed checks that were unit tests (issue 15): the recorded run's RTF beside its replay's,
    # and the 2 ms plant against the 1 ms one (reference physics), on the same inputs.
    out["rtf_run_replayed"] = floor["rtf_run"]
    out["rtf_plant_only_2ms"] = floor["variants"]["2 ms"]["rtf_plant_only"]
    out["plant_only_2ms_speedup"] = out["rtf_plant_only_2ms"] / out["rtf_plant_only_reference"]
    trials = 2 if quick else 4
    out["mc_trials_per_min_1"] = _mc_rate(1, trials)
    out["mc_trials_per_min_2"] = _mc_rate(2, 2 * trials)
    out["mc_trials_per_min_2_reference"] = _mc_rate(2, 2 * trials, _reference())
    out["mc_speedup_2_workers"] = out["mc_trials_per_min_2"] / out["mc_trials_per_min_1"]
    out["scheduler_give_up_s"] = _scheduler_give_up_s()
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if json_path:
        with open(json_path, "w") as f:
            json.dump(out, f, indent=2)
    return out


def print_bench(r: dict) -> None:
    """The figures, each beside the reference physics' (where it depends on the physics) and
    beside its target."""
    ref = "reference"
    rows = [
        ("host: python3 -m timeit sum(range(1000))", r["host_python_us"], None, "µs", ""),
        (
            "controller tick (every term), median",
            r["controller_tick_us_median"],
            None,
            "µs",
            "≤ 100",
        ),
        (
            "controller tick (typical phase), median",
            r["controller_tick_us_typical_median"],
            None,
            "µs",
            "≤ 100",
        ),
        ("  pydrake's cost per Python event", r["framework_us_per_python_event"], None, "µs", ""),
        ("  pydrake's cost per input Eval", r["framework_us_per_input_eval"], None, "µs", ""),
        ("feature extraction 320×240, median", r["vision_ms_median"], None, "ms", "≤ 1"),
        ("feature extraction 640×480, median", r["vision_640_ms_median"], None, "ms", ""),
        ("palm-camera render, median", r["render_ms_median"], None, "ms", ""),
        ("station step at rest, median", r["plant_step_ms_median"], None, "ms", ""),
    ]
    for part in EXPERIMENT_2_PARTS:
        rows.append(
            (
                f"full cycle RTF, camera: {part}",
                r[f"rtf_camera_{part}"],
                r[f"rtf_camera_{part}_{ref}"],
                "",
                f"≥ {TARGET_RTF:g} (aim 2)",
            )
        )
    rows += [
        ("full cycle RTF (10 cm case, no camera)", r["rtf_full_cycle_no_camera"], None, "", "≥ 1"),
        ("  the same over CPU time (1 cm, camera)", r["cpu_rtf_full_cycle"], None, "", ""),
        (
            "  the same over CPU time (10 cm, no camera)",
            r["cpu_rtf_full_cycle_no_camera"],
            None,
            "",
            "",
        ),
        (
            "  its plant alone, replayed: RTF",
            r["rtf_plant_only"],
            r["rtf_plant_only_reference"],
            "",
            "bound on the above",
        ),
        ("  its plant's share of the run's wall time", r["plant_share_of_run"], None, "", "< 1"),
        ("  the recorded run itself: RTF", r["rtf_run_replayed"], None, "", "< its replay's"),
        (
            "  2 ms plant's speed-up, replayed",
            r["plant_only_2ms_speedup"],
            None,
            "×",
            "≥ 1.3 (half the steps)",
        ),
        ("Monte Carlo, 1 worker", r["mc_trials_per_min_1"], None, "trials/min", ""),
        (
            "Monte Carlo, 2 workers",
            r["mc_trials_per_min_2"],
            r["mc_trials_per_min_2_reference"],
            "trials/min",
            f"≥ {TARGET_MC_2:.1f} (2 × 10.7), ≥ 1.7 × 1 worker",
        ),
        (
            "Monte Carlo, unreachable --scheduler: exit",
            r["scheduler_give_up_s"],
            None,
            "s",
            "≤ 11 (10 s connect timeout, README)",
        ),
        ("peak memory", r["peak_rss_mb"], None, "MB", "≤ 1500"),
    ]
    print(f"default physics:   {r['physics_default']}")
    print(f"reference physics: {r['physics_reference']}")
    print(f"{'measure':<44} {'value':>10} {'reference':>10} {'unit':<11} target")
    for name, value, reference, unit, target in rows:
        refs = f"{reference:>10.3f}" if reference is not None else f"{'':>10}"
        print(f"{name:<44} {value:>10.3f} {refs} {unit:<11} {target}")
