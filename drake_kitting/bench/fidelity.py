"""The fidelity check (issue 14): does a faster physics give the same answers as the reference?

The same Monte Carlo draws (``kitting/montecarlo.py``: given-pose errors, sensor scale errors,
camera scale, sensor noise — all fixed by ``(seed, k)``) are run on two worlds that differ only
in their physics: the *reference* (``scenarios/reference.yaml``: a 1 ms SAP plant, sampled
output ports, every contact as it was) and the *fast* one (by default the shipped default,
``scenarios/default.yaml``). Each draw is compared: its outcome (success), its placement error
and its cycle time. The fast physics may be the default only where

* every draw has the same outcome on both;
* the placement error differs by at most :data:`MAX_ERROR_DIFF_MM` at p95 (of ``|Δerror|``);
* the cycle time differs by at most :data:`MAX_CYCLE_DIFF_S` at p95 (of ``|Δcycle|``);

for every part (the p95 is taken per part, over the draws where both physics give a value).
Draws are seeded ≥ 1000 (:data:`DEFAULT_SEED`), away from the seeds the tasks were tuned on.

``drake-kitting bench --fidelity [--trials N] [--parts P ...] [--workers K] [--reference FILE]
[--fast FILE] [--json FILE]`` prints the table; :func:`run_fidelity` returns the report.
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

#: The Experiment-2 parts and the Experiment-1 (pinch) parts.
DEFAULT_PARTS = (
    "resin_case_10cm",
    "resin_part_1cm",
    "pcb",
    "steel_bracket",
    "brass_block",
    "thin_steel_plate",
)
DEFAULT_TRIALS = 20
DEFAULT_SEED = 1000
#: The issue's criteria: p95 of |Δ placement error| [mm] and of |Δ cycle time| [s].
MAX_ERROR_DIFF_MM = 0.15
MAX_CYCLE_DIFF_S = 0.1
#: The scenario fields that make the physics (everything else of the two worlds must agree).
PHYSICS_FIELDS = (
    "time_step",
    "discrete_contact_approximation",
    "sampled_output_ports",
    "lock_idle_joints",
)


def _p95(values) -> float:
    return float(np.percentile(values, 95)) if len(values) else 0.0


def _diff(a, b):
    return None if a is None or b is None else float(b) - float(a)


def physics_of(scenario) -> dict:
    """The physics fields of ``scenario`` (:data:`PHYSICS_FIELDS` it has)."""
    return {f: getattr(scenario, f) for f in PHYSICS_FIELDS if hasattr(scenario, f)}


def other_differences(reference, fast) -> list[str]:
    """The non-physics scenario fields in which the two worlds differ (should be none)."""
    a, b = dataclasses.asdict(reference), dataclasses.asdict(fast)
    return sorted(k for k in a if k not in PHYSICS_FIELDS and a[k] != b.get(k))


def compare(reference_records, fast_records) -> dict:
    """Draw by draw comparison of two lists of TrialRecords of the same jobs (same order);
    returns the report's ``parts`` (per part: draws, summary, verdict) and overall verdict."""
    parts: dict[str, dict] = {}
    for r, f in zip(reference_records, fast_records, strict=True):
        if (r.part, r.trial, r.seed) != (f.part, f.trial, f.seed):
            raise ValueError(
                f"records of different draws: {r.part} {r.trial} vs {f.part} {f.trial}"
            )
        d_err = _diff(r.place_error_mm, f.place_error_mm)
        d_cyc = _diff(r.cycle_time_s, f.cycle_time_s)
        parts.setdefault(r.part, {"draws": []})["draws"].append(
            {
                "trial": r.trial,
                "seed": r.seed,
                "success": [bool(r.success), bool(f.success)],
                "same_outcome": bool(r.success) == bool(f.success),
                "place_error_mm": [r.place_error_mm, f.place_error_mm],
                "cycle_time_s": [r.cycle_time_s, f.cycle_time_s],
                "d_error_mm": d_err,
                "d_cycle_s": d_cyc,
                "failure_reason": [r.failure_reason, f.failure_reason],
            }
        )
    ok_all = True
    for p in parts.values():
        draws = p["draws"]
        d_err = [abs(d["d_error_mm"]) for d in draws if d["d_error_mm"] is not None]
        d_cyc = [abs(d["d_cycle_s"]) for d in draws if d["d_cycle_s"] is not None]
        worst_err = max(draws, key=lambda d: abs(d["d_error_mm"] or 0.0))
        worst_cyc = max(draws, key=lambda d: abs(d["d_cycle_s"] or 0.0))
        summary = {
            "draws": len(draws),
            "same_outcome": sum(d["same_outcome"] for d in draws),
            "success_reference": sum(d["success"][0] for d in draws),
            "success_fast": sum(d["success"][1] for d in draws),
            "d_error_mm_p95": _p95(d_err),
            "d_error_mm_max": max(d_err, default=0.0),
            "d_error_mm_max_trial": worst_err["trial"],
            "d_cycle_s_p95": _p95(d_cyc),
            "d_cycle_s_max": max(d_cyc, default=0.0),
            "d_cycle_s_max_trial": worst_cyc["trial"],
            "error_missing": sum(d["d_error_mm"] is None for d in draws),
            "cycle_missing": sum(d["d_cycle_s"] is None for d in draws),
        }
        checks = {
            "same_outcome": summary["same_outcome"] == summary["draws"],
            "error_p95": summary["d_error_mm_p95"] <= MAX_ERROR_DIFF_MM,
            "cycle_p95": summary["d_cycle_s_p95"] <= MAX_CYCLE_DIFF_S,
        }
        p["summary"] = summary
        p["checks"] = checks
        p["passed"] = all(checks.values())
        ok_all = ok_all and p["passed"]
    return {"parts": parts, "passed": ok_all}


def _load(scenario):
    from drake_kitting.config.scenario import Scenario, load_scenario

    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def parse_physics(items, option: str = "--set") -> dict:
    """``["time_step=0.002", ...]`` → ``{"time_step": 0.002, ...}`` (values read as YAML);
    InputError unless every key is one of :data:`PHYSICS_FIELDS`."""
    import yaml

    from drake_kitting.errors import InputError

    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or key not in PHYSICS_FIELDS:
            raise InputError(
                "<command line>", option, f"expected FIELD=VALUE, FIELD one of {PHYSICS_FIELDS}"
            )
        out[key] = yaml.safe_load(value)
    return out


def with_physics(scenario, physics: dict):
    """``scenario`` with its physics fields replaced by ``physics``, validated as a scenario
    file would be."""
    from drake_kitting.config.scenario import scenario_from_dict

    if not physics:
        return scenario
    data = dataclasses.asdict(scenario)
    data.update(physics)
    return scenario_from_dict(data, "<physics>")


def run_fidelity(
    parts=DEFAULT_PARTS,
    trials: int = DEFAULT_TRIALS,
    seed: int = DEFAULT_SEED,
    workers: int = 2,
    reference=None,
    fast=None,
    fast_physics: dict | None = None,
    progress=None,
    json_path: str | None = None,
    reuse_reference: dict | None = None,
) -> dict:
    """Run ``trials`` Monte Carlo draws of every part (seed ``seed``) on the ``reference``
    physics and on the ``fast`` one (scenario files or ``Scenario`` objects; defaults
    ``scenarios/reference.yaml`` and ``scenarios/default.yaml``; ``fast_physics``: physics
    fields to set on the fast one, :func:`with_physics`) and compare them draw by draw
    (:func:`compare`). Both physics' trials run interleaved in one pool (:func:`run_draws`);
    the sums of their trials' wall times give each physics' cost.

    ``reuse_reference``: an earlier report (its JSON) of the same parts, trials, seed and
    reference physics, whose reference side is taken instead of running it again (to price
    several fast physics against one reference run; the code must not have changed between)."""
    from drake_kitting.paths import SCENARIOS_DIR

    reference = _load(reference if reference is not None else SCENARIOS_DIR / "reference.yaml")
    fast = with_physics(_load(fast), fast_physics)
    parts = list(parts)
    out: dict = {
        "parts_run": parts,
        "trials": trials,
        "seed": seed,
        "workers": workers,
        "reference_physics": physics_of(reference),
        "fast_physics": physics_of(fast),
        "other_differences": other_differences(reference, fast),
        "criteria": {
            "same_outcome": "every draw",
            "d_error_mm_p95_max": MAX_ERROR_DIFF_MM,
            "d_cycle_s_p95_max": MAX_CYCLE_DIFF_S,
        },
    }
    sides = {"reference": reference, "fast": fast}
    records: dict = {}
    if reuse_reference is not None:
        records["reference"] = reference_records(reuse_reference, out)
        out["reference_trial_wall_s"] = reuse_reference.get("reference_trial_wall_s", math.nan)
        out["reference_reused"] = True
        del sides["reference"]
    # Both physics' trials interleaved in one pool, so that the machine's load falls alike.
    jobs = [
        (name, (part, seed, k, scenario))
        for part in parts
        for k in range(trials)
        for name, scenario in sides.items()
    ]
    t0 = time.perf_counter()
    done = run_draws([job for _, job in jobs], workers, progress)
    out["wall_s"] = time.perf_counter() - t0
    for name in sides:
        records[name] = [r for (n, _), r in zip(jobs, done, strict=True) if n == name]
        # Wall seconds of its trials (each in one worker): what one trial of it costs.
        out[f"{name}_trial_wall_s"] = float(sum(r.wall_time_s for r in records[name]))
    for name in ("reference", "fast"):
        out[f"{name}_trial_wall_s_median"] = float(
            np.median([r.wall_time_s for r in records[name]]) if name in sides else np.nan
        )
    out["fast_speedup"] = out["reference_trial_wall_s"] / out["fast_trial_wall_s"]
    out.update(compare(records["reference"], records["fast"]))
    if out["other_differences"]:
        out["passed"] = False
    if json_path:
        with open(json_path, "w") as f:
            json.dump(out, f, indent=1)
    return out


class ReuseMismatch(ValueError):
    """The report given to reuse is not of the same reference run."""


@dataclasses.dataclass
class _Outcome:
    """What :func:`compare` reads of a TrialRecord (rebuilt from a report's draws)."""

    part: str
    trial: int
    seed: int
    success: bool
    place_error_mm: float | None
    cycle_time_s: float | None
    failure_reason: str | None
    wall_time_s: float = 0.0


def reference_records(report: dict, like: dict) -> list[_Outcome]:
    """The reference side of an earlier ``report`` as records, in job order; ValueError unless
    it ran the same parts, trials, seed and reference physics as ``like``."""
    for key in ("parts_run", "trials", "seed", "reference_physics"):
        if report.get(key) != like[key]:
            raise ReuseMismatch(f"the reused report differs in {key}: {report.get(key)!r}")
    out = []
    for part in report["parts_run"]:
        for d in report["parts"][part]["draws"]:
            out.append(
                _Outcome(
                    part,
                    d["trial"],
                    d["seed"],
                    d["success"][0],
                    d["place_error_mm"][0],
                    d["cycle_time_s"][0],
                    d["failure_reason"][0],
                )
            )
    return out


def run_draw(job):
    """Monte Carlo trial ``k`` of ``part`` (``montecarlo.trial_spec``: the same draw as
    ``drake-kitting montecarlo`` runs) on ``scenario``, with the station's between-step work
    attached (``Station.attach``: the idle-joint locks, if the scenario has them)."""
    from drake_kitting.kitting.montecarlo import trial_spec
    from drake_kitting.kitting.trial import build_trial, run_trial

    part, seed, k, scenario = job
    spec = trial_spec(part, seed, k, scenario)
    trial = build_trial(spec)
    trial.station.attach(trial.simulator)
    record, _ = run_trial(spec, trial_index=k, trial=trial)
    return record


def run_draws(jobs, workers: int = 1, progress=None) -> list:
    """:func:`run_draw` of every job, in this process (``workers`` <= 1) or a forkserver pool
    (as ``montecarlo.run_jobs`` does); the records in job order."""
    if workers <= 1:
        out = []
        for job in jobs:
            out.append(run_draw(job))
            if progress is not None:
                progress.update(1)
        return out
    results = {}
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("forkserver")
    ) as pool:
        futures = {pool.submit(run_draw, job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            if progress is not None:
                progress.update(1)
    return [results[i] for i in range(len(jobs))]


def _fmt(v, spec: str) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def print_fidelity(report: dict, draws: bool = True) -> None:
    """The side-by-side table: per part every draw (``draws``), then the summary and verdict."""
    print(f"reference physics: {report['reference_physics']}")
    print(f"fast physics:      {report['fast_physics']}")
    if report["other_differences"]:
        print(f"NOT COMPARABLE: the worlds also differ in {report['other_differences']}")
    print(
        f"{report['trials']} draws per part, seed {report['seed']}; criteria: same outcome "
        f"every draw, p95 |Δerror| ≤ {MAX_ERROR_DIFF_MM} mm, p95 |Δcycle| ≤ {MAX_CYCLE_DIFF_S} s"
    )
    for part, p in report["parts"].items():
        print(f"\n{part}")
        if draws:
            print(
                f"  {'draw':>4}  {'success ref/fast':>16}  {'error ref / fast mm':>20}  "
                f"{'Δ mm':>7}  {'cycle ref / fast s':>19}  {'Δ s':>7}"
            )
            for d in p["draws"]:
                ok = "/".join("yes" if s else "NO" for s in d["success"])
                mark = "" if d["same_outcome"] else "   <- outcome differs"
                e, c = d["place_error_mm"], d["cycle_time_s"]
                print(
                    f"  {d['trial']:>4}  {ok:>16}  {_fmt(e[0], '8.3f')} / {_fmt(e[1], '8.3f')}  "
                    f"{_fmt(d['d_error_mm'], '+7.3f')}  {_fmt(c[0], '8.3f')} / "
                    f"{_fmt(c[1], '8.3f')}  {_fmt(d['d_cycle_s'], '+7.3f')}{mark}"
                )
        s = p["summary"]
        print(
            f"  same outcome {s['same_outcome']}/{s['draws']} (success ref {s['success_reference']}"
            f", fast {s['success_fast']}); |Δerror| p95 {s['d_error_mm_p95']:.3f} mm, max "
            f"{s['d_error_mm_max']:.3f} (draw {s['d_error_mm_max_trial']}); |Δcycle| p95 "
            f"{s['d_cycle_s_p95']:.3f} s, max {s['d_cycle_s_max']:.3f} "
            f"(draw {s['d_cycle_s_max_trial']})  -> {'pass' if p['passed'] else 'FAIL'}"
        )
    print(
        f"\ncost of a trial (wall seconds summed over its trials, both physics interleaved on "
        f"{report['workers']} workers): reference {report['reference_trial_wall_s']:.0f} s, "
        f"fast {report['fast_trial_wall_s']:.0f} s ({report['fast_speedup']:.2f}× faster)"
    )
    failed = [k for k, p in report["parts"].items() if not p["passed"]]
    verdict = "PASS" if report["passed"] else f"FAIL ({', '.join(failed) or 'worlds differ'})"
    print(f"verdict: {verdict}")
