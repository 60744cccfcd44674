"""Monte Carlo (issue 5): draws within bounds, same seeds → same records anywhere and always.

Issue 13 ("nothing finished is lost"): each record streams to the JSON Lines file beside
``--json`` as its trial ends; a killed run keeps every finished trial and ``--resume`` runs only
the missing ones, giving the uninterrupted run's records.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import shared_runs
from shared_runs import GROUP_MC_CASE, montecarlo_case_run

from drake_kitting import paths
from drake_kitting.cli import main
from drake_kitting.kitting import montecarlo
from drake_kitting.kitting.montecarlo import POSE_ERROR_BOUNDS, SCALE_ERROR, draw, run_montecarlo
from drake_kitting.kitting.records import RecordStream, stream_path
from drake_kitting.kitting.trial import TrialRecord


def test_draws_are_within_bounds_and_depend_only_on_seed_and_index():
    draws = [draw(7, k) for k in range(200)]
    pick = np.array([d.pick_error for d in draws])
    scales = np.array([d.push_scale + d.tilt_scale for d in draws])
    assert np.all(np.abs(pick) <= POSE_ERROR_BOUNDS)
    assert np.all(np.abs(scales - 1.0) <= SCALE_ERROR)
    # They fill the box (not all near zero) and differ between trials.
    assert np.all(np.abs(pick).max(axis=0) > 0.8 * POSE_ERROR_BOUNDS)
    assert draw(7, 3) == draws[3] and draw(7, 3) != draw(8, 3)
    cams = np.array([d.camera_scale for d in draws])
    assert np.all(np.abs(cams - 1.0) <= SCALE_ERROR) and np.ptp(cams) > SCALE_ERROR


def test_camera_scale_error_changes_the_true_cameras_focal_length_only():
    """The trial's true camera has focal (1 + e) x nominal; the controller's K_cam is untouched."""
    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.kitting.montecarlo import trial_spec
    from drake_kitting.kitting.trial import TrialSpec, resolve
    from drake_kitting.station.camera import camera_info

    nominal = camera_info(load_scenario().camera)
    d, spec = draw(5, 2), trial_spec("resin_part_1cm", 5, 2)
    assert abs(d.camera_scale - 1.0) > 0.05  # a draw that moves the focal length visibly
    true = camera_info(spec.scenario.camera)
    assert true.focal_y() == pytest.approx(nominal.focal_y() * d.camera_scale, rel=1e-12)
    assert true.focal_x() == true.focal_y()
    assert (true.width(), true.height()) == (nominal.width(), nominal.height())
    # The scenario keeps the nominal camera, with the error beside it.
    assert spec.scenario.camera.fov_y_deg == load_scenario().camera.fov_y_deg
    assert spec.scenario.camera.focal_scale == d.camera_scale
    assert spec.scenario.camera.nominal_focal_px() == nominal.focal_y()
    # Bit for bit the camera Monte Carlo drew before focal_scale (its fov_y_deg scaled).
    half = math.radians(load_scenario().camera.fov_y_deg) / 2.0
    fov = math.degrees(2.0 * math.atan(math.tan(half) / d.camera_scale))
    before = camera_info(dataclasses.replace(load_scenario().camera, fov_y_deg=fov))
    assert (true.fov_y(), true.focal_y()) == (before.fov_y(), before.focal_y())
    # The phases' K_cam, derived from the views' stand-offs, are the nominal camera's.
    drawn = dict(resolve(spec).task.phases)
    plain = dict(resolve(TrialSpec(part="resin_part_1cm")).task.phases)
    for name, d_view in (("align_to_part", 0.07), ("align_to_guide_mark", 0.08)):
        assert drawn[name].K_cam == plain[name].K_cam
        assert drawn[name].K_cam[0][0] == d_view / nominal.focal_x()


@pytest.mark.slow
@GROUP_MC_CASE
def test_the_same_seed_gives_bit_identical_records_in_another_process(tmp_path):
    """Trial 0 of the seed-11 Monte Carlo (random pose errors and sensor scales) run again in
    a fresh process with another hash seed; its record must equal this process's, every float
    bit for bit (JSON keeps a float's every bit). Serial against a process pool: the resume in
    :func:`test_a_killed_run_keeps_its_finished_trials_and_resume_runs_only_the_rest`.

    ``TrialRecord.wall_time_s`` is the record's only wall-clock field and ``as_json`` (so the
    JSON file) already leaves it out: nothing else is excluded.
    """
    out = tmp_path / "again.json"
    argv = ["montecarlo", "--part", "resin_case_10cm", "--trials", "1", "--seed", "11"]
    hash_seed = "2" if os.environ.get("PYTHONHASHSEED") == "1" else "1"
    proc = subprocess.run(
        [sys.executable, "-m", "drake_kitting", *argv, "--no-progress", "--json", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONHASHSEED": hash_seed},
        timeout=600,
    )
    assert proc.returncode in (0, 1), proc.stderr
    here = json.loads(montecarlo_case_run().read_text())
    assert json.loads(out.read_text()) == here[:1]
    assert here[0] != here[1]
    assert "wall_time_s" not in out.read_text()


# --- streaming and resuming (issue 13) -----------------------------------------------------------

MC = [*shared_runs.MC_CASE, "--no-progress"]
HEADER = {
    "command": "montecarlo",
    "parts": ["resin_case_10cm"],
    "trials": 3,
    "seed": 11,
    "scenario": None,
}


def test_the_stream_file_sits_beside_the_json_file(tmp_path):
    assert stream_path(tmp_path / "mc.json") == tmp_path / "mc.jsonl"
    assert str(stream_path("out/mc")) == "out/mc.jsonl"
    assert str(stream_path("out/mc.txt")) == "out/mc.txt.jsonl"


@pytest.mark.slow
@GROUP_MC_CASE
def test_a_killed_run_keeps_its_finished_trials_and_resume_runs_only_the_rest(tmp_path, capsys):
    """3 trials uninterrupted (streamed, run serially); the same run killed after its first
    trial (a KeyboardInterrupt from ``on_record``) and its last line cut short; ``--resume`` in
    a pool of 2 runs the 2 missing trials and gives the same final JSON, byte for byte (no wall
    time): a process pool gives the serial run's records."""
    full = montecarlo_case_run()
    lines = stream_path(full).read_text().splitlines()
    assert json.loads(lines[0]) == {"run": HEADER}
    streamed = {
        json.dumps(json.loads(line)["job"]): json.loads(line)["record"] for line in lines[1:]
    }
    final = json.loads(full.read_text())
    assert len(streamed) == len(final) == 3
    for k, record in enumerate(final):
        job = {"part": "resin_case_10cm", "seed": 11, "trial": k}
        kept = dict(streamed[json.dumps(job)])
        assert kept.pop("wall_time_s") > 0.0
        assert kept == record

    killed = tmp_path / "killed.jsonl"
    ran = []

    def on_record(key, record):
        stream.write(key, record)
        ran.append(key)
        raise KeyboardInterrupt

    with RecordStream(killed, HEADER) as stream, pytest.raises(KeyboardInterrupt):
        run_montecarlo(["resin_case_10cm"], 3, seed=11, on_record=on_record)
    assert ran == [("resin_case_10cm", 11, 0)]
    kept = killed.read_text().splitlines()
    assert len(kept) == 2 and json.loads(kept[1])["record"]["trial"] == 0
    with open(killed, "a") as f:
        f.write(lines[2][:60])  # the kill also cut a line short

    capsys.readouterr()
    resumed = tmp_path / "resumed.json"
    code = main([*MC, "--workers", "2", "--json", str(resumed), "--resume", str(killed)])
    assert code in (0, 1)
    assert f"resuming {killed}: 1 of 3 trials finished" in capsys.readouterr().out
    assert resumed.read_text() == full.read_text()
    after = killed.read_text().splitlines()
    # The finished trial kept as it was (its wall time too), the 2 others appended: only they ran.
    assert after[:2] == kept and len(after) == 4
    assert sorted(json.loads(line)["job"]["trial"] for line in after[2:]) == [1, 2]
    assert not (tmp_path / "resumed.jsonl").exists()


def _tripwire(*args, **kwargs):
    raise AssertionError("bad --resume must be rejected before anything is simulated")


def _record(trial: int) -> TrialRecord:
    return TrialRecord("resin_case_10cm", "large_suction", trial, 0, True, None, 3.0, 1.0, 0.1, [])


@pytest.mark.parametrize(
    "change, needles",
    [
        (["--seed", "12"], ("seed 11 there, 12 here",)),
        (["--trials", "4"], ("trials 3 there, 4 here",)),
        (["--part", "pcb"], ("parts",)),
        (["--scenario", str(paths.SCENARIOS_DIR / "default.yaml")], ("scenario",)),
    ],
)
def test_resume_rejects_the_file_of_another_run(capsys, monkeypatch, tmp_path, change, needles):
    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    path = tmp_path / "run.jsonl"
    RecordStream(path, HEADER).close()
    before = path.read_text()
    code = main([*MC, *change, "--resume", str(path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("error: <command line>: --resume: ") and "another run" in err[0]
    for needle in needles:
        assert needle in err[0]
    assert path.read_text() == before


def test_resume_rejects_a_missing_or_foreign_or_corrupt_file(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    cases = []
    cases.append((tmp_path / "gone.jsonl", "no such file"))
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    cases.append((empty, "empty"))
    not_ours = tmp_path / "list.jsonl"
    not_ours.write_text("[1, 2]\n")
    cases.append((not_ours, "not a run header"))
    foreign = tmp_path / "foreign.jsonl"
    with RecordStream(foreign, HEADER) as stream:
        stream.write(("resin_case_10cm", 11, 7), _record(7))
    cases.append((foreign, "not one of this run's"))
    corrupt = tmp_path / "corrupt.jsonl"
    with RecordStream(corrupt, HEADER) as stream:
        stream.write(("resin_case_10cm", 11, 0), _record(0))
    corrupt.write_text(corrupt.read_text() + "{garbage\n" + corrupt.read_text().splitlines()[1])
    cases.append((corrupt, "line 3 is not a trial record"))
    for path, words in cases:
        code = main([*MC, "--resume", str(path)])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1, err
        assert "--resume" in err[0] and words in err[0], err[0]


@pytest.mark.slow
def test_a_seed_not_used_for_tuning_kits_every_draw():
    """Held-out draws: seed 1000 of the 10 cm case, in a 2-worker pool. The tasks and parts were
    tuned on draws of seeds 0 and 1; seeds >= 1000 are kept for held-out draws (as
    ``bench/fidelity.py``'s). A success rate, not copied values: all 3 draws kit (3/3 when this
    test was written, errors 0.20-0.34 mm), within the specification (1 mm, 4 s)."""
    records = run_montecarlo(["resin_case_10cm"], trials=3, seed=1000, workers=2)
    assert [r.trial for r in records] == [0, 1, 2]
    failed = [(r.trial, r.failure_reason) for r in records if not r.success]
    assert failed == [], failed
    assert all(r.place_error_mm <= 1.0 and r.cycle_time_s <= 4.0 for r in records)
