"""``drake-kitting tune`` (issue 16): search spaces and overlays checked as data, and a reduced
but real tuning run that is stopped, resumed from its study, and whose overlay kits a part."""

from __future__ import annotations

import dataclasses
import glob
from pathlib import Path

import pytest
import yaml
from cli_checks import expect_exit_2

from drake_kitting.cli import main
from drake_kitting.config.params import load_params, params_from_data
from drake_kitting.config.part import load_part
from drake_kitting.config.phases import load_phase_library, load_task
from drake_kitting.config.search import load_search_space
from drake_kitting.errors import InputError
from drake_kitting.kitting import montecarlo, trial
from drake_kitting.kitting import tune as tune_mod
from drake_kitting.kitting.trial import TrialSpec, resolve, rule_phases
from drake_kitting.paths import PHASES_DIR, task_file

SPACES = sorted(glob.glob(str(PHASES_DIR / "search" / "*.yaml")))


def _write(tmp_path, name, data) -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


# --- search spaces ------------------------------------------------------------------------------


def test_every_task_has_a_search_space():
    names = {Path(p).stem for p in SPACES}
    assert {"large_suction", "small_suction", "pinch_3", "pinch_2"} <= names


@pytest.mark.parametrize("path", SPACES, ids=lambda p: Path(p).stem)
def test_a_shipped_space_starts_at_the_library(path):
    """Its baseline overlay leaves every phase of its task as the library has it."""
    space = load_search_space(path, rule_phases)
    task = space.task
    overlay = params_from_data({"phases": space.overlay(task, space.baseline(task))}, "x")
    moved = overlay.apply(task)
    for (name, a), (_, b) in zip(task.phases, moved.phases, strict=True):
        assert dataclasses.asdict(a) == dataclasses.asdict(b), name


@pytest.mark.parametrize(
    "path", sorted(glob.glob(str(PHASES_DIR / "tuned" / "*.yaml"))), ids=lambda p: Path(p).stem
)
def test_a_shipped_overlay_loads_and_names_its_tuning_seeds(path):
    overlay = load_params(path)
    task = load_task(task_file(overlay.tuned_on.task))
    assert set(overlay.phases) <= set(task.phase_names) and overlay.tuned_on.seeds == [0]


def test_a_value_moves_every_phase_it_names():
    space = load_search_space(PHASES_DIR / "search" / "large_suction.yaml", rule_phases)
    task = space.task
    values = {**space.baseline(task), "slide_speed": 2.0, "transfer_v_max": 1.7}
    phases = dict(params_from_data({"phases": space.overlay(task, values)}, "x").apply(task).phases)
    lib = dict(task.phases)
    slide = "slide_into_guide_corner_large_cup"
    assert phases[slide].r_d == [2.0 * v for v in lib[slide].r_d]
    assert phases["approach_place_large_cup"].v_max == 1.7
    assert phases["lift_large_cup"] == lib["lift_large_cup"]


def _space(**param) -> dict:
    p = {"name": "x", "phases": ["approach_place_large_cup"], "field": "v_max", "low": 0.5}
    p.update({"high": 1.5, **param})
    return {"task": "large_suction", "parameters": [p]}


@pytest.mark.parametrize(
    "param, field, words",
    [
        ({"phases": ["no_such_phase"]}, "parameters[0].phases[0]", "unknown phase"),
        ({"phases": ["retreat_pinch_3"]}, "parameters[0].phases[0]", "not in task large_suction"),
        ({"field": "v_maximum"}, "parameters[0].field", "not a numeric phase parameter"),
        ({"field": "reference"}, "parameters[0].field", "not a numeric phase parameter"),
        ({"low": 1.5, "high": 1.5}, "parameters[0].high", "empty range"),
        ({"low": 2.0, "high": 1.0}, "parameters[0].high", "empty range"),
        ({"low": 0.0, "log": True}, "parameters[0].low", "log range needs low > 0"),
        ({"low": -1.0}, "parameters[0].low", "must be > 0"),
        ({"field": "offset"}, "parameters[0].field", "give an index or scale"),
        ({"field": "offset", "index": 6, "low": 0, "high": 0.1}, "parameters[0].index", "< 6"),
        ({"index": 1}, "parameters[0].index", "is a number, not a vector"),
        ({"low": 1.3, "high": 2.0}, "parameters[0].low", "must hold the library's value 1.2"),
        ({"zz": 1}, "parameters[0].zz", "unknown key"),
        (
            {"phases": ["view_part_large_cup", "approach_pick_by_view_large_cup"]},
            "parameters[0].phases",
            "library values of v_max differ",
        ),
    ],
)
def test_a_bad_search_space_names_the_file_and_field(tmp_path, param, field, words):
    path = _write(tmp_path, "space.yaml", _space(**param))
    with pytest.raises(InputError) as e:
        load_search_space(path, rule_phases)
    assert e.value.file == str(path) and e.value.field == field, str(e.value)
    assert words in e.value.message, str(e.value)


def test_a_search_may_move_the_phases_a_rule_inserts(tmp_path):
    """The shipped large-suction space moves the risen-slide rule's phases, which are not in the
    task file: named only as phases a rule inserts (``kitting/trial.rule_phases``), and its
    values reach them where the rule inserts them (a round part's resolved task)."""
    from drake_kitting.kitting import part_family
    from drake_kitting.kitting.trial import round_footprint

    path = PHASES_DIR / "search" / "large_suction.yaml"
    seat = "seat_in_guide_corner_large_cup"
    with pytest.raises(InputError, match=f"unknown phase '{seat}'"):
        load_search_space(path)
    space = load_search_space(path, rule_phases)
    task = space.task
    assert seat in rule_phases(task) and seat not in task.phase_names
    values = {**space.baseline(task), "seat_min_duration": 0.1, "risen_z_gain": 40.0}
    overlay = params_from_data({"phases": space.overlay(task, values)}, "x", load_phase_library())
    cylinder = next(
        p
        for p in part_family.generate_family("large_suction", 30, 9000, tmp_path)
        if round_footprint(load_part(p))
    )
    phases = dict(resolve(TrialSpec(part=str(cylinder), params=overlay)).task.phases)
    assert phases[seat].min_duration == 0.1
    for name in ("rise_off_guide_bottom_large_cup", "slide_into_guide_corner_large_cup"):
        assert phases[name].K_xa[2][2] == 40.0  # the slides hold the rise's height at its gain
    assert rule_phases(load_task(task_file("pinch_2"))) == ()


def test_a_search_space_needs_a_task_and_parameters(tmp_path):
    with pytest.raises(InputError, match="no task file"):
        load_search_space(_write(tmp_path, "s.yaml", {**_space(), "task": "nope"}))
    with pytest.raises(InputError, match="parameters: needs at least one"):
        load_search_space(_write(tmp_path, "s.yaml", {"task": "large_suction", "parameters": []}))
    two = _space()
    two["parameters"].append(dict(two["parameters"][0]))
    with pytest.raises(InputError, match=r"parameters\[1\].name: empty or given twice"):
        load_search_space(_write(tmp_path, "s.yaml", two))


# --- overlays -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "phases, field, words",
    [
        ({"no_such_phase": {"v_max": 1.0}}, "phases.no_such_phase", "unknown phase"),
        ({"retreat": {"v_maks": 1.0}}, "phases.retreat.v_maks", "unknown phase parameter"),
        ({"retreat": {"v_max": -1.0}}, "phases.retreat.v_max", "must be > 0"),
        ({"retreat": {"v_max": "fast"}}, "phases.retreat.v_max", "expected a number"),
        ({"retreat": {"K_xa": [1, 2]}}, "phases.retreat.K_xa", "expected a scalar, 6 entries"),
        ({"retreat": {}}, "phases.retreat", "non-empty mapping"),
    ],
)
def test_a_bad_overlay_names_the_file_and_field(tmp_path, phases, field, words):
    path = _write(tmp_path, "tuned.yaml", {"phases": phases})
    with pytest.raises(InputError) as e:
        load_params(path)
    assert e.value.file == str(path) and e.value.field == field, str(e.value)
    assert words in e.value.message, str(e.value)


def test_an_overlay_rejects_unknown_top_level_keys(tmp_path):
    with pytest.raises(InputError, match="zz: unknown key"):
        load_params(_write(tmp_path, "t.yaml", {"phases": {"retreat": {"v_max": 1}}, "zz": 1}))


def test_a_trial_takes_the_overlay_before_the_handling_rules(tmp_path):
    """The resolved task carries the overlay's value; the part's rules still apply after it
    (the 1 cm part's hold-acceleration rule caps a_max of its holding phases)."""
    path = _write(
        tmp_path,
        "t.yaml",
        {"phases": {"approach_guide_mark": {"v_max": 0.9, "a_max": 50.0}, "retreat": {"v_max": 1}}},
    )
    overlay = load_params(path)
    plain = dict(resolve(TrialSpec(part="resin_part_1cm")).task.phases)
    tuned = dict(resolve(TrialSpec(part="resin_part_1cm", params=overlay)).task.phases)
    assert tuned["approach_guide_mark"].v_max == 0.9 != plain["approach_guide_mark"].v_max
    assert tuned["approach_guide_mark"].a_max < 50.0  # capped by the rule
    assert tuned["retreat"].v_max == 1.0
    assert tuned["lift_small_cup"] == plain["lift_small_cup"]
    # Phases the part's task does not use are left alone, not an error.
    other = load_params(_write(tmp_path, "o.yaml", {"phases": {"close_pinch_3": {"v_max": 1}}}))
    assert dict(resolve(TrialSpec(part="resin_part_1cm", params=other)).task.phases) == plain


# --- the command line ---------------------------------------------------------------------------


def _tripwire(*args, **kwargs):
    raise AssertionError("bad options must be rejected before anything is simulated")


@pytest.fixture
def nothing_run(monkeypatch):
    monkeypatch.setattr(montecarlo, "run_trial", _tripwire)
    monkeypatch.setattr(trial, "run_trial", _tripwire)
    monkeypatch.setattr(montecarlo, "_probe", _tripwire)


def _expect_2(capsys, argv, *needles) -> str:
    return expect_exit_2(capsys, argv, *needles)


BASE = ["tune", "--task", "small_suction", "--parts", "resin_part_1cm", "--budget", "2"]


@pytest.mark.parametrize(
    "argv, needles",
    [
        ([*BASE], ("--trials", "required")),
        ([*BASE, "--trials", "0"], ("--trials",)),
        ([*BASE, "--trials", "1", "--budget", "0"], ("--budget",)),
        ([*BASE, "--trials", "1", "--seed", "-1"], ("--seed",)),
        ([*BASE, "--trials", "1", "--max-error", "0"], ("--max-error",)),
        ([*BASE, "--trials", "1", "--workers", "2", "--scheduler", "h:1"], ("--workers",)),
        ([*BASE, "--trials", "1", "--scheduler", "nohost"], ("--scheduler",)),
        ([*BASE, "--trials", "1", "--out", "/no/such/dir/t.yaml"], ("--out", "no such directory")),
        (
            ["tune", "--task", "nope", "--parts", "pcb", "--budget", "1", "--trials", "1"],
            ("--task",),
        ),
        (
            ["tune", "--task", "small_suction", "--parts", "pcb", "--budget", "1", "--trials", "1"],
            ("--parts", "pcb is kitted by task pinch_3_wall_by_wall, not small_suction"),
        ),
        (
            ["tune", "--task", "pinch_2", "--parts", "family:pinch_9:2", "--budget", "1"]
            + ["--trials", "1"],
            ("--parts", "family:METHOD:N"),
        ),
        ([*BASE[:4], "no_such_part", *BASE[5:], "--trials", "1"], ("--parts", "no_such_part")),
    ],
)
def test_tune_rejects(capsys, nothing_run, argv, needles):
    _expect_2(capsys, argv, *needles)


def test_run_and_montecarlo_reject_a_bad_params_file(capsys, nothing_run, tmp_path):
    _expect_2(capsys, ["run", "--params", tmp_path / "none.yaml"], "--params", "no such")
    bad = _write(tmp_path, "bad.yaml", {"phases": {"retreat": {"eps_arm": 0}}})
    _expect_2(capsys, ["montecarlo", "--params", bad], "bad.yaml", "phases.retreat.eps_arm")
    _expect_2(capsys, ["experiment", "2", "--params", bad], "phases.retreat.eps_arm")
    _expect_2(capsys, ["generalize", "--method", "pinch_2", "--parts", "1", "--params", bad])


def test_a_resumed_study_must_be_of_the_same_run(capsys, nothing_run, tmp_path):
    study = tmp_path / "study.journal"
    space = load_search_space(PHASES_DIR / "search" / "small_suction.yaml")
    tune_mod.open_study(space, ["resin_part_1cm"], 2, 0, str(study))
    _expect_2(capsys, [*BASE, "--trials", "3", "--study", study], "--study", "another trials")


# --- a reduced but real run ---------------------------------------------------------------------


@pytest.mark.slow
def test_tune_runs_resumes_and_writes_an_overlay_that_kits(tmp_path, capsys):
    """2 configurations × 2 draws, stopped; resumed to 3 from the study (the library's own
    configuration first, the resumed one new); the chosen overlay loads and kits the part."""
    study, out, plot = tmp_path / "s.journal", tmp_path / "tuned.yaml", tmp_path / "front.png"
    argv = [*BASE, "--trials", "2", "--seed", "0", "--study", study, "--no-progress"]
    main([str(a) for a in argv])
    capsys.readouterr()
    argv[argv.index("--budget") + 1] = "3"
    code = main([str(a) for a in [*argv, "--out", out, "--plot", plot]])
    text = capsys.readouterr().out
    assert code == 0, text
    import optuna

    s = optuna.load_study(study_name=tune_mod.STUDY_NAME, storage=tune_mod.storage_for(str(study)))
    done = tune_mod.completed(s)
    assert [t.number for t in done] == [0, 1, 2]
    assert done[0].user_attrs.get("baseline") and not done[2].user_attrs.get("baseline")
    assert done[2].params != done[1].params  # the resumed session sampled afresh
    assert s.user_attrs["seed"] == 0 and s.user_attrs["trials"] == 2
    assert plot.stat().st_size > 0 and "Pareto front" in text
    overlay = load_params(out)
    assert overlay.tuned_on.seeds == [0] and overlay.tuned_on.task == "small_suction"
    assert set(overlay.phases) <= set(load_task(task_file("small_suction")).phase_names)
    assert main(["run", "--part", "resin_part_1cm", "--params", str(out)]) == 0
    assert "success" in capsys.readouterr().out


# --- the handling rules' constants --------------------------------------------------------------


def test_an_overlay_changes_a_handling_rule(tmp_path):
    """``rules: design_acceleration`` moves the squeeze rule: the brass block's holding phases
    squeeze as the rule says for 10 m/s² instead of 5 (harder)."""
    from drake_kitting.config.part import load_part
    from drake_kitting.controller.handling import squeeze_scale

    overlay = load_params(_write(tmp_path, "r.yaml", {"rules": {"design_acceleration": 10.0}}))
    assert overlay.phases == {} and overlay.rules.design_acceleration == 10.0
    part, task = load_part("brass_block"), load_task(task_file("pinch_3"))
    plain = dict(resolve(TrialSpec(part="brass_block")).task.phases)["lift_pinch_3"]
    tuned = dict(resolve(TrialSpec(part="brass_block", params=overlay)).task.phases)["lift_pinch_3"]
    mu = part.contact.mu_dynamic
    want = squeeze_scale(task, part.mass, mu, overlay.rules) / squeeze_scale(task, part.mass, mu)
    assert max(tuned.f_fng_ref) / max(plain.f_fng_ref) == pytest.approx(want)
    assert want > 1.1


@pytest.mark.parametrize(
    "rules, field, words",
    [
        ({"design_acceleration": 0}, "rules.design_acceleration", "must be > 0"),
        ({"safety_factor": 0.5}, "rules.safety_factor", "must be >= 1.0"),
        ({"a_min": 40.0}, "rules.a_min", "must be <= a_max"),
        ({"squeeze": 1}, "rules.squeeze", "unknown key"),
    ],
)
def test_a_bad_rule_names_the_file_and_field(tmp_path, rules, field, words):
    path = _write(tmp_path, "r.yaml", {"rules": rules})
    with pytest.raises(InputError) as e:
        load_params(path)
    assert e.value.field == field and words in e.value.message, str(e.value)


@pytest.mark.parametrize(
    "param, field, words",
    [
        ({"rule": "squeeze"}, "parameters[0].rule", "unknown rule"),
        (
            {"rule": "design_acceleration", "phases": ["lift_pinch_3"]},
            "parameters[0].rule",
            "no phases",
        ),
        (
            {"rule": "design_acceleration", "low": 6.0, "high": 9.0},
            "parameters[0].low",
            "library's value 5.0",
        ),
        (
            {"rule": "safety_factor", "low": 0.5, "high": 3.0},
            "parameters[0].low.safety_factor",
            "must be >= 1.0",
        ),
        ({}, "parameters[0].field", "missing required field"),
    ],
)
def test_a_bad_rule_parameter_names_the_file_and_field(tmp_path, param, field, words):
    p = {"name": "x", "low": 4.0, "high": 8.0, **param}
    path = _write(tmp_path, "space.yaml", {"task": "pinch_3", "parameters": [p]})
    with pytest.raises(InputError) as e:
        load_search_space(path)
    assert e.value.field == field and words in e.value.message, str(e.value)


# --- the front and the choice -------------------------------------------------------------------


def test_the_front_keeps_feasible_undominated_points_and_the_choice_meets_the_error():
    import optuna
    from optuna.distributions import FloatDistribution

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(directions=["minimize", "minimize"])
    points = {
        "A": (3.0, 0.6, 1.0),
        "B": (3.2, 0.4, 1.0),
        "C": (3.1, 0.5, 0.9),
        "D": (3.3, 0.45, 1.0),
    }
    for name, (cycle, error, success) in points.items():
        t = study.ask({"x": FloatDistribution(0.0, 1.0)})
        t.set_user_attr("name", name)
        t.set_constraint("success", tune_mod.MIN_SUCCESS - success)
        study.tell(t, [cycle, error])
    front = [t.user_attrs["name"] for t in tune_mod.pareto_front(study)]
    assert front == ["A", "B"]  # C infeasible, D dominated by B
    pick = lambda e: tune_mod.choose(tune_mod.pareto_front(study), e).user_attrs["name"]  # noqa: E731
    assert pick(0.5) == "B" and pick(0.7) == "A" and pick(0.1) == "B"
    assert tune_mod.choose([], 0.5) is None
