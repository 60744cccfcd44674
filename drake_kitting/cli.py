"""The ``drake-kitting`` command line.

Exit codes: 0 success, 1 a trial or check failed, 2 bad input (one line on stderr naming the file
and the field; no traceback, nothing simulated).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

from drake_kitting.errors import InputError

CMDLINE = "<command line>"
#: Largest accepted given-pose error: x, y, z [mm], roll, pitch, yaw [deg].
POSE_ERROR_LIMIT = (500.0, 500.0, 500.0, 90.0, 90.0, 90.0)
SEED_MAX = 2**32 - 1


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is an InputError: one line, exit code 2, nothing run; and
    ``-1e4``, ``-inf``, ``-nan`` are values (negative numbers), not options."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE
        )

    def error(self, message):
        field = self.prog
        if message.startswith("argument ") and ": " in message:
            field, message = message[len("argument ") :].split(": ", 1)
            field = field.split("/")[-1]  # "-h/--help" style: the long name
        raise InputError(CMDLINE, field, message)


def _six(values, option) -> list[float]:
    try:
        out = [float(v) for v in values]
    except ValueError:
        raise InputError(CMDLINE, option, f"expected 6 numbers, got {values}") from None
    if not all(math.isfinite(v) for v in out):
        raise InputError(CMDLINE, option, f"must be finite, got {values}")
    for v, limit, name in zip(out, POSE_ERROR_LIMIT, "XYZRPW", strict=True):
        if abs(v) > limit:
            unit = "mm" if name in "XYZ" else "deg"
            raise InputError(CMDLINE, option, f"{name} = {v:g} is beyond ±{limit:g} {unit}")
    return out


def _at_least(value: int, minimum: int, option: str) -> int:
    if value < minimum:
        raise InputError(CMDLINE, option, f"must be at least {minimum}, got {value}")
    return value


def _seed(value: int, option: str = "--seed") -> int:
    if not 0 <= value <= SEED_MAX:
        raise InputError(CMDLINE, option, f"must be within 0..{SEED_MAX}, got {value}")
    return value


def _positive(value: float, option: str) -> float:
    if not (math.isfinite(value) and value > 0):
        raise InputError(CMDLINE, option, f"must be a finite number > 0, got {value!r}")
    return value


def _out_path(path, option: str):
    """An output file: its folder must exist and it must not be a folder (checked up front)."""
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        raise InputError(CMDLINE, option, f"{path} is a directory, not a file")
    if not p.parent.is_dir():
        raise InputError(CMDLINE, option, f"no such directory {str(p.parent)!r} for {path}")
    return path


def _part_arg(value: str, option: str = "--part"):
    """Load the part a CLI option names; unknown names and missing files name the option."""
    from drake_kitting.config.part import load_part, part_path

    try:
        path = part_path(value)
    except InputError as e:
        raise InputError(CMDLINE, option, e.message) from None
    if not path.is_file():
        raise InputError(CMDLINE, option, f"no such part file {str(path)!r}")
    return load_part(path)


def _scenario_arg(value, option: str = "--scenario"):
    from drake_kitting.config.faults import validate_faults
    from drake_kitting.config.scenario import load_scenario

    if value is None:
        return None
    if not Path(value).is_file():
        raise InputError(CMDLINE, option, f"no such scenario file {value!r}")
    scenario = load_scenario(value)
    # Not (yet) checked by the scenario schema; numpy's SeedSequence rejects it mid-build.
    if not 0 <= scenario.seed <= SEED_MAX:
        raise InputError(value, "seed", f"must be within 0..{SEED_MAX}, got {scenario.seed}")
    validate_faults(scenario.faults, value, "faults")
    return scenario


def _fault_args(values) -> list:
    """``--fault KIND[:key=value,...]`` options → fault specs (``config/faults.py``)."""
    from drake_kitting.config.faults import parse_fault_option

    return [parse_fault_option(v, CMDLINE, f"--fault[{k}]") for k, v in enumerate(values or [])]


def _task_arg(value, option: str = "--task"):
    from drake_kitting.config.phases import load_task

    if value is None:
        return None
    if not Path(value).is_file():
        raise InputError(CMDLINE, option, f"no such task file {value!r}")
    return load_task(value)


def _params_arg(value, seeds=(), option: str = "--params"):
    """The phase-parameter overlay a ``--params FILE`` names (``config/params.py``), or None;
    a note on stderr if the run uses a seed the overlay was tuned on (not a validation)."""
    from drake_kitting.config.params import load_params

    if value is None:
        return None
    if not Path(value).is_file():
        raise InputError(CMDLINE, option, f"no such parameter file {value!r}")
    overlay = load_params(value)
    used = [s for s in seeds if overlay.used_seed(s)]
    if used:
        print(
            f"note: {value} was tuned on seed {used[0]}; this run is no validation of it "
            f"(validate on other seeds)",
            file=sys.stderr,
        )
    return overlay


def _check_executor(args) -> None:
    """``--workers K`` (K >= 1) or ``--scheduler ADDRESS`` (well-formed), not both."""
    from drake_kitting.kitting.montecarlo import check_scheduler_address

    if args.workers is not None:
        _at_least(args.workers, 1, "--workers")
        if args.scheduler is not None:
            raise InputError(
                CMDLINE, "--workers", "not with --scheduler (the cluster's workers run the trials)"
            )
    if args.scheduler is not None:
        check_scheduler_address(args.scheduler)


def _write_json(path, records) -> None:
    Path(path).write_text(json.dumps([r.as_json() for r in records], indent=2))


def _cmd_run(args) -> int:
    from drake_kitting.config.phases import load_task
    from drake_kitting.kitting.trial import (
        TrialSpec,
        build_trial,
        part_task_path,
        resolve,
        run_trial,
    )

    # Every input is loaded and checked once, before anything is built or simulated.
    part = _part_arg(args.part)
    task = _task_arg(args.task) or load_task(part_task_path(part))
    for path, option in ((args.html, "--html"), (args.plot, "--plot"), (args.json, "--json")):
        _out_path(path, option)
    faults = _fault_args(args.fault)
    scenario = _scenario_arg(args.scenario)
    params = _params_arg(args.params)
    spec = TrialSpec(
        part=args.part,
        seed=_seed(args.seed),
        pick_error=_six(args.pick_error, "--pick-error"),
        place_error=_six(args.place_error, "--place-error"),
        scenario=scenario,
        task=args.task,
        faults=faults,
        params=params,
    )
    inputs = resolve(
        spec,
        part,
        task,
        scenario_file=args.scenario or "<scenario>",
        faults_source=(CMDLINE, "--fault"),
    )
    meshcat = None
    if args.meshcat or args.html:
        from pydrake.geometry import Meshcat

        from drake_kitting.kitting.replay import aim_at_work_cell

        meshcat = Meshcat()
        aim_at_work_cell(meshcat, scenario)  # opens on the work cell, live and in the HTML
        if args.meshcat:
            print(f"meshcat: {meshcat.web_url()}")
    trial = build_trial(inputs, meshcat=meshcat)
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
    for f in record.faults:
        t = f["triggered_at_s"]
        when = f"triggered at {t:.3f} s" if t is not None else "never triggered"
        print(f"  fault {f['kind']}: {when}")
    if record.failure_time_s is not None:
        print(f"  failed at {record.failure_time_s:.3f} s in phase {record.failure_phase}")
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
        raise InputError(CMDLINE, "experiment", f"no experiment {args.number} (1 or 2)")
    _at_least(args.trials, 1, "--trials")
    _out_path(args.json, "--json")
    scenario = _scenario_arg(args.scenario)
    params = _params_arg(args.params)
    records = run_experiment(
        args.number,
        trials=args.trials,
        progress=not args.no_progress,
        scenario=scenario,
        params=params,
    )
    print(format_table(records))
    print()
    print("median phase durations [s]:")
    print(phase_time_report(records))
    if args.json:
        _write_json(args.json, records)
    return 0 if all(r.success for r in records) else 1


def _cmd_montecarlo(args) -> int:
    from tqdm import tqdm

    from drake_kitting.config.part import list_parts
    from drake_kitting.kitting.montecarlo import (
        connect_scheduler,
        montecarlo_keys,
        plot_histograms,
        run_montecarlo,
        summarize,
    )
    from drake_kitting.kitting.records import (
        in_job_order,
        interrupted_message,
        load_stream,
        open_stream,
        stream_file,
    )

    # Every input is checked before anything is simulated (and before any connection).
    _at_least(args.trials, 1, "--trials")
    _check_executor(args)
    _seed(args.seed)
    parts = list_parts() if args.part == "all" else [args.part]
    for p in parts:
        _part_arg(p)
    scenario = _scenario_arg(args.scenario)
    params = _params_arg(args.params, seeds=[args.seed])
    _out_path(args.json, "--json")
    _out_path(args.plot, "--plot")
    # What decides the jobs: a --resume file must be of a run with the same.
    header = {
        "command": "montecarlo",
        "parts": parts,
        "trials": args.trials,
        "seed": args.seed,
        "scenario": args.scenario,
    }
    if args.params is not None:
        header["params"] = args.params
    keys = montecarlo_keys(parts, args.trials, args.seed)
    done = load_stream(args.resume, header, keys) if args.resume is not None else {}
    if args.resume is not None:
        print(f"resuming {args.resume}: {len(done)} of {len(keys)} trials finished")
    client = connect_scheduler(args.scheduler) if args.scheduler is not None else None
    stream = None
    try:
        with (
            open_stream(stream_file(args.json, args.resume), header, done) as stream,
            tqdm(
                total=len(keys),
                initial=len(done),
                desc="montecarlo",
                unit="trial",
                disable=args.no_progress,
            ) as bar,
        ):
            new = run_montecarlo(
                parts,
                args.trials,
                seed=args.seed,
                workers=args.workers or 1,
                progress=bar,
                scheduler=client,
                scenario=scenario,
                on_record=stream.write if stream is not None else None,
                skip=done,
                params=params,
            )
    except KeyboardInterrupt:
        print(interrupted_message(stream), file=sys.stderr)
        return 130
    finally:
        if client is not None:
            client.close()
    records = in_job_order(keys, done, new)
    print(summarize(records))
    if args.json:
        _write_json(args.json, records)
    if args.plot:
        plot_histograms(records, args.plot)
    return 0 if all(r.success for r in records) else 1


def _cmd_generalize(args) -> int:
    import shutil
    import tempfile

    from tqdm import tqdm

    from drake_kitting.kitting import generalize
    from drake_kitting.kitting.montecarlo import (
        connect_scheduler,
        summarize,
    )
    from drake_kitting.kitting.records import (
        in_job_order,
        interrupted_message,
        load_stream,
        open_stream,
        stream_file,
    )

    # Every input is checked before any part is generated or simulated (or any connection).
    known = generalize.part_family.METHODS
    if args.method != "all" and args.method not in known:
        raise InputError(
            CMDLINE,
            "--method",
            f"unknown grasp method {args.method!r} (one of {', '.join(known)}, or all)",
        )
    methods = list(known) if args.method == "all" else [args.method]
    _at_least(args.parts, 1, "--parts")
    _seed(args.seed)
    _check_executor(args)
    _out_path(args.json, "--json")
    _out_path(args.plot, "--plot")
    keep = Path(args.keep_parts) if args.keep_parts is not None else None
    if keep is not None:
        if keep.exists() and not keep.is_dir():
            raise InputError(CMDLINE, "--keep-parts", f"{keep} is a file, not a directory")
        if not keep.parent.is_dir():
            raise InputError(
                CMDLINE, "--keep-parts", f"no such directory {str(keep.parent)!r} for {keep}"
            )
    scenario = _scenario_arg(args.scenario)
    params = _params_arg(args.params, seeds=[args.seed])
    header = generalize.run_header(methods, args.parts, args.seed, args.errors)
    if args.scenario is not None:
        header["scenario"] = args.scenario
    if args.params is not None:
        header["params"] = args.params
    keys = generalize.generalize_keys(methods, args.parts, args.seed)
    done = load_stream(args.resume, header, keys) if args.resume is not None else {}
    if args.resume is not None:
        print(f"resuming {args.resume}: {len(done)} of {len(keys)} trials finished")
    client = connect_scheduler(args.scheduler) if args.scheduler is not None else None
    if keep is not None:
        keep.mkdir(exist_ok=True)
    directory = keep or Path(tempfile.mkdtemp(prefix="drake_kitting_generalize_"))
    stream = None
    try:
        with (
            open_stream(stream_file(args.json, args.resume), header, done) as stream,
            tqdm(
                total=len(keys),
                initial=len(done),
                desc="generalize",
                unit="trial",
                disable=args.no_progress,
            ) as bar,
        ):
            new = generalize.run_generalize(
                methods,
                args.parts,
                args.seed,
                directory,
                errors=args.errors,
                workers=args.workers or 1,
                progress=bar,
                scheduler=client,
                on_record=stream.write if stream is not None else None,
                skip=done,
                params=params,
                scenario=scenario,
            )
    except KeyboardInterrupt:
        print(interrupted_message(stream), file=sys.stderr)
        return 130
    finally:
        if client is not None:
            client.close()
        if keep is None:
            shutil.rmtree(directory, ignore_errors=True)
    records = in_job_order(keys, done, new)
    print(summarize(records, by="grasp_method"))
    failed = [r for r in records if not r.success]
    if failed:
        print(f"failed trials ({len(failed)}):")
        for r in failed[:20]:
            print(f"  {r.part}: {r.failure_reason}")
        if len(failed) > 20:
            print(f"  ... and {len(failed) - 20} more (see --json)")
    if keep is not None:
        print(f"part files in {keep}/ (rerun one: drake-kitting run --part {keep}/NAME.yaml)")
        if failed and args.errors == "experiment2" and failed[0].seed <= SEED_MAX:
            r = failed[0]
            pick = " ".join(f"{v:g}" for v in generalize.PICK_ERROR_2)
            place = " ".join(f"{v:g}" for v in generalize.PLACE_ERROR_2)
            print(
                f"  e.g. drake-kitting run --part {keep / (r.part + '.yaml')} --seed {r.seed} "
                f"--pick-error {pick} --place-error {place}"
            )
    if args.json:
        _write_json(args.json, records)
    if args.plot:
        generalize.plot_generalize(records, args.plot)
    return 0 if all(r.success for r in records) else 1


def _tune_parts(value: str, seed: int, directory, task_name: str):
    """``--parts`` of tune: comma-separated part names, part files or ``family:METHOD:N``
    (N parts of the generated family of METHOD, seeded by ``--seed``, written to
    ``directory``); each part must be kitted by the tuned task. Returns (parts, labels)."""
    from drake_kitting.config.part import load_part
    from drake_kitting.kitting import part_family

    parts, labels = [], []
    for item in [v.strip() for v in value.split(",") if v.strip()]:
        if item.startswith("family:"):
            bits = item.split(":")
            if (
                len(bits) != 3
                or bits[1] not in part_family.METHODS
                or not bits[2].isdigit()
                or int(bits[2]) < 1
            ):
                raise InputError(
                    CMDLINE,
                    "--parts",
                    f"expected family:METHOD:N with METHOD one of "
                    f"{', '.join(part_family.METHODS)} and N >= 1, got {item!r}",
                )
            paths = part_family.generate_family(bits[1], int(bits[2]), seed, directory)
            loaded = [(str(p), load_part(p)) for p in paths]
        else:
            loaded = [(item, _part_arg(item, "--parts"))]
        for part, spec in loaded:
            _check_tuned_task(spec, part, task_name)
            parts.append(part)
        labels.append(item)
    if not parts:
        raise InputError(CMDLINE, "--parts", "names no part")
    return parts, labels


def _check_tuned_task(spec, part: str, task_name: str) -> None:
    """The part must be kitted by the tuned task (else its configurations would not move it)."""
    from drake_kitting.kitting.trial import part_task_path

    used = part_task_path(spec).stem
    if used != task_name:
        raise InputError(
            CMDLINE,
            "--parts",
            f"{Path(part).stem} is kitted by task {used}, not {task_name}: tune that task",
        )


def _cmd_tune(args) -> int:
    import shutil
    import tempfile

    from tqdm import tqdm

    from drake_kitting.config.search import load_search_space, search_space_path
    from drake_kitting.kitting import tune
    from drake_kitting.kitting.montecarlo import connect_scheduler
    from drake_kitting.kitting.trial import rule_phases

    # Every input is checked before anything is simulated (and before any connection).
    path = search_space_path(args.task)
    if not path.is_file():
        raise InputError(CMDLINE, "--task", f"no search space {str(path)!r} (phases/search/)")
    space = load_search_space(path, rule_phases)
    _at_least(args.budget, 1, "--budget")
    _at_least(args.trials, 1, "--trials")
    _seed(args.seed)
    _positive(args.max_error, "--max-error")
    _check_executor(args)
    for value, option in ((args.plot, "--plot"), (args.out, "--out"), (args.study, "--study")):
        _out_path(value, option)
    directory = Path(tempfile.mkdtemp(prefix="drake_kitting_tune_"))
    client = None
    try:
        parts, labels = _tune_parts(args.parts, args.seed, directory, Path(space.task_file).stem)
        study = tune.open_study(space, labels, args.trials, args.seed, args.study)
        done = min(len(tune.completed(study)), args.budget)
        if done:
            print(f"resuming {args.study}: {done} of {args.budget} configurations scored")
        client = connect_scheduler(args.scheduler) if args.scheduler is not None else None
        per_config = len(parts) * args.trials

        def report(number, values, s):
            tqdm.write(
                f"configuration {number}: success {100 * s.success:.0f} %, cycle p95 "
                f"{s.cycle_p95:.3f} s, error p95 {s.error_p95:.3f} mm"
            )

        with tqdm(
            total=args.budget * per_config,
            initial=done * per_config,
            desc="tune",
            unit="trial",
            disable=args.no_progress,
        ) as bar:
            try:
                study = tune.run_tune(
                    space,
                    parts,
                    args.budget,
                    args.trials,
                    seed=args.seed,
                    study_path=args.study,
                    workers=args.workers or 1,
                    scheduler=client,
                    progress=bar,
                    on_config=report,
                    study=study,
                )
            except KeyboardInterrupt:
                where = f"; resume with the same command ({args.study})" if args.study else ""
                print(f"interrupted{where}", file=sys.stderr)
                return 130
    finally:
        if client is not None:
            client.close()
        shutil.rmtree(directory, ignore_errors=True)
    print(tune.format_front(study, space))
    if args.plot:
        tune.plot_front(study, args.plot, labels)
    chosen = tune.choose(tune.pareto_front(study), args.max_error)
    if chosen is None:
        print("no configuration kitted 99 % of its draws: nothing written")
        return 1
    print(
        f"chosen: configuration {chosen.number} (cycle p95 {chosen.values[0]:.3f} s, error p95 "
        f"{chosen.values[1]:.3f} mm); validate it on other seeds than {args.seed}"
    )
    if args.out:
        tune.write_overlay(args.out, study, chosen, space)
        print(f"wrote {args.out} (use it with --params {args.out})")
    return 0


def _cmd_diagram(args) -> int:
    from drake_kitting.kitting.trial import TrialSpec, build_trial

    _part_arg(args.part)
    _at_least(args.depth, 1, "--depth")
    _out_path(args.out, "--out")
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
    from drake_kitting.bench.suite import print_bench, run_bench

    _out_path(args.json, "--json")
    if args.fidelity:
        return _cmd_bench_fidelity(args)
    print_bench(run_bench(quick=args.quick, json_path=args.json))
    return 0


def _cmd_bench_fidelity(args) -> int:
    """``bench --fidelity``: the same Monte Carlo draws on the reference and the fast physics."""
    from tqdm import tqdm

    from drake_kitting.bench.fidelity import (
        DEFAULT_PARTS,
        ReuseMismatch,
        parse_physics,
        print_fidelity,
        run_fidelity,
    )

    _at_least(args.trials, 1, "--trials")
    _seed(args.seed)
    if args.workers is not None:
        _at_least(args.workers, 1, "--workers")
    parts = list(args.parts or DEFAULT_PARTS)
    for p in parts:
        _part_arg(p, "--parts")
    reference = _scenario_arg(args.reference, "--reference") if args.reference else None
    fast = _scenario_arg(args.fast, "--fast") if args.fast else None
    physics = parse_physics(args.set)
    reuse = None
    if args.reuse_reference is not None:
        try:
            reuse = json.loads(Path(args.reuse_reference).read_text())
        except (OSError, ValueError) as e:
            raise InputError(CMDLINE, "--reuse-reference", str(e)) from None
    with tqdm(
        total=2 * len(parts) * args.trials, desc="fidelity", unit="trial", disable=args.no_progress
    ) as bar:
        try:
            report = run_fidelity(
                parts,
                args.trials,
                seed=args.seed,
                workers=args.workers or 2,
                reference=reference,
                fast=fast,
                fast_physics=physics,
                progress=bar,
                json_path=args.json,
                reuse_reference=reuse,
            )
        except ReuseMismatch as e:
            raise InputError(CMDLINE, "--reuse-reference", str(e)) from None
    print_fidelity(report, draws=not args.summary)
    return 0 if report["passed"] else 1


def _cmd_station(args) -> int:
    from drake_kitting.bench.demo import run_station_demo

    _scenario_arg(args.scenario)
    _positive(args.duration, "--duration")
    _out_path(args.out, "--out")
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
    from drake_kitting.bench.station import bench_station, print_report

    _at_least(args.repeats, 1, "--repeats")
    _out_path(args.json, "--json")
    print_report(bench_station(repeats=args.repeats, json_path=args.json))
    return 0


def _add_params_option(parser) -> None:
    """``--params FILE`` (run, experiment, montecarlo, generalize): a phase-parameter overlay."""
    parser.add_argument(
        "--params",
        default=None,
        metavar="FILE",
        help="phase-parameter overlay YAML, e.g. drake-kitting tune --out (config/params.py)",
    )


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="drake-kitting", description=__doc__.splitlines()[0])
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
    r.add_argument(
        "--scenario", default=None, help="scenario YAML (default: scenarios/default.yaml)"
    )
    r.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="KIND[:KEY=VALUE,...]",
        help="inject a fault (repeatable): vacuum_loss, camera_blackout, no_feature, "
        "stuck_finger, part_missing, blocked_guide; keys at=S, on_phase=NAME, cups=A+B, "
        "finger=N, part=NAME, offset=X+Y+Z (config/faults.py)",
    )
    r.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    r.add_argument("--html", default=None, help="write a self-contained Meshcat replay")
    r.add_argument("--plot", default=None, help="write a PNG of the abstract data")
    r.add_argument("--json", default=None, help="write the trial record as JSON")
    _add_params_option(r)
    r.set_defaults(func=_cmd_run)

    e = sub.add_parser("experiment", help="the paper's Experiment 1 or 2")
    e.add_argument("number", type=int)
    e.add_argument("--trials", type=int, default=5)
    e.add_argument("--json", default=None)
    e.add_argument("--no-progress", action="store_true")
    e.add_argument(
        "--scenario",
        default=None,
        help="scenario YAML, e.g. scenarios/paper_tilted.yaml (default: scenarios/default.yaml)",
    )
    _add_params_option(e)
    e.set_defaults(func=_cmd_experiment)

    m = sub.add_parser("montecarlo", help="Monte Carlo over pose errors and sensor scales")
    m.add_argument("--part", default="resin_case_10cm", help="a part name, a part file or 'all'")
    m.add_argument("--trials", type=int, default=10)
    m.add_argument("--workers", type=int, default=None, help="local worker processes (default 1)")
    m.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the trials on a Dask cluster, e.g. tcp://10.0.0.5:8786 (not with --workers)",
    )
    m.add_argument("--seed", type=int, default=0)
    m.add_argument(
        "--scenario", default=None, help="scenario YAML (default: scenarios/default.yaml)"
    )
    m.add_argument(
        "--json",
        default=None,
        metavar="FILE",
        help="write the records as JSON, in job order; each record also streams, as its trial "
        "ends, to the JSON Lines file beside it (FILE with .json replaced by .jsonl, or .jsonl "
        "appended), so that a killed run keeps every finished trial",
    )
    m.add_argument(
        "--resume",
        default=None,
        metavar="FILE",
        help="a killed run's .jsonl: run only the trials it lacks (give the same --part, "
        "--trials, --seed, --scenario) and append them to it; the records are those of an "
        "uninterrupted run",
    )
    m.add_argument("--plot", default=None, help="PNG of cycle-time and error histograms")
    m.add_argument("--no-progress", action="store_true")
    _add_params_option(m)
    m.set_defaults(func=_cmd_montecarlo)

    g = sub.add_parser(
        "generalize",
        help="kit generated parts (part_family) once each with their grasp method's task",
        description="Generalization to unseen parts: --parts N generated parts of each grasp "
        "method (part k from the family seed S), each kitted once by its grasp method's task at "
        "the Experiment-2 pose errors (pick +10 mm / +1.5 deg, place -10 mm / -1.5 deg) or with "
        "Monte Carlo draws (pose errors, +-30 % sensor scales; draw (S, k)). Prints per method "
        "the success rate, cycle time and placement error p50/p95/max, and the failure reasons. "
        "Exit 0 if every part was kitted, 1 otherwise, 2 on bad options.",
    )
    g.add_argument(
        "--method", required=True, metavar="NAME|all", help="a grasp method, or 'all' (the four)"
    )
    g.add_argument("--parts", type=int, required=True, help="generated parts per grasp method")
    g.add_argument("--seed", type=int, default=0, help="the family seed S (default 0)")
    g.add_argument(
        "--errors",
        choices=("experiment2", "montecarlo"),
        default="experiment2",
        help="the given poses' errors: Experiment 2's (default) or Monte Carlo draws",
    )
    g.add_argument(
        "--scenario", default=None, help="scenario YAML (default: scenarios/default.yaml)"
    )
    g.add_argument("--workers", type=int, default=None, help="local worker processes (default 1)")
    g.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the trials on a Dask cluster, e.g. tcp://10.0.0.5:8786 (not with --workers); "
        "each job carries its part file's text, so the workers need not share this disk",
    )
    g.add_argument(
        "--json",
        default=None,
        metavar="FILE",
        help="write the records as JSON, in job order; each also streams, as its trial ends, "
        "to FILE with .json replaced by .jsonl (or .jsonl appended)",
    )
    g.add_argument(
        "--plot",
        default=None,
        metavar="FILE",
        help="PNG, per method: cycle-time and error histograms, error vs cycle time",
    )
    g.add_argument(
        "--keep-parts",
        default=None,
        metavar="DIR",
        help="save the generated part files in DIR (created; its parent must exist), e.g. to "
        "rerun a failure with 'drake-kitting run --part DIR/NAME.yaml' (default: a temporary "
        "directory, removed at the end)",
    )
    g.add_argument(
        "--resume",
        default=None,
        metavar="FILE",
        help="a killed run's .jsonl: run only the trials it lacks (same --method, --parts, "
        "--seed, --errors) and append them to it",
    )
    g.add_argument("--no-progress", action="store_true")
    _add_params_option(g)
    g.set_defaults(func=_cmd_generalize)

    t = sub.add_parser(
        "tune", help="tune a task's phase parameters for speed and accuracy (Optuna)"
    )
    t.add_argument(
        "--task", required=True, help="a task's search space (phases/search/NAME.yaml) or a file"
    )
    t.add_argument(
        "--parts",
        required=True,
        help="comma-separated part names, part files or family:METHOD:N (generated parts)",
    )
    t.add_argument("--budget", type=int, required=True, help="configurations in the study")
    t.add_argument("--trials", type=int, required=True, help="Monte Carlo draws per part")
    t.add_argument("--seed", type=int, default=0, help="the draws' seed (default 0)")
    t.add_argument("--workers", type=int, default=None, help="local worker processes (default 1)")
    t.add_argument("--scheduler", default=None, help="a Dask scheduler ADDRESS instead")
    t.add_argument("--study", default=None, help="study file to store and resume (.db: SQLite)")
    t.add_argument("--plot", default=None, help="PNG of the Pareto front")
    t.add_argument("--out", default=None, help="write the chosen configuration (--params FILE)")
    t.add_argument(
        "--max-error",
        type=float,
        default=0.5,
        help="choose the fastest front point with error p95 below this [mm] (default 0.5)",
    )
    t.add_argument("--no-progress", action="store_true")
    t.set_defaults(func=_cmd_tune)

    d = sub.add_parser("diagram", help="write the whole diagram as Graphviz dot (and SVG)")
    d.add_argument("--out", default="diagram.dot")
    d.add_argument("--part", default="resin_case_10cm")
    d.add_argument("--depth", type=int, default=2)
    d.set_defaults(func=_cmd_diagram)

    bb = sub.add_parser("bench", help="the speed figures: tick, vision, render, RTF, Monte Carlo")
    bb.add_argument("--quick", action="store_true", help="fewer repeats")
    bb.add_argument("--json", default=None)
    f = bb.add_argument_group(
        "fidelity check (--fidelity): the same Monte Carlo draws on the reference and the fast "
        "physics, compared draw by draw (exit 1 unless it passes)"
    )
    f.add_argument("--fidelity", action="store_true", help="run the fidelity check instead")
    f.add_argument("--trials", type=int, default=20, help="draws per part (default 20)")
    f.add_argument(
        "--parts",
        nargs="+",
        default=None,
        help="parts (default: the Experiment-2 and Experiment-1 parts)",
    )
    f.add_argument("--seed", type=int, default=1000, help="Monte Carlo seed (default 1000)")
    f.add_argument("--workers", type=int, default=None, help="worker processes (default 2)")
    f.add_argument(
        "--reference",
        default=None,
        help="scenario of the reference physics (default: scenarios/reference.yaml)",
    )
    f.add_argument(
        "--fast",
        default=None,
        help="scenario of the fast physics (default: scenarios/default.yaml)",
    )
    f.add_argument(
        "--set",
        action="append",
        default=None,
        metavar="FIELD=VALUE",
        help="a physics field of the fast scenario, e.g. time_step=0.002 (repeatable)",
    )
    f.add_argument(
        "--reuse-reference",
        default=None,
        metavar="FILE",
        help="take the reference side from an earlier --fidelity --json FILE of the same parts, "
        "trials, seed and reference physics (to price several fast physics against one run)",
    )
    f.add_argument("--summary", action="store_true", help="per part only, not every draw")
    f.add_argument("--no-progress", action="store_true")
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
    try:
        args = parser.parse_args(argv)
        return args.func(args)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
