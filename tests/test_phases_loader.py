"""Phase library and task files: typed loading, gain shapes, and one-line errors for bad input."""

import math
import re
import textwrap

import numpy as np
import pytest

from drake_kitting.config.phases import (
    DEFAULT_LIBRARY,
    load_phase_library,
    load_task,
    phase_from_data,
)
from drake_kitting.config.scenario import CameraConfig
from drake_kitting.controller.parameters import PhaseParameters
from drake_kitting.errors import InputError
from drake_kitting.paths import PHASES_DIR


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


GOOD_LIBRARY = """
defaults:
  eps_arm: 0.005
phases:
  descend_to_part:
    reference: pick
    r_d: [0, 0, -0.05, 0, 0, 0]
    K_fh: 0.1
    K_xa: [10, 10, 0, 8, 8, 8]
    eps_hnd: 0.1
  hold:
    eps_arm: 0.02
    K_xa: [[1, 0, 0, 0, 0, 0.5], [0, 2, 0, 0, 0, 0], [0, 0, 3, 0, 0, 0],
           [0, 0, 0, 4, 0, 0], [0, 0, 0, 0, 5, 0], [0, 0, 0, 0, 0, 6]]
    k_ff: -20
"""


def test_library_loads_gains_in_every_accepted_shape_and_merges_defaults(tmp_path):
    lib = load_phase_library(write(tmp_path, "lib.yaml", GOOD_LIBRARY))
    assert list(lib) == ["descend_to_part", "hold"]
    d = lib["descend_to_part"]
    assert d.eps_arm == 0.005  # from defaults
    assert lib["hold"].eps_arm == 0.02  # the phase's own value wins
    assert np.array_equal(np.array(d.K_fh), 0.1 * np.eye(6))  # scalar → k·I
    assert np.array_equal(np.array(d.K_xa), np.diag([10, 10, 0, 8, 8, 8]))  # 6 → diagonal
    full = np.array(lib["hold"].K_xa)
    assert full[0, 5] == 0.5 and full[5, 5] == 6  # 6x6 as given
    assert lib["hold"].k_ff == [-20.0] * 6  # per-joint scalar → 6 copies
    # Precomputed per-phase arrays.
    p = PhaseParameters.from_phase(0, "descend_to_part", d)
    assert p.use_fh and p.use_xa and not p.use_hv and not p.use_hand_integrals
    assert p.K_xa.shape == (6, 6)


def bad_library(tmp_path, phase_body: str):
    text = "phases:\n  descend_to_part:\n" + textwrap.indent(textwrap.dedent(phase_body), "    ")
    return write(tmp_path, "library.yaml", text)


@pytest.mark.parametrize(
    "body, field, words",
    [
        ("reference: pick\nzz_unknown: 1\n", "phases.descend_to_part.zz_unknown", "unknown key"),
        ("r_d: [0, 0, -0.05]\n", "phases.descend_to_part.r_d", "expected shape 6"),
        ("K_fh: [1, 2, 3]\n", "phases.descend_to_part.K_fh", "6x6"),
        ("K_xa: [[1, 2], [3, 4]]\n", "phases.descend_to_part.K_xa", "6x6"),
        ("r_d: [0, 0, .nan, 0, 0, 0]\n", "phases.descend_to_part.r_d[2]", "finite"),
        ("K_fh: .nan\n", "phases.descend_to_part.K_fh", "finite"),
        ("eps_arm: 0\n", "phases.descend_to_part.eps_arm", "> 0"),
        ("eps_hnd: -0.1\n", "phases.descend_to_part.eps_hnd", "> 0"),
        ("timeout: 0.01\nmin_duration: 0.05\n", "phases.descend_to_part.timeout", "min_duration"),
        ("is_hv: 2\n", "phases.descend_to_part.is_hv", "one of"),
        ("reference: elsewhere\n", "phases.descend_to_part.reference", "one of"),
        ("suction: [finger_9_cup_large]\n", "phases.descend_to_part.suction[0]", "unknown cup"),
        ("r_d_frame: target\n", "phases.descend_to_part.r_d_frame", "reference"),
    ],
)
def test_library_rejects_bad_input_in_one_line_naming_file_phase_and_field(
    tmp_path, body, field, words
):
    path = bad_library(tmp_path, body)
    with pytest.raises(InputError) as err:
        load_phase_library(path)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: {field}: "), text
    assert words in text


def test_bad_defaults_are_reported_at_the_defaults(tmp_path):
    path = write(tmp_path, "lib.yaml", "defaults:\n  eps_arm: 0\nphases:\n  a: {}\n")
    with pytest.raises(InputError, match=r"lib.yaml: defaults.eps_arm: must be > 0"):
        load_phase_library(path)


def test_task_rejects_an_unknown_phase_naming_file_index_and_phase(tmp_path):
    lib = write(tmp_path, "library.yaml", GOOD_LIBRARY)
    task = write(
        tmp_path, "task.yaml", f"library: {lib.name}\nphases: [descend_to_part, fly_away, hold]\n"
    )
    with pytest.raises(InputError) as err:
        load_task(task)
    text = str(err.value)
    assert text.startswith(f"{task}: phases[1]: unknown phase 'fly_away'")
    assert "\n" not in text


def test_task_loads_phases_in_order_from_the_named_library(tmp_path):
    lib = write(tmp_path, "library.yaml", GOOD_LIBRARY)
    task = write(
        tmp_path, "t.yaml", f"library: {lib.name}\nphases: [hold, descend_to_part, hold]\n"
    )
    t = load_task(task)
    assert t.name == "t"
    assert t.phase_names == ["hold", "descend_to_part", "hold"]
    assert t.phases[1][1].reference == "pick"


def test_task_rejects_an_unknown_key_and_an_empty_list(tmp_path):
    lib = write(tmp_path, "library.yaml", GOOD_LIBRARY)
    t1 = write(tmp_path, "t1.yaml", f"library: {lib.name}\nphases: [hold]\nspeed: 3\n")
    with pytest.raises(InputError, match=r"t1.yaml: speed: unknown key"):
        load_task(t1)
    t2 = write(tmp_path, "t2.yaml", f"library: {lib.name}\nphases: []\n")
    with pytest.raises(InputError, match=r"t2.yaml: phases: a task needs at least one phase"):
        load_task(t2)


@pytest.mark.parametrize(
    "sides, where, message",
    [
        ([[1, 2], [2]], r"grip_sides\[1\]\[0\]", "a finger 1, 2 or 3 named once, got 2"),
        ([[0], [1]], r"grip_sides\[0\]\[0\]", "a finger 1, 2 or 3 named once, got 0"),
        ([[1, 2, 3]], r"grip_sides", "needs at least two sides with fingers"),
    ],
)
def test_grip_sides_name_each_finger_once_on_two_sides(sides, where, message):
    with pytest.raises(InputError, match=rf"f.yaml: phases.x.{where}: .*{message}"):
        phase_from_data({"grip_sides": sides}, "f.yaml", "phases.x")


def test_phase_from_data_checks_like_the_loader():
    with pytest.raises(InputError, match=r"f.yaml: phases.x.pinch_weights: must not all be zero"):
        phase_from_data({"pinch_weights": [0, 0, 0]}, "f.yaml", "phases.x")
    p = phase_from_data({"pinch_weights": [1, 1, 0]}, "f.yaml", "phases.x")
    params = PhaseParameters.from_phase(0, "x", p)
    assert params.pinch_weights_list == (0.5, 0.5, 0.0)
    assert math.isclose(sum(params.pinch_weights), 1.0)


def test_the_shipped_library_and_every_task_file_load():
    lib = load_phase_library(DEFAULT_LIBRARY)
    tasks = sorted((PHASES_DIR / "tasks").glob("*.yaml"))
    names = {t.stem for t in tasks}
    assert {"large_suction", "small_suction", "pinch_2", "pinch_3"} <= names
    for path in tasks:
        task = load_task(path)
        assert all(name in lib for name in task.phase_names)


def test_grip_scale_multiplies_the_holding_phases_set_points_only():
    """A part's grip_scale (config.part) scales f_fng_ref where a grip is held (no q_d of the
    phase's own: lift, transfer), not where the fingers close onto the part (their own q_d)."""
    task = load_task(PHASES_DIR / "tasks" / "pinch_3.yaml")
    scaled = task.with_grip_scale(3.0)
    assert task.with_grip_scale(1.0) is task
    assert scaled.phase_names == task.phase_names
    held = 0
    for (name, before), (_, after) in zip(task.phases, scaled.phases, strict=True):
        if before.q_d is None and any(before.f_fng_ref):
            held += 1
            assert after.f_fng_ref == pytest.approx([3.0 * f for f in before.f_fng_ref]), name
        else:
            assert after.f_fng_ref == before.f_fng_ref, name
    assert held >= 2  # lift_pinch_3 and approach_place_pinch_3 at least
    close = dict(scaled.phases)["close_pinch_3"]
    assert close.f_fng_ref == dict(task.phases)["close_pinch_3"].f_fng_ref
    lift = dict(scaled.phases)["lift_pinch_3"]
    assert lift.f_fng_ref == pytest.approx([0.00225, 0.00225, 0.0045])


VIEW_LIBRARY = """
phases:
  view:
    reference: pick_view
    tool_point: camera
    offset: [0, 0, -0.1, 0, 0, 0]
  align:
    reference: current
    i_VFB: 1
    tool_point: camera
    K_cam_from_view: true
    K_cam: [0, 0, 0, 0, 0, 1.0]
"""


@pytest.mark.parametrize(
    "extra, where, message",
    [
        ("  bad: {K_cam_from_view: true}\n", "phases.bad.K_cam_from_view", "needs i_VFB: 1"),
        (
            "  bad: {i_VFB: 1, K_cam_from_view: true, K_cam: [0.0006, 0.0006, 0, 0, 0, 1]}\n",
            "phases.bad.K_cam",
            r"its x and y entries must be 0 with K_cam_from_view .*K_cam\[0\]\[0\] = 0.0006",
        ),
        (
            "  bad: {reference: place, height_from_camera: true}\n",
            "phases.bad.height_from_camera",
            "needs reference: place_by_mark",
        ),
        (
            "  bad: {reference: place, level_given: true}\n",
            "phases.bad.level_given",
            "needs level: true and a reference pick, place, pick_by_view or place_by_mark",
        ),
    ],
)
def test_k_cam_from_view_needs_visual_feedback_and_no_given_pixel_scale(
    tmp_path, extra, where, message
):
    path = write(tmp_path, "lib.yaml", VIEW_LIBRARY + extra)
    with pytest.raises(InputError) as err:
        load_phase_library(path)
    assert re.match(rf"{re.escape(str(path))}: {re.escape(where)}: {message}", str(err.value))
    assert "\n" not in str(err.value)


def test_k_cam_from_view_needs_a_camera_placing_phase_before_it(tmp_path):
    lib = write(tmp_path, "library.yaml", VIEW_LIBRARY)
    assert load_task(write(tmp_path, "ok.yaml", f"library: {lib.name}\nphases: [view, align]\n"))
    task = write(tmp_path, "t.yaml", f"library: {lib.name}\nphases: [align, view]\n")
    with pytest.raises(InputError) as err:
        load_task(task)
    text = str(err.value)
    assert text.startswith(f"{task}: phases[0]: phase 'align' has K_cam_from_view but no earlier")
    assert "\n" not in text


@pytest.mark.parametrize(
    "task, stand_offs",
    [
        ("large_suction", {"align_to_part": 0.1}),
        ("small_suction", {"align_to_part": 0.07, "align_to_guide_mark": 0.08}),
        ("pinch_2", {"align_to_part": 0.1, "align_to_guide_mark_pinch_2": 0.13}),
        ("pinch_3", {"align_to_part": 0.1}),
    ],
)
def test_view_pixel_scale_is_the_view_stand_off_over_the_focal_length(task, stand_offs):
    """Eq. (5)'s K_cam x and y: metres per pixel at the nearest earlier camera view's stand-off
    (the one the feature is seen from), with the nominal focal length; the rest as written."""
    f = CameraConfig().nominal_focal_px()
    assert f == pytest.approx(156.387, abs=1e-3)  # 320 x 240, 75 deg
    loaded = load_task(PHASES_DIR / "tasks" / f"{task}.yaml")
    resolved = loaded.with_view_pixel_scale(f)
    assert resolved.phase_names == loaded.phase_names
    for (name, before), (_, after) in zip(loaded.phases, resolved.phases, strict=True):
        if name not in stand_offs:
            assert after == before, name
            continue
        assert before.K_cam_from_view and not after.K_cam_from_view
        K = np.array(after.K_cam)
        d = stand_offs[name]
        assert K[0, 0] == K[1, 1] == d / f, name
        # Within 0.5 % of the hand-computed values the library held before (3 digits).
        hand = {0.1: 0.00064, 0.07: 0.000449, 0.08: 0.00051, 0.13: 0.00083}[d]
        assert K[0, 0] == pytest.approx(hand, rel=5e-3)
        assert np.array_equal(np.delete(np.delete(K, [0, 1], 0), [0, 1], 1), np.diag([0, 0, 0, 1]))
        assert np.count_nonzero(K[:2]) == 2
