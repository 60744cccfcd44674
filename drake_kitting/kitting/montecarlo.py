"""Monte Carlo over given-pose errors and sensor calibration (issue 5): local or on Dask.

Each trial draws, from its own seed (``numpy.random.SeedSequence([seed, k])``):

* given-pose errors, uniform within ±10 mm (x, y), ±3 mm (z) and ±1.5° (roll, pitch, yaw), for
  the pick and the place independently;
* pad-sensor scale errors, uniform within ±30 % per cup for push-in and for tilt (the paper's
  claim that the sensors need no precise calibration, Abe et al. §2.2); sensor noise stays on;
* a camera scale error, uniform within ±30 %: the true palm camera's focal length is the
  nominal one times (1 + e) (the camera's ``focal_scale``: its true field of view changes
  accordingly), while the phases' K_cam (eq. 5's pixel → metre factors, derived from the
  nominal ``fov_y_deg``) stay those of the nominal camera. The controller's
  pixel-to-metre belief is off by that much; the visual feedback drives Δcam to zero anyway.

The same seed gives the same trial whatever the executor: a trial's draw depends only on its
``(seed, k)``, and the simulation is deterministic. Executors: in this process (``workers=1``), a
local process pool (``workers`` > 1), or a Dask distributed cluster (``scheduler=ADDRESS``: every
worker needs this package installed and, for part or scenario *files*, the same paths). The
records come back in job order whichever runs them.

Nothing finished is lost (issue 13): :func:`run_jobs` hands each record to ``on_record`` as its
trial ends (the CLI streams it to a JSON Lines file, ``records.py``), and ``skip`` leaves out
the jobs a resumed run already has. ``generalize.py`` runs its jobs through the same executors.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import re
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from drake_kitting.config.scenario import Scenario, load_scenario
from drake_kitting.errors import InputError
from drake_kitting.kitting.records import job_key
from drake_kitting.kitting.trial import TrialRecord, TrialSpec, run_trial

POSE_ERROR_BOUNDS = np.array([10.0, 10.0, 3.0, 1.5, 1.5, 1.5])  # mm, deg
SCALE_ERROR = 0.30
#: How long to try to reach a Dask scheduler before giving up [s].
CONNECT_TIMEOUT_S = 10.0
#: ``[tcp://|tls://]host:port``; host a name, an IPv4 address or a bracketed IPv6 address.
_ADDRESS_RE = re.compile(
    r"^(?:(tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*))"
    r":(\d{1,5})$"
)


@dataclass
class Draw:
    pick_error: list[float]
    place_error: list[float]
    push_scale: list[float]
    tilt_scale: list[float]
    #: True focal length / nominal (drawn last: the earlier draws are those of before).
    camera_scale: float = 1.0


def draw(seed: int, k: int) -> Draw:
    """The random draw of trial ``k`` of a run seeded ``seed``."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, k]))
    b = POSE_ERROR_BOUNDS
    return Draw(
        pick_error=list(rng.uniform(-b, b)),
        place_error=list(rng.uniform(-b, b)),
        push_scale=list(1.0 + rng.uniform(-SCALE_ERROR, SCALE_ERROR, 6)),
        tilt_scale=list(1.0 + rng.uniform(-SCALE_ERROR, SCALE_ERROR, 6)),
        camera_scale=float(1.0 + rng.uniform(-SCALE_ERROR, SCALE_ERROR)),
    )


def scaled_camera(camera, scale: float):
    """``camera`` with its true focal length times ``scale`` (its ``focal_scale``; the true
    field of view is then 2 atan(tan(fov_y / 2) / scale), ``CameraConfig.true_fov_y_deg``),
    while its nominal ``fov_y_deg``, which the phases' K_cam derive from, stays."""
    return dataclasses.replace(camera, focal_scale=camera.focal_scale * scale)


def trial_spec(
    part: str, seed: int, k: int, scenario: Scenario | None = None, params=None
) -> TrialSpec:
    """Trial ``k``: ``scenario`` (default ``scenarios/default.yaml``) with the draw's sensor
    scales, and the draw's pose errors; ``params``: a phase-parameter overlay
    (``config/params.py``) or None."""
    d = draw(seed, k)
    s = scenario if scenario is not None else load_scenario()
    pad = dataclasses.replace(s.pad_sensor, push_scale=d.push_scale, tilt_scale=d.tilt_scale)
    return TrialSpec(
        part=part,
        seed=seed * 100003 + k,
        pick_error=d.pick_error,
        place_error=d.place_error,
        scenario=s.replace(pad_sensor=pad, camera=scaled_camera(s.camera, d.camera_scale)),
        params=params,
    )


def _run_one(job) -> TrialRecord:
    part, seed, k, scenario, params = job
    record, _ = run_trial(trial_spec(part, seed, k, scenario, params), trial_index=k)
    return record


def check_scheduler_address(address: str, option: str = "--scheduler") -> str:
    """``address`` if it is a well-formed ``[tcp://|tls://]host:port``, else an InputError.

    Only the form is checked (no connection); :func:`connect_scheduler` connects.
    """
    m = _ADDRESS_RE.match(address.strip()) if isinstance(address, str) else None
    if m is None or not 1 <= int(m.group(3)) <= 65535:
        raise InputError(
            "<command line>",
            option,
            f"expected a Dask scheduler address [tcp://|tls://]HOST:PORT (port 1..65535), "
            f"got {address!r}",
        )
    return address.strip() if m.group(1) else f"tcp://{address.strip()}"


def _probe(address: str) -> dict:
    """Ask ``address`` who it is (one ``identity`` message), bounded by CONNECT_TIMEOUT_S."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect

    async def probe():
        comm = await connect(address, timeout=CONNECT_TIMEOUT_S)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await asyncio.wait_for(comm.read(), CONNECT_TIMEOUT_S)
        finally:
            comm.abort()

    # In a thread of its own: the caller may already run an event loop (a notebook).
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, probe()).result()


def connect_scheduler(address: str, option: str = "--scheduler"):
    """A ``distributed.Client`` of the scheduler at ``address``; an InputError naming
    ``option`` if the address is malformed or no Dask scheduler answers there in time."""
    from distributed import Client

    address = check_scheduler_address(address, option)
    try:
        identity = _probe(address)
    except Exception as e:  # refused, timed out, or something that does not speak Dask
        raise InputError(
            "<command line>",
            option,
            f"no Dask scheduler answered at {address} within {CONNECT_TIMEOUT_S:g} s "
            f"({type(e).__name__}: {e})",
        ) from None
    if not isinstance(identity, dict) or identity.get("type") != "Scheduler":
        raise InputError("<command line>", option, f"{address} is not a Dask scheduler")
    return Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)


def _run_on_dask(fn, todo, scheduler, finished) -> None:
    from distributed import as_completed

    own = isinstance(scheduler, str)
    client = connect_scheduler(scheduler) if own else scheduler
    try:
        futures = client.map(fn, [job for _, job in todo], pure=False)
        index = {f.key: i for f, (i, _) in zip(futures, todo, strict=True)}
        try:
            for future, record in as_completed(futures, loop=client.loop, with_results=True):
                finished(index[future.key], record)
        finally:
            client.cancel(futures)
    finally:
        if own:
            client.close()


def run_jobs(
    fn,
    jobs,
    keys,
    workers: int = 1,
    progress=None,
    scheduler=None,
    on_record=None,
    skip=(),
) -> list:
    """``fn(job)`` (a module-level function returning a TrialRecord) for every job whose key
    (``keys[i]`` of ``jobs[i]``) is not in ``skip``; the records in job order.

    The executor: this process (``workers`` <= 1), a local forkserver process pool (``workers``
    > 1), or a Dask cluster (``scheduler``: an address or a ``distributed.Client``, which is
    left open). ``on_record(key, record)`` and ``progress.update(1)`` are called in this process
    as each trial ends, in the order they end (the streaming of ``records.py``). If either
    raises (e.g. a ``KeyboardInterrupt``), the trials not yet started are cancelled and the
    exception propagates; the finished ones were all passed to ``on_record``.
    """
    skip = set(skip)
    todo = [
        (i, job) for i, (job, key) in enumerate(zip(jobs, keys, strict=True)) if key not in skip
    ]
    results: dict[int, TrialRecord] = {}

    def finished(i, record):
        results[i] = record
        if on_record is not None:
            on_record(keys[i], record)
        if progress is not None:
            progress.update(1)

    if not todo:
        pass
    elif scheduler is not None:
        _run_on_dask(fn, todo, scheduler, finished)
    elif workers <= 1:
        for i, job in todo:
            finished(i, fn(job))
    else:
        # forkserver, not Linux's default fork: a fork copies the parent's threads' locks but
        # not the threads (a Dask client's event loop, a renderer's, OpenMP's), and a worker that
        # needs a lock held at the fork waits forever. Measured: the test suite hung in the pool
        # test after the Dask tests (two idle workers blocked on a futex).
        pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("forkserver")
        )
        complete = False
        try:
            futures = {pool.submit(fn, job): i for i, job in todo}
            for future in as_completed(futures):
                finished(futures[future], future.result())
            complete = True
        finally:
            # Interrupted: drop the trials not yet started (the running ones are waited for).
            pool.shutdown(wait=True, cancel_futures=not complete)
    return [results[i] for i, _ in todo]


def montecarlo_keys(parts, trials: int, seed: int) -> list[tuple[str, int, int]]:
    """The job keys of :func:`run_montecarlo`'s jobs, in job order."""
    return [job_key(p, seed, k) for p in parts for k in range(trials)]


def run_montecarlo(
    parts,
    trials: int,
    seed: int = 0,
    workers: int = 1,
    progress=None,
    scheduler=None,
    scenario: Scenario | None = None,
    on_record=None,
    skip=(),
    params=None,
):
    """All trials of all parts, in job order (part by part, ``k`` = 0 .. ``trials`` - 1).

    ``workers`` > 1 runs them in a local process pool; ``scheduler`` (a Dask scheduler address,
    e.g. ``tcp://10.0.0.5:8786``, or a ``distributed.Client``, which is left open) on that Dask
    cluster instead. ``progress``: anything with ``update(n)`` (a ``tqdm`` bar), told of each
    finished trial. ``scenario``: the world of every trial (default ``scenarios/default.yaml``);
    its pad-sensor scales are replaced by the draws.

    ``on_record(key, record)``: called as each trial ends (in the order they end), ``key`` its
    job key ``(part, seed, k)`` (``records.job_key``); ``skip``: job keys not to run (a resumed
    run's finished trials), whose records are then not in the returned list. ``params``: a
    phase-parameter overlay for every trial (``config/params.py``), or None.
    """
    jobs = [(p, seed, k, scenario, params) for p in parts for k in range(trials)]
    return run_jobs(
        _run_one,
        jobs,
        montecarlo_keys(parts, trials, seed),
        workers=workers,
        progress=progress,
        scheduler=scheduler,
        on_record=on_record,
        skip=skip,
    )


def _pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def plot_histograms(records, path: str, by: str = "part") -> None:
    """PNG: histograms of cycle time and placement error per part (``by="grasp_method"``: per
    grasp method)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(dict.fromkeys(getattr(r, by) for r in records))
    fig, axes = plt.subplots(len(groups), 2, figsize=(9, 2.6 * len(groups)), squeeze=False)
    for row, group in zip(axes, groups, strict=True):
        rs = [r for r in records if getattr(r, by) == group]
        row[0].hist([r.cycle_time_s for r in rs if r.cycle_time_s is not None], bins=20)
        row[0].set_xlabel("cycle time [s]")
        row[0].set_title(group, fontsize=9)
        row[1].hist(
            [min(r.place_error_mm, 10.0) for r in rs if r.place_error_mm is not None], bins=20
        )
        row[1].set_xlabel("placement error [mm] (clipped at 10)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def failure_reasons(records) -> dict[str, int]:
    """The failed records' reasons counted, each without its parenthesised detail."""
    reasons: dict[str, int] = {}
    for r in records:
        if not r.success:
            key = (r.failure_reason or "?").split(" (")[0]
            reasons[key] = reasons.get(key, 0) + 1
    return reasons


def summarize(records, by: str = "part") -> str:
    """Per part (``by="grasp_method"``: per grasp method): success rate, cycle time and
    placement error p50 / p95 / max, failure reasons counted."""
    width = max([18, *(len(str(getattr(r, by))) + 2 for r in records)])
    lines = [
        f"{by:<{width}}{'success':>9}  {'cycle p50/p95/max s':>22}  {'error p50/p95/max mm':>23}",
    ]
    for group in dict.fromkeys(getattr(r, by) for r in records):
        rs = [r for r in records if getattr(r, by) == group]
        ok = [r for r in rs if r.success]
        t = [r.cycle_time_s for r in rs if r.cycle_time_s is not None]
        e = [r.place_error_mm for r in rs if r.place_error_mm is not None]
        lines.append(
            f"{group:<{width}}{100.0 * len(ok) / len(rs):>8.1f}%  "
            f"{_pct(t, 50):>6.2f} /{_pct(t, 95):>6.2f} /{max(t, default=float('nan')):>6.2f}  "
            f"{_pct(e, 50):>7.2f} /{_pct(e, 95):>7.2f} /{max(e, default=float('nan')):>7.2f}"
        )
        reasons = failure_reasons(rs)
        if reasons:
            lines.append("    failures: " + ", ".join(f"{k} ×{v}" for k, v in reasons.items()))
    return "\n".join(lines)
