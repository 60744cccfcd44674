"""Simulations that several tests check, run once per test process (issue 14: the suite's time).

Tests that read one of these runs carry its ``xdist_group`` mark (``GROUP_*``), and the README's
test command distributes by group (``--dist loadgroup``), so each run is simulated once in the
whole suite instead of once per test. Run alone or without xdist, each test still simulates
what it reads.
"""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

import pytest

from drake_kitting.cli import main
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.trial import TrialSpec, run_trial

#: The 10 cm case's Monte Carlo, seed 11: the serial run every Monte Carlo identity test
#: compares with (the kill and resume, the Dask cluster, a fresh process).
MC_CASE = ["montecarlo", "--part", "resin_case_10cm", "--trials", "3", "--seed", "11"]
GROUP_MC_CASE = pytest.mark.xdist_group("montecarlo_case_seed_11")


def experiment_2_group(part: str):
    """The xdist group of the tests that read :func:`experiment_2_trial` ``(part)``."""
    return pytest.mark.xdist_group(f"experiment_2_{part}")


@functools.cache
def experiment_2_trial(part: str):
    """``(record, trial)`` of one trial of ``part`` at the Experiment-2 errors."""
    spec = TrialSpec(part=part, pick_error=list(PICK_ERROR_2), place_error=list(PLACE_ERROR_2))
    return run_trial(spec)


@functools.cache
def montecarlo_case_run() -> Path:
    """The JSON file of ``drake-kitting montecarlo`` :data:`MC_CASE` run serially, with its
    stream file (``.jsonl``) beside it; the exit code is checked."""
    out = Path(tempfile.mkdtemp(prefix="mc_case_")) / "full.json"
    assert main([*MC_CASE, "--no-progress", "--json", str(out)]) in (0, 1)
    return out
