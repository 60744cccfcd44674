"""The paper's experiments (Abe et al. §4), reproduced in simulation.

* **Experiment 1**: one program (the ``pinch_3`` task) pinches the three hard parts — the
  heaviest with an off-centre centre of mass, the densest, the thin uneven one — 5 trials each.
* **Experiment 2**: 5 trials each of the 10 cm resin case (large-pad suction, guide contact), the
  1 cm resin part (small-pad suction, camera on the guide mark) and the PCB (3-finger pinch, guide
  contact), with the given pick pose off by +10 mm / +1.5° and the place pose by −10 mm / −1.5°.
  The linear error is applied along x and y; the angular error is a tilt (about x), as in the
  paper, whose ±1.5° is the tilt of a table built from aluminium frames (5 mm over 20 cm).

The printed table has the paper's columns beside the paper's numbers (Table 2).
"""

from __future__ import annotations

import statistics

from tqdm import tqdm

from drake_kitting.kitting.trial import TrialSpec, run_trial

EXPERIMENT_1_PARTS = ("steel_bracket", "brass_block", "thin_steel_plate")
EXPERIMENT_2_PARTS = ("resin_case_10cm", "resin_part_1cm", "pcb")
#: Paper, Table 2: (error mean, error max) mm, (time mean, time max) s.
PAPER_TABLE_2 = {
    "resin_case_10cm": ((2.9, 4.0), (3.8, 4.0)),
    "resin_part_1cm": ((1.0, 1.0), (3.6, 3.7)),
    "pcb": ((0.0, 0.0), (3.6, 3.9)),
}
PICK_ERROR_2 = [10.0, 10.0, 0.0, 1.5, 0.0, 0.0]
PLACE_ERROR_2 = [-10.0, -10.0, 0.0, -1.5, 0.0, 0.0]


def run_experiment(
    number: int, trials: int = 5, progress: bool = True, scenario=None, params=None
) -> list:
    """Run experiment 1 or 2; returns the TrialRecords. ``scenario``: the world of every trial
    (default ``scenarios/default.yaml``). Where it gives the upper system's beliefs of the
    world (``given_*_pose``, e.g. ``scenarios/paper_tilted.yaml``), the world carries the tilt:
    the given poses are those beliefs off by the experiment's position errors only. ``params``:
    a phase-parameter overlay for every trial (``config/params.py``), or None."""
    if number == 1:
        parts, pick, place = EXPERIMENT_1_PARTS, [0.0] * 6, [0.0] * 6
    elif number == 2:
        parts, pick, place = EXPERIMENT_2_PARTS, PICK_ERROR_2, PLACE_ERROR_2
    else:
        raise ValueError(f"no experiment {number}")
    if scenario is not None and (scenario.given_pick_surface_pose or scenario.given_fixture_pose):
        pick, place = [*pick[0:3], 0.0, 0.0, 0.0], [*place[0:3], 0.0, 0.0, 0.0]
    jobs = [(p, k) for p in parts for k in range(trials)]
    records = []
    for part, k in tqdm(jobs, desc=f"experiment {number}", disable=not progress, unit="trial"):
        spec = TrialSpec(
            part=part,
            seed=k,
            pick_error=list(pick),
            place_error=list(place),
            scenario=scenario,
            params=params,
        )
        record, _ = run_trial(spec, trial_index=k)
        records.append(record)
    return records


def _stats(values):
    values = [v for v in values if v is not None]
    if not values:
        return float("nan"), float("nan")
    return statistics.fmean(values), max(values)


def format_table(records) -> str:
    """Table 2 of the paper, with our numbers beside the paper's."""
    parts = list(dict.fromkeys(r.part for r in records))
    head = (
        f"{'part':<18}{'grasp':<15}{'ok':>6}  {'error mean/max mm':>18}  {'paper':>11}  "
        f"{'time mean/max s':>16}  {'paper':>10}"
    )
    lines = [head, "-" * len(head)]
    for part in parts:
        rs = [r for r in records if r.part == part]
        ok = sum(r.success for r in rs)
        e_mean, e_max = _stats([r.place_error_mm for r in rs])
        t_mean, t_max = _stats([r.cycle_time_s for r in rs])
        paper = PAPER_TABLE_2.get(part)
        pe = f"{paper[0][0]:.1f}/{paper[0][1]:.1f}" if paper else "-"
        pt = f"{paper[1][0]:.1f}/{paper[1][1]:.1f}" if paper else "-"
        lines.append(
            f"{part:<18}{rs[0].grasp_method:<15}{ok:>3}/{len(rs):<2}  "
            f"{e_mean:>8.2f} / {e_max:<7.2f}  {pe:>11}  {t_mean:>7.2f} / {t_max:<6.2f}  {pt:>10}"
        )
        for r in rs:
            if not r.success:
                lines.append(f"    trial {r.trial}: failed: {r.failure_reason}")
    return "\n".join(lines)


def phase_time_report(records) -> str:
    """Where the time goes: median duration of each phase, per part."""
    lines = []
    for part in dict.fromkeys(r.part for r in records):
        rs = [r for r in records if r.part == part]
        durations: dict[str, list[float]] = {}
        for r in rs:
            for p in r.phases:
                if p["t_end"] is not None:
                    durations.setdefault(p["name"], []).append(p["t_end"] - p["t_start"])
        cells = ", ".join(f"{n} {statistics.median(d):.2f}" for n, d in durations.items())
        lines.append(f"{part}: {cells}")
    return "\n".join(lines)
