"""The ``drake-kitting`` command line.

Exit codes: 0 success, 1 a trial or check failed, 2 bad input (one line on stderr naming the file
and the field; no traceback, nothing simulated).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_kitting.errors import InputError


def _six(values, option) -> list[float]:
    try:
        out = [float(v) for v in values]
    except ValueError:
        raise InputError("<command line>", option, f"expected 6 numbers, got {values}") from None
    if any(v != v or v in (float("inf"), float("-inf")) for v in out):
        raise InputError("<command line>", option, "must be finite")
    return out


def _write_json(path, records) -> None:
    Path(path).write_text(json.dumps([r.as_json() for r in records], indent=2))


def _cmd_run(args) -> int:
    from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial

    spec = TrialSpec(
        part=args.part,
        seed=args.seed,
        pick_error=_six(args.pick_error, "--pick-error"),
        place_error=_six(args.place_error, "--place-error"),
        task=args.task,
    )
    meshcat = None
    if args.meshcat or args.html:
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
        if args.meshcat:
            print(f"meshcat: {meshcat.web_url()}")
    trial = build_trial(spec, meshcat=meshcat)
    visualizer = trial.station.visualizer
    if args.html:
        visualizer.StartRecording(False)
    record, trial = run_trial(spec, trial=trial)
    if args.html:
        visualizer.StopRecording()
        visualizer.PublishRecording()
        Path(args.html).write_text(meshcat.StaticHtml())
    if args.plot:
        from drake_kitting.kitting.plots import plot_abstract_data

        plot_abstract_data(trial, args.plot, title=f"{record.part} ({record.grasp_method})")
    if args.json:
        _write_json(args.json, [record])
    ok = "success" if record.success else f"FAILED ({record.failure_reason})"
    cycle = f"{record.cycle_time_s:.2f} s" if record.cycle_time_s is not None else "-"
    print(
        f"{record.part} ({record.grasp_method}): {ok}; cycle time {cycle}; placement error "
        f"{record.place_error_mm:.2f} mm, {record.place_angle_error_deg:.2f} deg "
        f"(wall {record.wall_time_s:.1f} s)"
    )
    for p in record.phases:
        end = f"{p['t_end']:.3f}" if p["t_end"] is not None else "-"
        print(f"  {p['name']:<28} {p['t_start']:7.3f} → {end}")
    return 0 if record.success else 1


def _cmd_experiment(args) -> int:
    from drake_kitting.kitting.experiments import (
        format_table,
        phase_time_report,
        run_experiment,
    )

    if args.number not in (1, 2):
        raise InputError("<command line>", "experiment", f"no experiment {args.number} (1 or 2)")
    if args.trials < 1:
        raise InputError("<command line>", "--trials", "must be at least 1")
    records = run_experiment(args.number, trials=args.trials, progress=not args.no_progress)
    print(format_table(records))
    print()
    print("median phase durations [s]:")
    print(phase_time_report(records))
    if args.json:
        _write_json(args.json, records)
    return 0 if all(r.success for r in records) else 1


def _cmd_montecarlo(args) -> int:
    from tqdm import tqdm

    from drake_kitting.config.part import list_parts, load_part
    from drake_kitting.kitting.montecarlo import plot_histograms, run_montecarlo, summarize

    if args.trials < 1:
        raise InputError("<command line>", "--trials", "must be at least 1")
    if args.workers < 1:
        raise InputError("<command line>", "--workers", "must be at least 1")
    parts = list_parts() if args.part == "all" else [args.part]
    for p in parts:
        load_part(p)  # bad names fail here, before anything is simulated
    with tqdm(
        total=len(parts) * args.trials, desc="montecarlo", unit="trial", disable=args.no_progress
    ) as bar:
        records = run_montecarlo(
            parts, args.trials, seed=args.seed, workers=args.workers, progress=bar
        )
    print(summarize(records))
    if args.json:
        _write_json(args.json, records)
    if args.plot:
        plot_histograms(records, args.plot)
    return 0 if all(r.success for r in records) else 1


def _cmd_diagram(args) -> int:
    from drake_kitting.kitting.trial import TrialSpec, build_trial

    trial = build_trial(TrialSpec(part=args.part))
    dot = trial.diagram.GetGraphvizString(max_depth=args.depth)
    out = Path(args.out)
    out.write_text(dot)
    print(f"wrote {out}")
    try:
        import pydot

        (graph,) = pydot.graph_from_dot_data(dot)
        svg = out.with_suffix(".svg")
        graph.write_svg(str(svg))
        print(f"wrote {svg}")
    except Exception as e:  # Graphviz's `dot` program is optional
        print(f"(no SVG: {type(e).__name__}: Graphviz not installed?)")
    return 0


def _cmd_bench(args) -> int:
    from drake_kitting.bench import print_bench, run_bench

    print_bench(run_bench(quick=args.quick, json_path=args.json))
    return 0


def _cmd_station(args) -> int:
    from drake_kitting.station.demo import run_station_demo

    result = run_station_demo(
        scenario_path=args.scenario,
        duration=args.duration,
        picture=args.out,
        meshcat=args.meshcat,
    )
    print(
        f"simulated {result['sim_time_s']:.2f} s in {result['wall_time_s']:.2f} s "
        f"(real-time factor {result['real_time_factor']:.2f}); part lifted "
        f"{1000 * result['part_lift_m']:.1f} mm; picture: {args.out}"
    )
    return 0


def _cmd_bench_station(args) -> int:
    from drake_kitting.station.bench_station import bench_station, print_report

    print_report(bench_station(repeats=args.repeats, json_path=args.json))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="drake-kitting", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="one kitting cycle of a part")
    r.add_argument("--part", default="resin_case_10cm", help="part name or path of a part file")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument(
        "--pick-error",
        nargs=6,
        default=[0] * 6,
        metavar=("X", "Y", "Z", "R", "P", "W"),
        help="given minus true pick pose: x y z [mm] roll pitch yaw [deg]",
    )
    r.add_argument(
        "--place-error",
        nargs=6,
        default=[0] * 6,
        metavar=("X", "Y", "Z", "R", "P", "W"),
        help="given minus true place pose: x y z [mm] roll pitch yaw [deg]",
    )
    r.add_argument("--task", default=None, help="task file (default: the part's grasp method's)")
    r.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    r.add_argument("--html", default=None, help="write a self-contained Meshcat replay")
    r.add_argument("--plot", default=None, help="write a PNG of the abstract data")
    r.add_argument("--json", default=None, help="write the trial record as JSON")
    r.set_defaults(func=_cmd_run)

    e = sub.add_parser("experiment", help="the paper's Experiment 1 or 2")
    e.add_argument("number", type=int)
    e.add_argument("--trials", type=int, default=5)
    e.add_argument("--json", default=None)
    e.add_argument("--no-progress", action="store_true")
    e.set_defaults(func=_cmd_experiment)

    m = sub.add_parser("montecarlo", help="Monte Carlo over pose errors and sensor scales")
    m.add_argument("--part", default="resin_case_10cm", help="a part name, a part file or 'all'")
    m.add_argument("--trials", type=int, default=10)
    m.add_argument("--workers", type=int, default=1, help="local worker processes")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--json", default=None)
    m.add_argument("--plot", default=None, help="PNG of cycle-time and error histograms")
    m.add_argument("--no-progress", action="store_true")
    m.set_defaults(func=_cmd_montecarlo)

    d = sub.add_parser("diagram", help="write the whole diagram as Graphviz dot (and SVG)")
    d.add_argument("--out", default="diagram.dot")
    d.add_argument("--part", default="resin_case_10cm")
    d.add_argument("--depth", type=int, default=2)
    d.set_defaults(func=_cmd_diagram)

    bb = sub.add_parser("bench", help="the speed figures: tick, vision, render, RTF, Monte Carlo")
    bb.add_argument("--quick", action="store_true", help="fewer repeats")
    bb.add_argument("--json", default=None)
    bb.set_defaults(func=_cmd_bench)

    s = sub.add_parser("station", help="simulate the station's scripted pick and write a picture")
    s.add_argument(
        "--scenario", default=None, help="scenario YAML (default: scenarios/default.yaml)"
    )
    s.add_argument("--duration", type=float, default=4.0, help="simulated seconds")
    s.add_argument("--out", default="station.png", help="PNG picture of the final state")
    s.add_argument("--meshcat", action="store_true", help="show the run in Meshcat")
    s.set_defaults(func=_cmd_station)

    b = sub.add_parser("bench-station", help="benchmark the station's scripted 4 s pick")
    b.add_argument("--repeats", type=int, default=3)
    b.add_argument("--json", default=None)
    b.set_defaults(func=_cmd_bench_station)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
