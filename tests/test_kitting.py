"""End-to-end kitting cycles (issue 4), reduced to one trial each but with the real physics."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
import yaml
from shared_runs import experiment_2_group, experiment_2_trial

from drake_kitting.cli import main
from drake_kitting.kitting.trial import TrialSpec, run_trial, task_path
from drake_kitting.paths import PARTS_DIR


def _check(record):
    assert record.success, record.failure_reason
    assert record.place_error_mm <= 1.0
    assert record.cycle_time_s <= 4.0
    names = [p["name"] for p in record.phases]
    assert names[0].startswith(("approach_pick", "view_part")) and names[-1].startswith("retreat")
    assert all(p["t_end"] is not None and p["t_end"] >= p["t_start"] for p in record.phases)


@pytest.mark.slow
@experiment_2_group("resin_case_10cm")
def test_resin_case_experiment_2_conditions():
    record, _ = experiment_2_trial("resin_case_10cm")
    print(record)
    _check(record)


@pytest.mark.slow
@experiment_2_group("pcb")
def test_pcb_three_finger_pinch_experiment_2_conditions():
    """Picked by the camera (the pick error corrected), placed by guide contact."""
    record, _ = experiment_2_trial("pcb")
    print(record)
    _check(record)
    assert [p["name"] for p in record.phases][:3] == [
        "view_part_pinch_3",
        "align_to_part",
        "approach_pick_by_view_pinch_3",
    ]
    # The part file's task: the guide's side wall first, then along it into the corner.
    names = [p["name"] for p in record.phases]
    assert names.index("slide_to_guide_side_pinch_3") + 1 == names.index(
        "slide_along_guide_side_pinch_3"
    )


@pytest.mark.slow
@experiment_2_group("resin_part_1cm")
def test_small_part_experiment_2_conditions():
    """Picked by the camera, placed by the camera on the guide mark: both given errors."""
    record, _ = experiment_2_trial("resin_part_1cm")
    print(record)
    _check(record)
    assert record.place_angle_error_deg <= 1.0


@pytest.mark.slow
@experiment_2_group("plastic_peg")
def test_two_finger_pinch_part_kits_with_the_pinch_2_task():
    """The fourth grasp method (the paper had no such part): fingers 1 and 2 face to face,
    picked by the camera and placed by the camera on the guide's mark, at the Experiment-2
    errors (the held peg would hide the mark: the camera looks at it past the peg,
    ``kitting/mark_view.py``)."""
    record, trial = experiment_2_trial("plastic_peg")
    print(record)
    assert trial.controller.task.file == str(task_path("pinch_2"))
    _check(record)
    assert record.place_angle_error_deg <= 1.0
    assert "align_to_guide_mark_pinch_2" in [p["name"] for p in record.phases]


@pytest.mark.slow
def test_new_part_is_one_file_and_kits_with_the_unchanged_task(tmp_path):
    """Adding a part is data: a new part file, the large-suction task file as it is."""
    data = yaml.safe_load((PARTS_DIR / "resin_case_10cm.yaml").read_text())
    data["name"] = "resin_case_8cm"
    data["description"] = "an 80 x 50 x 25 mm, 70 g variant of the resin case (test part)"
    data["mass"] = 0.07
    data.pop("inertia", None)
    data.pop("com", None)
    data["geometry"] = [
        {
            "shape": "box",
            "size": [0.08, 0.05, 0.025],
            "pose": [0, 0, 0.0125, 0, 0, 0],
            "color": [0.8, 0.82, 0.8, 1.0],
        }
    ]
    data["grasp_point"] = [0.0, 0.0, 0.025]
    path = tmp_path / "resin_case_8cm.yaml"
    path.write_text(yaml.safe_dump(data))
    task_before = task_path("large_suction").read_text()
    record, _ = run_trial(TrialSpec(part=str(path)))
    assert task_path("large_suction").read_text() == task_before
    assert record.part == "resin_case_8cm" and record.grasp_method == "large_suction"
    _check(record)


@pytest.mark.slow
def test_cli_run_writes_json_a_meshcat_replay_and_a_plot_and_exits_zero(tmp_path, capsys):
    out, html, png = tmp_path / "trial.json", tmp_path / "replay.html", tmp_path / "cycle.png"
    argv = ["run", "--part", "resin_case_10cm", "--json", str(out)]
    code = main([*argv, "--html", str(html), "--plot", str(png)])
    assert code == 0, capsys.readouterr().out
    text = html.read_text()
    assert "<html" in text.lower() and "animation" in text and len(text) > 100_000
    assert png.stat().st_size > 50_000
    (rec,) = json.loads(out.read_text())
    keys = {
        "part",
        "grasp_method",
        "trial",
        "seed",
        "success",
        "failure_reason",
        "cycle_time_s",
        "place_error_mm",
        "place_angle_error_deg",
        "phases",
    }
    assert keys <= set(rec) and rec["success"] is True
    assert {"name", "t_start", "t_end"} <= set(rec["phases"][0])


@pytest.mark.parametrize(
    "args, needle",
    [
        (["run", "--part", "no_such_part"], "unknown part"),
        (["run", "--pick-error", "1", "2", "3", "4", "5", "nan"], "--pick-error"),
        (["experiment", "3"], "no experiment 3"),
        (["experiment", "2", "--trials", "0"], "--trials"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(args, needle):
    proc = subprocess.run(
        [sys.executable, "-m", "drake_kitting", *args], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("WARNING")]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in proc.stderr


def test_cli_diagram_names_the_five_blocks(tmp_path):
    out = tmp_path / "diagram.dot"
    assert main(["diagram", "--out", str(out)]) == 0
    dot = out.read_text()
    for block in (
        "abstraction",
        "arm_command_generator",
        "hand_command_generator",
        "goal_judgement",
        "phase_parameter_extractor",
        "suction_cups",
        "pad_sensors",
    ):
        assert block in dot, block


def test_bench_render_and_step_run_on_the_station_and_its_palm_camera():
    """The figures' code path (their values, like every timed figure, are ``drake-kitting
    bench``'s: palm-camera render, station step at rest)."""
    from drake_kitting.bench.suite import _render_and_step

    r = _render_and_step(5)
    assert set(r) == {
        "plant_step_ms_median",
        "plant_step_ms_p90",
        "render_ms_median",
        "render_ms_p90",
    }


def test_bench_host_python_speed_is_timeits_best_of_five_per_loop(monkeypatch):
    """``host_python_us`` is what ``python3 -m timeit "sum(range(1000))"`` prints: timeit's own
    loop count, the best of 5 repeats, per loop, in µs (here with timeit's clock replaced)."""
    import timeit

    from drake_kitting.bench.common import host_python_speed_us

    made = []

    class Timer:
        def __init__(self, stmt):
            made.append(stmt)

        def autorange(self):
            return 20000, 0.3

        def repeat(self, repeat, number):
            assert (repeat, number) == (5, 20000)
            return [0.31, 0.29, 0.5, 0.3, 0.33]

    monkeypatch.setattr(timeit, "Timer", Timer)
    assert host_python_speed_us() == pytest.approx(1e6 * 0.29 / 20000, rel=1e-12)
    assert made == ["sum(range(1000))"]


@pytest.mark.slow
def test_plant_only_replay_reproduces_the_run_on_its_own_plant(monkeypatch):
    """The physics floor (bench/plant.py): the plant replayed alone on the recorded inputs ends
    where the run's plant ended, bit for bit (here through the cup's touch-down, seal and
    lift); a variant is replayed on a plant of its own physics, over every recorded step. What
    the replays cost (plant-only RTF above the run's, the 2 ms plant's) is ``drake-kitting
    bench``'s."""
    from drake_kitting.bench import plant as bench_plant

    replays = []
    real_replay = bench_plant.replay

    def replay(scenario, initial, steps):
        r = real_replay(scenario, initial, steps)
        replays.append((r["plant"].time_step(), len(r["wall"]), len(steps)))
        return r

    monkeypatch.setattr(bench_plant, "replay", replay)
    r = bench_plant.bench_plant_floor(
        "resin_case_10cm", time_limit=1.2, variants={"2 ms": {"time_step": 0.002}}
    )
    assert r["replay_part_position_diff_m"] == 0.0
    assert r["replay_faithful"]
    assert r["simulated_s"] > 1.4  # the cycle's first 1.2 s and the settle after it
    assert [(dt, n) for dt, n, _ in replays] == [
        (0.001, replays[0][2] - 1),
        (0.002, replays[0][2] - 1),
    ]
    assert set(r["variants"]) == {"2 ms"}


@pytest.mark.slow
def test_trial_without_camera_kits_with_the_blind_task_and_names_the_camera_otherwise():
    """No renderer: the camera-free large-suction task kits the case; the shipped task, which
    picks by the camera, fails in its vision phase, by name."""
    spec = TrialSpec(
        part="resin_case_10cm", camera=False, task=str(task_path("large_suction_blind"))
    )
    record, trial = run_trial(spec)
    assert not trial.station.diagram.HasOutputPort("camera_image")
    _check(record)
    record, _ = run_trial(TrialSpec(part="resin_case_10cm", camera=False, time_limit=3.0))
    assert not record.success and record.failure_phase == "align_to_part"
    assert record.failure_reason.startswith("no camera feature in phase align_to_part")


def test_the_mark_is_looked_for_at_its_size_and_turn_in_the_tasks_mark_view():
    """trial._mark_area_px / _mark_view_yaw: from the task's ``mark`` phase (stand-off, yaw)."""
    from drake_kitting.config.part import load_part
    from drake_kitting.config.phases import load_task
    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.kitting.trial import _mark_area_px, _mark_view_yaw

    camera = load_scenario(None).camera
    pinch_2 = load_task(task_path("pinch_2"))
    small = load_task(task_path("small_suction"))
    bar = 0.024 * 0.006  # models/scene/place_fixture.sdf's guide_mark_visual
    lo, hi = _mark_area_px(pinch_2, camera, bar)
    # Measured in the palm camera's image at the 2-finger pinch's 130 mm view: the bar 202 px,
    # the held peg's dark edge 503 px (the larger one was taken for the mark before).
    assert lo < 202 < hi < 503
    lo_80, hi_80 = _mark_area_px(small, camera, bar)
    assert lo_80 / lo == pytest.approx((0.13 / 0.08) ** 2)
    # The peg (grasp yaw 90°) is viewed with the hand turned -90° more: the bar at 0°; the 1 cm
    # part (grasp yaw -90°, no extra turn) at -90°.
    assert _mark_view_yaw(pinch_2, load_part("plastic_peg")) == pytest.approx(0.0)
    assert _mark_view_yaw(small, load_part("resin_part_1cm")) == pytest.approx(-math.pi / 2)


def test_the_mark_bar_and_the_pick_view_are_turned_off_the_pixel_rows():
    """The guide mark's bar is read from the fixture model (20° from the mark frame's x) and the
    small-cup task's pick view turns the camera -15°: seen by cameras aligned to those frames,
    neither the bar nor the 1 cm part lies along the pixel rows."""
    from drake_kitting.config.phases import load_task
    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.kitting.trial import _mark_bar_yaw, _pick_view_yaw
    from drake_kitting.station.build import make_station

    station = make_station(load_scenario(None), camera=False)
    assert math.degrees(_mark_bar_yaw(station)) == pytest.approx(20.0)
    small = load_task(task_path("small_suction"))
    assert math.degrees(_pick_view_yaw(small)) == pytest.approx(-15.0)
    # The by-view phases refer to that same view (C = camera ∘ (pick ∘ X_PF ∘ view_offset)⁻¹).
    for name, phase in small.phases:
        if phase.reference == "pick_by_view":
            assert phase.view_offset[5] == pytest.approx(-15.0), name


@pytest.mark.slow
def test_a_light_part_is_left_flat_by_the_venting_cup(tmp_path):
    """``release_suction`` keeps the pad's push as at entry (the tared f_hnd z) while the cup
    vents: seed 8000's 6 g small-suction box (a generated part, its cup 11 mm off its centre of
    mass) was left propped 2.8° and 0.7 mm up by the arm held still (placed 1.22 mm / 3.3°
    off); now it lies flat on the seat's floor and is kitted."""
    from drake_kitting.kitting import part_family
    from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
    from drake_kitting.kitting.scoring import true_seat_pose
    from drake_kitting.kitting.trial import build_trial

    path = part_family.generate_family("small_suction", 8, 8000, tmp_path)[7]
    spec = TrialSpec(
        part=str(path),
        pick_error=list(PICK_ERROR_2),
        place_error=list(PLACE_ERROR_2),
        seed=8000 * 100003 + 7,
    )
    trial = build_trial(spec)
    record, _ = run_trial(spec, trial=trial)
    X_SO = true_seat_pose(trial.scenario, trial.part).inverse() @ trial.station.part_pose(
        trial.simulator.get_context()
    )
    tilt = math.degrees(math.acos(min(1.0, X_SO.rotation().matrix()[2, 2])))
    assert X_SO.translation()[2] < 1e-4 and tilt < 0.5, (X_SO.translation(), tilt)
    _check(record)
    assert record.place_angle_error_deg <= 1.0
