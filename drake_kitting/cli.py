"""The ``drake-kitting`` command line.

Exit codes: 0 success, 1 a trial or check failed, 2 bad input (one line on stderr naming the file
and the field; no traceback, nothing simulated).
"""

from __future__ import annotations

import argparse
import sys

from drake_kitting.errors import InputError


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
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
