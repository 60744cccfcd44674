"""Monte Carlo over given-pose errors and sensor calibration (issue 5, first part: a local pool).

Each trial draws, from its own seed (``numpy.random.SeedSequence([seed, k])``):

* given-pose errors, uniform within ±10 mm (x, y), ±3 mm (z) and ±1.5° (roll, pitch, yaw), for
  the pick and the place independently;
* pad-sensor scale errors, uniform within ±30 % per cup for push-in and for tilt (the paper's
  claim that the sensors need no precise calibration, DESIGN §2.1); sensor noise stays on.

The same seed gives the same trial whatever the executor: a trial's draw depends only on its
``(seed, k)``, and the simulation is deterministic. Not yet here: camera scale errors, the Dask
executor, fault injection (the rest of issue 5).
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from drake_kitting.kitting.trial import TrialRecord, TrialSpec, run_trial
from drake_kitting.station.scenario import load_scenario

POSE_ERROR_BOUNDS = np.array([10.0, 10.0, 3.0, 1.5, 1.5, 1.5])  # mm, deg
SCALE_ERROR = 0.30


@dataclass
class Draw:
    pick_error: list[float]
    place_error: list[float]
    push_scale: list[float]
    tilt_scale: list[float]


def draw(seed: int, k: int) -> Draw:
    """The random draw of trial ``k`` of a run seeded ``seed``."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, k]))
    b = POSE_ERROR_BOUNDS
    return Draw(
        pick_error=list(rng.uniform(-b, b)),
        place_error=list(rng.uniform(-b, b)),
        push_scale=list(1.0 + rng.uniform(-SCALE_ERROR, SCALE_ERROR, 6)),
        tilt_scale=list(1.0 + rng.uniform(-SCALE_ERROR, SCALE_ERROR, 6)),
    )


def trial_spec(part: str, seed: int, k: int) -> TrialSpec:
    d = draw(seed, k)
    s = load_scenario()
    pad = dataclasses.replace(s.pad_sensor, push_scale=d.push_scale, tilt_scale=d.tilt_scale)
    return TrialSpec(
        part=part,
        seed=seed * 100003 + k,
        pick_error=d.pick_error,
        place_error=d.place_error,
        scenario=s.replace(pad_sensor=pad),
    )


def _run_one(job) -> TrialRecord:
    part, seed, k = job
    record, _ = run_trial(trial_spec(part, seed, k), trial_index=k)
    return record


def run_montecarlo(parts, trials: int, seed: int = 0, workers: int = 1, progress=None):
    """All trials of all parts; ``workers`` > 1 runs them in a local process pool."""
    jobs = [(p, seed, k) for p in parts for k in range(trials)]
    if workers <= 1:
        results = map(_run_one, jobs)
        pool = None
    else:
        pool = ProcessPoolExecutor(max_workers=workers)
        results = pool.map(_run_one, jobs)
    records = []
    try:
        for r in results:
            records.append(r)
            if progress is not None:
                progress.update(1)
    finally:
        if pool is not None:
            pool.shutdown()
    return records


def _pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def plot_histograms(records, path: str) -> None:
    """PNG: histograms of cycle time and placement error per part."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parts = list(dict.fromkeys(r.part for r in records))
    fig, axes = plt.subplots(len(parts), 2, figsize=(9, 2.6 * len(parts)), squeeze=False)
    for row, part in zip(axes, parts, strict=True):
        rs = [r for r in records if r.part == part]
        row[0].hist([r.cycle_time_s for r in rs if r.cycle_time_s is not None], bins=20)
        row[0].set_xlabel("cycle time [s]")
        row[0].set_title(part, fontsize=9)
        row[1].hist(
            [min(r.place_error_mm, 10.0) for r in rs if r.place_error_mm is not None], bins=20
        )
        row[1].set_xlabel("placement error [mm] (clipped at 10)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def summarize(records) -> str:
    """Per part: success rate, cycle time and placement error p50 / p95 / max, failure reasons."""
    lines = [
        f"{'part':<18}{'success':>9}  {'cycle p50/p95/max s':>22}  {'error p50/p95/max mm':>23}",
    ]
    for part in dict.fromkeys(r.part for r in records):
        rs = [r for r in records if r.part == part]
        ok = [r for r in rs if r.success]
        t = [r.cycle_time_s for r in rs if r.cycle_time_s is not None]
        e = [r.place_error_mm for r in rs if r.place_error_mm is not None]
        lines.append(
            f"{part:<18}{100.0 * len(ok) / len(rs):>8.1f}%  "
            f"{_pct(t, 50):>6.2f} /{_pct(t, 95):>6.2f} /{max(t, default=float('nan')):>6.2f}  "
            f"{_pct(e, 50):>7.2f} /{_pct(e, 95):>7.2f} /{max(e, default=float('nan')):>7.2f}"
        )
        reasons: dict[str, int] = {}
        for r in rs:
            if not r.success:
                key = (r.failure_reason or "?").split(" (")[0]
                reasons[key] = reasons.get(key, 0) + 1
        if reasons:
            lines.append("    failures: " + ", ".join(f"{k} ×{v}" for k, v in reasons.items()))
    return "\n".join(lines)
