"""The fidelity check (issue 14): the same draws on two physics, compared draw by draw.

The reduced real check runs one Monte Carlo draw of one part on the reference physics twice
(as "reference" and as "fast"): the report has its structure and every difference is zero.
The verdict's arithmetic is checked on records built by hand (no physics involved there).
"""

from __future__ import annotations

import dataclasses

import pytest

from drake_kitting.bench.fidelity import (
    MAX_CYCLE_DIFF_S,
    MAX_ERROR_DIFF_MM,
    PHYSICS_FIELDS,
    compare,
    other_differences,
    parse_physics,
    reference_records,
    run_fidelity,
    with_physics,
)
from drake_kitting.cli import main
from drake_kitting.config.scenario import load_scenario
from drake_kitting.errors import InputError
from drake_kitting.paths import SCENARIOS_DIR


def test_reference_profile_is_the_default_world_with_only_its_physics_chosen():
    reference = load_scenario(SCENARIOS_DIR / "reference.yaml")
    default = load_scenario()
    assert other_differences(reference, default) == []
    # Today's physics, everything as before issue 14.
    assert reference.time_step == 0.001
    assert reference.discrete_contact_approximation == "sap"
    assert reference.sampled_output_ports is True
    for name in PHYSICS_FIELDS:
        if hasattr(reference, name) and name not in ("time_step", "sampled_output_ports"):
            assert getattr(reference, name) == getattr(type(reference)(), name), name


def test_physics_overrides_are_checked_and_touch_only_physics():
    s = with_physics(load_scenario(), parse_physics(["time_step=0.002"]))
    assert s.time_step == 0.002 and other_differences(load_scenario(), s) == []
    with pytest.raises(InputError, match="FIELD=VALUE"):
        parse_physics(["camera.width=10"])
    with pytest.raises(InputError, match="FIELD=VALUE"):
        parse_physics(["time_step"])
    with pytest.raises(InputError):
        with_physics(load_scenario(), {"time_step": -1.0})


@dataclasses.dataclass
class _R:
    part: str
    trial: int
    seed: int
    success: bool
    place_error_mm: float | None
    cycle_time_s: float | None
    failure_reason: str | None = None


def test_verdict_follows_the_issues_criteria():
    ref = [_R("p", k, k, True, 0.5, 3.0) for k in range(20)]
    # Within the criteria: one draw 0.14 mm and 0.09 s off, the rest equal.
    ok = [
        _R("p", k, k, True, 0.5 + (0.14 if k == 3 else 0.0), 3.0 + (0.09 if k == 3 else 0.0))
        for k in range(20)
    ]
    r = compare(ref, ok)
    assert r["passed"]
    s = r["parts"]["p"]["summary"]
    assert s["d_error_mm_max"] == pytest.approx(0.14) and s["d_error_mm_max_trial"] == 3
    assert s["d_cycle_s_max"] == pytest.approx(0.09) and s["d_cycle_s_max_trial"] == 3
    # Two draws far off put the p95 beyond the limits; one other outcome fails alone.
    far = [
        _R("p", k, k, True, 0.5 + (1.0 if k < 2 else 0.0), 3.0 + (1.0 if k < 2 else 0.0))
        for k in range(20)
    ]
    r = compare(ref, far)
    assert not r["passed"]
    assert r["parts"]["p"]["summary"]["d_error_mm_p95"] > MAX_ERROR_DIFF_MM
    assert r["parts"]["p"]["summary"]["d_cycle_s_p95"] > MAX_CYCLE_DIFF_S
    flip = [_R("p", k, k, k != 7, 0.5, 3.0) for k in range(20)]
    r = compare(ref, flip)
    assert not r["passed"] and r["parts"]["p"]["checks"] == {
        "same_outcome": False,
        "error_p95": True,
        "cycle_p95": True,
    }
    # A cycle that never ended on one physics counts as missing, not as a difference.
    missing = [_R("p", k, k, True, 0.5, None if k == 0 else 3.0) for k in range(20)]
    assert compare(ref, missing)["parts"]["p"]["summary"]["cycle_missing"] == 1
    with pytest.raises(ValueError, match="different draws"):
        compare(ref, ref[::-1])


@pytest.mark.slow
def test_one_draw_on_identical_physics_differs_by_nothing(tmp_path, capsys):
    """Real simulation: draw 0 of seed 1000 of the 10 cm case, on the reference physics as
    both sides; then the same through the CLI, reusing that reference side."""
    reference = SCENARIOS_DIR / "reference.yaml"
    report = run_fidelity(
        ["resin_case_10cm"], trials=1, seed=1000, workers=1, reference=reference, fast=reference
    )
    assert report["passed"] and report["other_differences"] == []
    assert report["reference_physics"] == report["fast_physics"]
    p = report["parts"]["resin_case_10cm"]
    (d,) = p["draws"]
    assert d["trial"] == 0 and d["same_outcome"]
    assert d["d_error_mm"] == 0.0 and d["d_cycle_s"] == 0.0
    assert d["place_error_mm"][0] is not None and d["cycle_time_s"][0] > 0.0
    assert p["summary"]["d_error_mm_p95"] == 0.0 and p["summary"]["d_cycle_s_p95"] == 0.0
    assert all(p["checks"].values())
    for key in ("reference_trial_wall_s", "fast_trial_wall_s", "fast_speedup"):
        assert report[key] > 0.0

    # The same comparison from the command line, its reference side taken from the report.
    import json

    saved = tmp_path / "ref.json"
    saved.write_text(json.dumps(report))
    assert [r.success for r in reference_records(report, report)] == [d["success"][0]]
    out = tmp_path / "fidelity.json"
    code = main(
        [
            "bench",
            "--fidelity",
            "--trials",
            "1",
            "--parts",
            "resin_case_10cm",
            "--workers",
            "1",
            "--fast",
            str(reference),
            "--reuse-reference",
            str(saved),
            "--json",
            str(out),
            "--no-progress",
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0 and "verdict: PASS" in printed and "resin_case_10cm" in printed
    again = json.loads(out.read_text())
    assert again["reference_reused"] and again["parts"]["resin_case_10cm"]["draws"] == p["draws"]


def test_fidelity_command_line_is_checked_before_anything_runs(capsys):
    assert main(["bench", "--fidelity", "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err
    assert main(["bench", "--fidelity", "--parts", "no_such_part"]) == 2
    assert "--parts" in capsys.readouterr().err
    assert main(["bench", "--fidelity", "--set", "seed=3"]) == 2
    assert "--set" in capsys.readouterr().err
    assert main(["bench", "--fidelity", "--fast", "/no/such.yaml"]) == 2
    assert "--fast" in capsys.readouterr().err
