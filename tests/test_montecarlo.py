"""Monte Carlo (issue 5, local pool): draws within bounds, same seeds → same records anywhere."""

from __future__ import annotations

import numpy as np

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


def test_same_seeds_give_identical_records_serially_and_in_a_process_pool():
    serial = run_montecarlo(["resin_case_10cm"], trials=2, seed=11, workers=1)
    pooled = run_montecarlo(["resin_case_10cm"], trials=2, seed=11, workers=2)
    assert [r.as_json() for r in serial] == [r.as_json() for r in pooled]
    assert serial[0].as_json() != serial[1].as_json()
