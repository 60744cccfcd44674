"""Monte Carlo (issue 5): draws within bounds, same seeds → same records anywhere and always."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from drake_kitting.kitting.montecarlo import POSE_ERROR_BOUNDS, SCALE_ERROR, draw, run_montecarlo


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
    from drake_kitting.station.camera import camera_info

    nominal = camera_info(load_scenario().camera)
    d, spec = draw(5, 2), trial_spec("resin_part_1cm", 5, 2)
    true = camera_info(spec.scenario.camera)
    assert true.focal_y() == pytest.approx(nominal.focal_y() * d.camera_scale, rel=1e-12)
    assert (true.width(), true.height()) == (nominal.width(), nominal.height())


def test_same_seeds_give_identical_records_serially_and_in_a_process_pool():
    serial = run_montecarlo(["resin_case_10cm"], trials=2, seed=11, workers=1)
    pooled = run_montecarlo(["resin_case_10cm"], trials=2, seed=11, workers=2)
    assert [r.as_json() for r in serial] == [r.as_json() for r in pooled]
    assert serial[0].as_json() != serial[1].as_json()


def test_the_same_seed_gives_bit_identical_records_in_two_runs(tmp_path):
    """One Monte Carlo trial (random pose errors and sensor scales) run twice, in two fresh
    processes with different hash seeds; the JSON records must be equal byte for byte.

    ``TrialRecord.wall_time_s`` is the record's only wall-clock field and ``as_json`` (so the
    JSON file) already leaves it out: nothing else is excluded.
    """
    outs = [tmp_path / f"run{k}.json" for k in range(2)]
    argv = ["montecarlo", "--part", "resin_case_10cm", "--trials", "1", "--seed", "5"]
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "drake_kitting", *argv, "--no-progress", "--json", str(out)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONHASHSEED": str(k)},
        )
        for k, out in enumerate(outs)
    ]
    for proc in procs:
        _, err = proc.communicate(timeout=600)
        assert proc.returncode in (0, 1), err
    first, second = (out.read_text() for out in outs)
    assert first == second
    assert "wall_time_s" not in first
