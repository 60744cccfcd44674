"""Generalization to unseen parts (issue 13, item 2): ``drake-kitting generalize``.

The paper's claim is that one control program kits many kinds of parts once the parts are data
(OMRON's data abstraction: a new part needs a part file, not new code). This runs that claim on
parts nobody tuned for: ``part_family.generate_family(method, n, seed, dir)`` writes ``n``
random part files of each grasp method, and each is kitted once by its grasp method's task
(the part's ``task``, as any part), either

* at the **Experiment-2 errors** (``errors="experiment2"``, the default): the given pick pose
  off by +10 mm / +1.5° and the place pose by −10 mm / −1.5° (``experiments.PICK_ERROR_2``,
  ``PLACE_ERROR_2``), the scenario's nominal sensors; or
* with a **Monte Carlo draw** (``errors="montecarlo"``): ``montecarlo.trial_spec(part, S, k)``,
  random pose errors and ±30 % pad-sensor and camera scales.

Seeds: generated part ``k`` of every method comes from the family seed ``S``
(``generate_part(method, S, k)``); its trial's draw (Monte Carlo errors) is ``draw(S, k)`` and its
simulation seed ``S * 100003 + k``, as in ``montecarlo.trial_spec``. A job's key is
``(part name, S, k)`` (``records.job_key``): records stream and resume as montecarlo's do
(``records.py``). The records are the usual ``TrialRecord`` s; a trial that raises (a generated
part the pipeline cannot handle) is a failed record whose ``failure_reason`` names the
exception, so that one odd part does not end the run.

Where the part files live: the jobs carry each part file's path *and its text*. A worker that
sees the same file at that path (this process, the local pool, a Dask worker on this machine)
uses it; any other (a remote Dask worker) writes the text to a temporary directory of its own
and runs from there. Limitation: only the part file travels, so a generated part that referred
to mesh files beside it would need those files on the workers' disks too.
"""

from __future__ import annotations

import shutil
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from drake_kitting.kitting import part_family
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.montecarlo import run_jobs, trial_spec
from drake_kitting.kitting.records import job_key
from drake_kitting.kitting.trial import TrialRecord, TrialSpec, run_trial

ERRORS = ("experiment2", "montecarlo")


@dataclass(frozen=True)
class GeneralizeJob:
    """One generated part's trial, as shipped to a worker."""

    method: str
    seed: int
    index: int
    #: The part file on the machine that generated it, and its text (for other machines).
    path: str
    text: str
    errors: str = "experiment2"
    #: A phase-parameter overlay (``config/params.py``), or None.
    params: object = None
    #: The world (a loaded ``Scenario``), or None: ``scenarios/default.yaml``.
    scenario: object = None

    @property
    def name(self) -> str:
        return Path(self.path).stem


def part_name(method: str, seed: int, index: int) -> str:
    """The generated part's name (``part_family.generate_part``'s naming)."""
    return f"gen_{method}_s{seed}_{index:03d}"


def generalize_keys(methods, n: int, seed: int) -> list[tuple[str, int, int]]:
    """The job keys of a run, in job order: method by method, ``k`` = 0 .. ``n`` - 1."""
    return [job_key(part_name(m, seed, k), seed, k) for m in methods for k in range(n)]


def run_header(methods, n: int, seed: int, errors: str) -> dict:
    """What decides a run's jobs (the first line of its JSON Lines file, ``records.py``)."""
    return {
        "command": "generalize",
        "methods": list(methods),
        "parts": n,
        "seed": seed,
        "errors": errors,
    }


def generate_parts(methods, n: int, seed: int, directory) -> list[GeneralizeJob]:
    """Write ``n`` generated parts of each method to ``directory``; their jobs, in job order
    (with ``errors`` left at its default)."""
    jobs = []
    for method in methods:
        paths = part_family.generate_family(method, n, seed, directory)
        for k, path in enumerate(paths):
            path = Path(path)
            if path.stem != part_name(method, seed, k):
                raise RuntimeError(
                    f"part_family wrote {path.name} as part {k} of {method} (seed {seed}), "
                    f"expected {part_name(method, seed, k)}.yaml"
                )
            jobs.append(GeneralizeJob(method, seed, k, str(path.resolve()), path.read_text()))
    return jobs


def job_spec(
    part: str, seed: int, index: int, errors: str = "experiment2", params=None, scenario=None
) -> TrialSpec:
    """The trial of generated part ``index`` (a part file ``part``) at the chosen errors, with
    the phase-parameter overlay ``params`` (or None), in ``scenario`` (or the default world)."""
    if errors == "montecarlo":
        return trial_spec(part, seed, index, scenario=scenario, params=params)
    if errors != "experiment2":
        raise ValueError(f"errors must be one of {ERRORS}, got {errors!r}")
    return TrialSpec(
        part=part,
        seed=seed * 100003 + index,
        pick_error=list(PICK_ERROR_2),
        place_error=list(PLACE_ERROR_2),
        params=params,
        scenario=scenario,
    )


@contextmanager
def _part_file(job: GeneralizeJob):
    """The job's part file on this machine: its own path if that holds the same text, else a
    copy of the text in a temporary directory (removed afterwards)."""
    path = Path(job.path)
    try:
        same = path.is_file() and path.read_text() == job.text
    except OSError:
        same = False
    if same:
        yield str(path)
        return
    directory = tempfile.mkdtemp(prefix="drake_kitting_part_")
    try:
        copy = Path(directory) / path.name
        copy.write_text(job.text)
        yield str(copy)
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def _run_job(job: GeneralizeJob) -> TrialRecord:
    with _part_file(job) as path:
        spec = job_spec(path, job.seed, job.index, job.errors, job.params, job.scenario)
        try:
            record, _ = run_trial(spec, trial_index=job.index)
        except Exception as e:  # a generated part the pipeline cannot kit: a failed trial
            message = " ".join(str(e).split()) or "no message"
            return TrialRecord(
                part=job.name,
                grasp_method=job.method,
                trial=job.index,
                seed=spec.seed,
                success=False,
                failure_reason=f"{type(e).__name__} raised ({message})",
                cycle_time_s=None,
                place_error_mm=None,
                place_angle_error_deg=None,
                phases=[],
            )
    return record


def run_generalize(
    methods,
    n: int,
    seed: int,
    directory,
    errors: str = "experiment2",
    workers: int = 1,
    progress=None,
    scheduler=None,
    on_record=None,
    skip=(),
    params=None,
    scenario=None,
) -> list[TrialRecord]:
    """Generate ``n`` parts of each of ``methods`` into ``directory`` and kit each once; the
    records in job order (less those of the job keys in ``skip``). Executors, ``progress`` and
    ``on_record`` as :func:`montecarlo.run_jobs`; ``params`` a phase-parameter overlay for
    every trial, or None; ``scenario`` the world (a ``Scenario``), or None (the default)."""
    if errors not in ERRORS:
        raise ValueError(f"errors must be one of {ERRORS}, got {errors!r}")
    jobs = [
        GeneralizeJob(j.method, j.seed, j.index, j.path, j.text, errors, params, scenario)
        for j in generate_parts(methods, n, seed, directory)
    ]
    return run_jobs(
        _run_job,
        jobs,
        generalize_keys(methods, n, seed),
        workers=workers,
        progress=progress,
        scheduler=scheduler,
        on_record=on_record,
        skip=skip,
    )


def plot_generalize(records, path: str) -> None:
    """PNG, a row per grasp method: cycle-time and placement-error histograms, and error against
    cycle time (green kitted, red failed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = list(dict.fromkeys(r.grasp_method for r in records))
    fig, axes = plt.subplots(len(methods), 3, figsize=(12, 2.8 * len(methods)), squeeze=False)
    for row, method in zip(axes, methods, strict=True):
        rs = [r for r in records if r.grasp_method == method]
        ok = sum(r.success for r in rs)
        row[0].hist([r.cycle_time_s for r in rs if r.cycle_time_s is not None], bins=20)
        row[0].set_xlabel("cycle time [s]")
        row[0].set_title(f"{method}: {ok}/{len(rs)} kitted", fontsize=9)
        row[1].hist(
            [min(r.place_error_mm, 10.0) for r in rs if r.place_error_mm is not None], bins=20
        )
        row[1].set_xlabel("placement error [mm] (clipped at 10)")
        shown = False
        for success, colour in ((True, "tab:green"), (False, "tab:red")):
            pts = [
                (r.cycle_time_s, min(r.place_error_mm, 10.0))
                for r in rs
                if r.success == success
                and r.cycle_time_s is not None
                and r.place_error_mm is not None
            ]
            if pts:
                xs, ys = zip(*pts, strict=True)
                row[2].scatter(xs, ys, s=14, c=colour, label="kitted" if success else "failed")
                shown = True
        row[2].set_xlabel("cycle time [s]")
        row[2].set_ylabel("error [mm]")
        if shown:
            row[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
