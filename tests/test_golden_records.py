"""Behaviour preserved (issue 15): a few trials' JSON records, as before the redesign.

One trial per grasp method at the Experiment-2 errors, and one faulted trial, each compared
field by field with ``tests/data/golden_records.json``. It was written by main before the redesign
(78257c5), and rewritten only where a commit changed the results on purpose (its message says
how), or on a new host (the code unchanged). A change that moves any result on purpose rewrites
the file, and says so in its commit: ``python tests/test_golden_records.py --write``.

The simulation is deterministic for one build of Drake and NumPy *on one CPU*: on the host that
wrote the file (its ``host`` fingerprint) every field must be equal, bit for bit. On another CPU,
NumPy's and Eigen's SIMD kernels round differently (NumPy picks them at run time), and a contact
slide amplifies the last bits: measured between two hosts, the same code gave the 10 cm case
0.223 → 0.317 mm and 3.092 → 3.087 s, the peg 0.55588 → 0.55583 mm, the others ≤ 1e-9 mm. There
the outcome, the failure and the phase sequence must still be equal, and the numbers within
issue 14's "same answers" bounds (:data:`TOLERANCE`).
"""

import json
import platform
import sys
from pathlib import Path

import numpy as np
import pytest
from shared_runs import experiment_2_group, experiment_2_trial

from drake_kitting.config.faults import parse_fault_option
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.trial import TrialSpec, run_trial

GOLDEN = Path(__file__).parent / "data" / "golden_records.json"
#: Off the writing host: |Δ| allowed per numeric field (issue 14's fidelity bounds: 0.15 mm of
#: placement error, 0.1 s of cycle; a phase boundary may move by as much as the cycle).
TOLERANCE = {
    "place_error_mm": 0.15,
    "place_angle_error_deg": 0.05,
    "cycle_time_s": 0.1,
    "failure_time_s": 0.1,
    "t_start": 0.1,
    "t_end": 0.1,
}


def host_fingerprint() -> str:
    """The CPU and builds the records are bit-exact for."""
    import pydrake
    from numpy._core._multiarray_umath import __cpu_features__

    model = ""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    features = ",".join(k for k, v in sorted(__cpu_features__.items()) if v)
    drake = getattr(pydrake, "__version__", "?")
    return f"{platform.machine()} {model} | numpy {np.__version__} drake {drake} | {features}"


#: The Experiment-2 trials, one part per grasp method (``tests/test_kitting.py`` checks the same
#: trials' outcomes, ``shared_runs``).
EXPERIMENT_2 = {
    "large_suction": "resin_case_10cm",
    "small_suction": "resin_part_1cm",
    "pinch_2": "plastic_peg",
    "pinch_3": "pcb",
}


def _specs() -> dict:
    def exp2(part):
        return TrialSpec(part=part, pick_error=list(PICK_ERROR_2), place_error=list(PLACE_ERROR_2))

    return {
        **{key: exp2(part) for key, part in EXPERIMENT_2.items()},
        "faulted": TrialSpec(
            part="resin_case_10cm",
            faults=[parse_fault_option("vacuum_loss:on_phase=lift_large_cup")],
        ),
    }


def differences(golden, got, exact: bool, path: str = "") -> list[str]:
    """Where ``got`` differs from ``golden`` (nested dicts and lists): every leaf equal when
    ``exact``, else numbers named in :data:`TOLERANCE` within it and all else equal."""
    if isinstance(golden, dict) and isinstance(got, dict):
        if set(golden) != set(got):
            return [f"{path}: fields {sorted(set(golden) ^ set(got))} added or removed"]
        return [d for k in golden for d in differences(golden[k], got[k], exact, f"{path}.{k}")]
    if isinstance(golden, list) and isinstance(got, list):
        if len(golden) != len(got):
            return [f"{path}: {len(golden)} items became {len(got)}"]
        pairs = enumerate(zip(golden, got, strict=True))
        return [d for i, (a, b) in pairs for d in differences(a, b, exact, f"{path}[{i}]")]
    name = path.rsplit(".", 1)[-1]
    numeric = isinstance(golden, float | int) and isinstance(got, float | int)
    if not exact and name in TOLERANCE and numeric and not isinstance(golden, bool):
        ok = abs(got - golden) <= TOLERANCE[name]
    else:
        ok = got == golden
    return [] if ok else [f"{path}: {golden!r} became {got!r}"]


def test_differences_detects_changes():
    """The comparison itself: exact catches the last bit; off-host allows only the bounds."""
    a = {"success": True, "cycle_time_s": 3.0, "phases": [{"name": "p", "t_end": 1.0}]}
    assert differences(a, a, exact=True) == []
    b = {"success": True, "cycle_time_s": 3.0 + 1e-12, "phases": [{"name": "p", "t_end": 1.05}]}
    assert len(differences(a, b, exact=True)) == 2
    assert differences(a, b, exact=False) == []
    c = {"success": True, "cycle_time_s": 3.2, "phases": [{"name": "q", "t_end": 1.0}]}
    assert len(differences(a, c, exact=False)) == 2
    assert differences(a, {**a, "success": False}, exact=False)


def _params():
    def marks(key):
        return experiment_2_group(EXPERIMENT_2[key]) if key in EXPERIMENT_2 else ()

    return [pytest.param(key, marks=marks(key)) for key in _specs()]


@pytest.mark.slow
@pytest.mark.parametrize("key", _params())
def test_record_unchanged(key):
    data = json.loads(GOLDEN.read_text())
    exact = data["host"] == host_fingerprint()
    if key in EXPERIMENT_2:
        record, _ = experiment_2_trial(EXPERIMENT_2[key])
    else:
        record, _ = run_trial(_specs()[key])
    got = json.loads(json.dumps(record.as_json()))  # as the file holds it (tuples → lists)
    diffs = differences(data["records"][key], got, exact)
    where = "exact, same host" if exact else "other host"
    assert not diffs, f"{key} ({where}): " + "; ".join(diffs)


if __name__ == "__main__" and "--write" in sys.argv:
    out = {k: run_trial(s)[0].as_json() for k, s in _specs().items()}
    payload = {"host": host_fingerprint(), "records": out}
    GOLDEN.write_text(json.dumps(payload, indent=1) + "\n")
    print(f"wrote {GOLDEN}")
