"""The sealed lips' hold (station/seal_hold.py): on by default, it keeps a held part where it
sealed, and the plant-only replay reproduces a run with it."""

import numpy as np
import pytest
from pydrake.systems.framework import EventStatus

from drake_kitting.config.part import grasp_pose_in_part
from drake_kitting.config.scenario import load_scenario
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial
from drake_kitting.paths import ROOT
from drake_kitting.station.build import make_station

FRICTION_ONLY = ROOT / "scenarios" / "friction_only.yaml"


def test_the_hold_is_the_default_and_friction_only_only_removes_it():
    """The default world has the hold links; scenarios/friction_only.yaml is it without them."""
    default, friction = load_scenario(), load_scenario(FRICTION_ONLY)
    assert default.suction.hold_stiffness > 0.0
    # Six links per cup (six cups) and part (one).
    assert make_station(default, camera=False).plant.num_constraints() == 36
    assert friction.suction.hold_stiffness == 0.0
    assert make_station(friction, camera=False).plant.num_constraints() == 0
    assert friction.replace(suction=default.suction) == default


def _slide_in_cup(scenario) -> float:
    """The 1 cm part's slide in the small cup [m] from its lift to the end of the transfer over
    the guide mark (the grasp point's move across the cup's axis, in the cup's frame)."""
    spec = TrialSpec(
        part="resin_part_1cm",
        pick_error=list(PICK_ERROR_2),
        place_error=list(PLACE_ERROR_2),
        scenario=scenario,
        time_limit=2.6,
    )
    trial = build_trial(spec)
    plant, station = trial.station.plant, trial.station
    cup = plant.GetBodyByName("finger_3_cup_small")
    X_PG = grasp_pose_in_part(trial.part)
    names = trial.controller.task.phase_names
    seen: dict[str, np.ndarray] = {}

    def monitor(root):
        phase = names[int(trial.controller.output("phase_id", root)[0])]
        if phase in ("lift_small_cup", "approach_guide_mark"):
            X_WC = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(root), cup)
            p_CG = (X_WC.inverse() @ station.part_pose(root) @ X_PG).translation()
            seen.setdefault(phase, p_CG.copy())
            seen["last"] = p_CG.copy()
        return EventStatus.DidNothing()

    station.attach(trial.simulator, monitor)
    run_trial(spec, trial=trial)
    assert "approach_guide_mark" in seen
    return float(np.linalg.norm((seen["last"] - seen["lift_small_cup"])[:2]))


@pytest.mark.slow
def test_a_held_part_stays_where_it_sealed_with_the_hold_and_drifts_without():
    """Friction alone lets the part slide in the sealed cup during the transfer (the 1 ms step's
    drift, ~1.4 µm per mm travelled: 0.6 mm here); the hold keeps it within 0.1 mm."""
    free = _slide_in_cup(load_scenario(FRICTION_ONLY))
    held = _slide_in_cup(load_scenario())
    assert free > 0.4e-3  # 0.60 mm measured
    assert held < 0.1e-3  # 0.04 mm measured


@pytest.mark.slow
def test_plant_only_replay_reproduces_a_run_with_the_hold():
    """bench/plant.py records the hold's links per step and replays them: bit for bit."""
    from drake_kitting.bench import plant as bench_plant

    record, trial, initial, steps = bench_plant.record_cycle(
        "resin_part_1cm", camera=True, time_limit=1.8, scenario=load_scenario()
    )
    assert any(s[5] for s in steps), "the hold never began"
    r = bench_plant.replay(trial.station.scenario, initial, steps)
    body = r["plant"].GetBodyByName(trial.station.part_bodies[0].name())
    p_replay = r["plant"].EvalBodyPoseInWorld(r["plant_context"], body).translation()
    p_run = trial.station.part_pose(trial.context).translation()
    assert np.max(np.abs(p_run - p_replay)) <= bench_plant.REPLAY_TOLERANCE


def test_a_scripted_rig_solves_its_poses_with_the_hold_in_the_plant():
    """The hold's links are inactive until a cup seals: bench/scripted.py's IK (which adds the
    plant's active constraints) must not see them (it failed on every pose before)."""
    from drake_kitting.bench.scripted import hand_pose_ik

    station = make_station(load_scenario(), camera=False)
    plant = station.plant
    palm = plant.GetFrameByName("palm", plant.GetModelInstanceByName("hand"))
    q0 = load_scenario().arm.initial_position
    X_WP = plant.CalcRelativeTransform(plant.CreateDefaultContext(), plant.world_frame(), palm)
    q = hand_pose_ik(plant, palm, X_WP, q0)
    assert np.allclose(q, q0, atol=1e-3)
