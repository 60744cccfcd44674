"""Behaviour preserved (issue 15): a few trials' JSON records, bit for bit as before the redesign.

One trial per grasp method at the Experiment-2 errors, and one faulted trial, each compared
field by field with ``tests/data/golden_records.json``. It was written by main before the redesign
(78257c5), and rewritten only where a commit changed the results on purpose (its message says
how). The simulation is deterministic for one build of Drake and NumPy, so equality is
exact; a change that moves any result on purpose rewrites the file, and says so in its commit:
``python tests/test_golden_records.py --write``.
"""

import json
import sys
from pathlib import Path

import pytest

from drake_kitting.config.faults import parse_fault_option
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.trial import TrialSpec, run_trial

GOLDEN = Path(__file__).parent / "data" / "golden_records.json"


def _specs() -> dict:
    def exp2(part):
        return TrialSpec(part=part, pick_error=list(PICK_ERROR_2), place_error=list(PLACE_ERROR_2))

    return {
        "large_suction": exp2("resin_case_10cm"),
        "small_suction": exp2("resin_part_1cm"),
        "pinch_2": exp2("plastic_peg"),
        "pinch_3": exp2("pcb"),
        "faulted": TrialSpec(
            part="resin_case_10cm",
            faults=[parse_fault_option("vacuum_loss:on_phase=lift_large_cup")],
        ),
    }


@pytest.mark.slow
@pytest.mark.parametrize("key", list(_specs()))
def test_record_unchanged(key):
    golden = json.loads(GOLDEN.read_text())[key]
    record, _ = run_trial(_specs()[key])
    got = json.loads(json.dumps(record.as_json()))  # as the file holds it (tuples → lists)
    for name in golden:
        assert got[name] == golden[name], f"{key}: {name} changed"
    assert set(got) == set(golden)


if __name__ == "__main__" and "--write" in sys.argv:
    out = {k: run_trial(s)[0].as_json() for k, s in _specs().items()}
    GOLDEN.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {GOLDEN}")
