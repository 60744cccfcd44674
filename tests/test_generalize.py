"""``drake-kitting generalize`` (issue 13, item 2): generated parts (``part_family``) kitted once
each by their grasp method's task, at the Experiment-2 errors; records streamed as montecarlo's.

One real run of one part per grasp method (4 trials, in a pool of 2), and the bad options (exit
2 with one line, nothing generated or simulated).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cli_checks import expect_exit_2

from drake_kitting.cli import main
from drake_kitting.config.part import load_part
from drake_kitting.config.scenario import load_scenario
from drake_kitting.kitting import generalize, part_family
from drake_kitting.kitting.records import RecordStream
from drake_kitting.paths import ROOT

FIELDS = {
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
    "failure_phase",
    "failure_time_s",
    "faults",
}
SEED = 7


@pytest.mark.slow
def test_one_generated_part_per_method_is_kitted_and_kept(tmp_path, capsys):
    out, parts, png = tmp_path / "gen.json", tmp_path / "parts", tmp_path / "gen.png"
    argv = ["generalize", "--method", "all", "--parts", "1", "--seed", str(SEED), "--workers", "2"]
    argv += ["--json", str(out), "--keep-parts", str(parts), "--plot", str(png), "--no-progress"]
    code = main(argv)
    stdout = capsys.readouterr().out
    records = json.loads(out.read_text())
    assert code == (0 if all(r["success"] for r in records) else 1)
    assert [r["grasp_method"] for r in records] == list(part_family.METHODS)
    for r, method in zip(records, part_family.METHODS, strict=True):
        assert set(r) >= FIELDS, set(r) ^ FIELDS
        assert r["part"] == generalize.part_name(method, SEED, 0)
        assert r["trial"] == 0 and r["seed"] == SEED * 100003
        assert r["success"] == (r["failure_reason"] is None)
        # The kept part file is the one that was kitted, and reloads as a part.
        path = parts / f"{r['part']}.yaml"
        assert path.is_file()
        spec = load_part(path)
        assert (spec.name, spec.grasp_method) == (r["part"], method)
        assert method in stdout
    assert "success" in stdout and "cycle p50/p95/max" in stdout
    # Streamed as the trials ended: the header and one line per trial, beside the JSON.
    lines = (tmp_path / "gen.jsonl").read_text().splitlines()
    assert json.loads(lines[0])["run"] == generalize.run_header(
        list(part_family.METHODS), 1, SEED, "experiment2"
    )
    assert len(lines) == 5
    assert png.stat().st_size > 0


def test_a_worker_without_the_part_file_runs_from_the_shipped_text(tmp_path):
    """A remote Dask worker does not share the disk: the job's text is written to a temporary
    directory of its own (and removed); a worker that has the same file uses it."""
    (path,) = part_family.generate_family("small_suction", 1, SEED, tmp_path)
    text = Path(path).read_text()
    gone = tmp_path / "elsewhere" / Path(path).name
    job = generalize.GeneralizeJob("small_suction", SEED, 0, str(gone), text)
    with generalize._part_file(job) as local:
        assert Path(local) != gone and Path(local).read_text() == text
        assert load_part(local).name == Path(path).stem
        spec = generalize.job_spec(local, SEED, 0)
        assert spec.part == local
    assert not Path(local).exists()
    same = generalize.GeneralizeJob("small_suction", SEED, 0, str(path), text)
    with generalize._part_file(same) as local:
        assert local == str(path)
    stale = generalize.GeneralizeJob("small_suction", SEED, 0, str(path), text + "\n# other\n")
    with generalize._part_file(stale) as local:
        assert local != str(path)


def test_the_errors_are_experiment_2s_or_a_monte_carlo_draw():
    from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
    from drake_kitting.kitting.montecarlo import draw

    spec = generalize.job_spec("x/p.yaml", 3, 2)
    assert (spec.pick_error, spec.place_error) == (PICK_ERROR_2, PLACE_ERROR_2)
    assert spec.seed == 3 * 100003 + 2
    drawn = generalize.job_spec("x/p.yaml", 3, 2, "montecarlo")
    assert drawn.pick_error == draw(3, 2).pick_error
    assert drawn.scenario.pad_sensor.push_scale == draw(3, 2).push_scale
    # A scenario (--scenario) reaches both kinds of trial.
    world = load_scenario(ROOT / "scenarios" / "friction_only.yaml")
    assert generalize.job_spec("x/p.yaml", 3, 2, scenario=world).scenario == world
    drawn = generalize.job_spec("x/p.yaml", 3, 2, "montecarlo", scenario=world)
    assert drawn.scenario.suction == world.suction
    assert drawn.scenario.pad_sensor.push_scale == draw(3, 2).push_scale


def _tripwire(*args, **kwargs):
    raise AssertionError("bad options must be rejected before anything is generated or simulated")


@pytest.fixture
def nothing_run(monkeypatch):
    from drake_kitting.kitting import montecarlo

    monkeypatch.setattr(generalize, "run_trial", _tripwire)
    monkeypatch.setattr(part_family, "generate_family", _tripwire)
    monkeypatch.setattr(montecarlo, "_probe", _tripwire)


def _expect_2(capsys, argv, *needles) -> str:
    return expect_exit_2(capsys, ["generalize", *argv], *needles)


ALL = ["--method", "all", "--parts", "2"]


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["--method", "vacuum", "--parts", "1"], ("--method", "unknown grasp method", "pinch_3")),
        (["--method", "all", "--parts", "0"], ("--parts", "at least 1")),
        (["--method", "pinch_2", "--parts", "-3"], ("--parts", "at least 1")),
        (["--method", "all", "--parts", "x"], ("--parts", "invalid int")),
        (["--parts", "1"], ("--method", "required")),
        (["--method", "all"], ("--parts", "required")),
        ([*ALL, "--seed", "-1"], ("--seed", "0..")),
        ([*ALL, "--seed", str(2**32)], ("--seed",)),
        ([*ALL, "--errors", "paper"], ("--errors", "invalid choice")),
        ([*ALL, "--workers", "0"], ("--workers", "at least 1")),
        ([*ALL, "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], ("--workers",)),
        ([*ALL, "--scheduler", "localhost"], ("--scheduler", "HOST:PORT")),
        ([*ALL, "--scenario", "no/such.yaml"], ("--scenario", "no such scenario file")),
    ],
)
def test_generalize_rejects(capsys, nothing_run, argv, needles):
    _expect_2(capsys, argv, *needles)


def test_generalize_rejects_bad_paths_and_resume_files(capsys, nothing_run, tmp_path):
    missing = tmp_path / "no" / "such"
    for option in ("--json", "--plot"):
        _expect_2(capsys, [*ALL, option, missing / "f"], option, "no such directory")
    _expect_2(capsys, [*ALL, "--json", tmp_path], "--json", "is a directory")
    _expect_2(capsys, [*ALL, "--keep-parts", missing], "--keep-parts", "no such directory")
    a_file = tmp_path / "file.txt"
    a_file.write_text("")
    _expect_2(capsys, [*ALL, "--keep-parts", a_file], "--keep-parts", "not a directory")
    _expect_2(capsys, [*ALL, "--resume", tmp_path / "gone.jsonl"], "--resume", "no such file")
    other = tmp_path / "other.jsonl"
    RecordStream(
        other, generalize.run_header(list(part_family.METHODS), 2, 5, "experiment2")
    ).close()
    _expect_2(capsys, [*ALL, "--resume", other], "--resume", "another run", "seed 5 there, 0")
    _expect_2(
        capsys,
        [*ALL, "--seed", "5", "--errors", "montecarlo", "--resume", other],
        "--resume",
        "errors",
    )
    assert not missing.exists() and not (tmp_path / "parts").exists()


@pytest.mark.slow
def test_a_cylinder_that_meets_one_wall_first_is_slid_along_it_off_the_floor(tmp_path):
    """The risen-slide rule, in the real physics: a generated 35 mm tall Ø35 mm cylinder (20 g,
    μ 0.58) whose Monte Carlo draw starts it 10 mm from the guide's −x wall and 20 mm from −y.
    Slid on the floor it met −x first, tipped 2.5° against it and stopped 8 mm short of −y
    (session 21); slid 2 mm off the floor it seats."""
    path = part_family.write_part(part_family.generate_part("large_suction", 21000, 13), tmp_path)
    assert "upright cylinder" in path.read_text()
    from drake_kitting.controller.handling import RISEN_SLIDE_RISE
    from drake_kitting.kitting.trial import resolve, run_trial

    spec = generalize.job_spec(str(path), 21000, 13, "montecarlo")
    assert RISEN_SLIDE_RISE in resolve(spec).task.phase_names
    record, _ = run_trial(spec, trial_index=13)
    assert record.success, record.failure_reason
    assert record.place_error_mm < 0.5


@pytest.mark.slow
def test_a_box_that_tips_before_it_slides_is_slid_off_the_floor(tmp_path):
    """The risen-slide rule by tipping ratio, in the real physics: a generated 32 × 25 × 34 mm
    box (142 g, μ_s 0.57, tip ratio 1.53) at the Experiment-2 errors. Pushed at its top along
    the floor it tipped and ended 7.4 mm off (session 22's main, seed 22000 then held out);
    slid 2 mm off the floor it seats."""
    from drake_kitting.config.part import load_part
    from drake_kitting.controller.handling import RISEN_SLIDE_RISE
    from drake_kitting.kitting.trial import resolve, round_footprint, run_trial, tip_ratio

    path = part_family.write_part(part_family.generate_part("large_suction", 22000, 3), tmp_path)
    part = load_part(path)
    assert not round_footprint(part) and tip_ratio(part) > 1.5
    spec = generalize.job_spec(str(path), 22000, 3, "experiment2")
    assert RISEN_SLIDE_RISE in resolve(spec).task.phase_names
    record, _ = run_trial(spec, trial_index=3)
    assert record.success, record.failure_reason
    assert record.place_error_mm < 0.5


@pytest.mark.slow
def test_a_wide_part_is_set_down_level_whatever_the_given_tilt(tmp_path):
    """The 3-finger place levels the part (``level``), in the real physics: a generated
    77.5 × 74 × 26 mm block (289 g) pinched 74 mm across the seat's y, at the Experiment-2
    errors. Set down at the given seat's −1.5° roll, the part hung 2.7–4.7° rolled across its
    first slide, whose leading edge then rode over the 6 mm wall: 28.6 mm off (session 23's
    main; seed 23000 then held out). Levelled, it seats."""
    from drake_kitting.kitting.trial import resolve, run_trial

    path = part_family.write_part(part_family.generate_part("pinch_3", 23000, 18), tmp_path)
    spec = generalize.job_spec(str(path), 23000, 18, "experiment2")
    task = resolve(spec).task
    assert "rise_clear_of_guide_walls_pinch_3" in task.phase_names
    assert all(p.level for n, p in task.phases if n.startswith(("approach_place", "descend_to")))
    record, _ = run_trial(spec, trial_index=18)
    assert record.success, record.failure_reason
    assert record.place_error_mm < 1.0


@pytest.mark.slow
def test_a_3_finger_part_stays_in_the_corner_as_the_fingers_open(tmp_path):
    """The grip eased before the release, in the real physics: a generated 75.9 × 65.9 × 21 mm
    tube (155 g) at the Experiment-2 errors, in the guide's corner at 0.1 mm when the fingers
    began to open. Opened from the grip, finger 3 pushed it 0.8 mm off both walls and turned it
    1.1° (1.16 mm off; session 23's main, seed 23000 then held out); eased first, it seats."""
    from drake_kitting.kitting.trial import run_trial

    path = part_family.write_part(part_family.generate_part("pinch_3", 23000, 11), tmp_path)
    assert "tube" in path.read_text()
    record, _ = run_trial(generalize.job_spec(str(path), 23000, 11, "experiment2"), trial_index=11)
    assert record.success, record.failure_reason
    assert record.place_error_mm < 1.0 and record.place_angle_error_deg < 1.0
