"""The sealed lips' hold (station/seal_hold.py): on by default, it keeps a held part where it
sealed, and the plant-only replay reproduces a run with it."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.framework import EventStatus

from drake_kitting.config.part import grasp_pose_in_part
from drake_kitting.config.scenario import load_scenario
from drake_kitting.kitting.experiments import PICK_ERROR_2, PLACE_ERROR_2
from drake_kitting.kitting.trial import TrialSpec, build_trial, run_trial
from drake_kitting.paths import ROOT
from drake_kitting.robot import hand_geometry as hg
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


def _lip_shear_in_transfer(scenario, time_limit=8.0):
    """The 10 cm case held by the large cup in its lift and transfer (its whole cycle run, or
    up to ``time_limit``): (the largest contact force on
    the part across the lip [N], the cups that hold, the cup's friction in the SceneGraph
    context after the trial)."""
    from pydrake.multibody.plant import CoulombFriction

    spec = TrialSpec(part="resin_case_10cm", scenario=scenario, time_limit=time_limit)
    trial = build_trial(spec)
    plant, station = trial.station.plant, trial.station
    sg = station.scene_graph
    cup = plant.GetBodyByName("finger_3_cup_large")
    (geometry,) = plant.GetCollisionGeometriesForBody(cup)
    names = trial.controller.task.phase_names
    seen = {}

    def monitor(root):
        phase = names[int(trial.controller.output("phase_id", root)[0])]
        if phase not in ("lift_large_cup", "approach_place_large_cup"):
            return EventStatus.DidNothing()
        pc = plant.GetMyContextFromRoot(root)
        results = plant.get_contact_results_output_port().Eval(pc)
        inspector = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(root)).inspector()
        R_WC = plant.EvalBodyPoseInWorld(pc, cup).rotation()
        for i in range(results.num_hydroelastic_contacts()):
            surface = results.hydroelastic_contact_info(i).contact_surface()
            if geometry in (surface.id_M(), surface.id_N()):
                f_C = R_WC.inverse() @ results.hydroelastic_contact_info(i).F_Ac_W().translational()
                seen["shear"] = max(seen.get("shear", 0.0), float(np.hypot(f_C[0], f_C[1])))
                seen["mu"] = (
                    inspector.GetProximityProperties(geometry)
                    .GetProperty("material", "coulomb_friction")
                    .dynamic_friction()
                )
        seen["holds"] = len(station.seal_hold.holds)
        return EventStatus.DidNothing()

    station.attach(trial.simulator, monitor)
    run_trial(spec, trial=trial)
    root = trial.simulator.get_context()
    after = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(root)).inspector()
    model = sg.model_inspector().GetProximityProperties(geometry)
    assert isinstance(model.GetProperty("material", "coulomb_friction"), CoulombFriction)
    return seen, after.GetProximityProperties(geometry), model


@pytest.mark.slow
def test_a_holding_cup_has_a_frictionless_lip_and_its_links_alone_hold():
    """``hold_replaces_friction``: while it holds, the cup's contact carries no shear (the
    links do); with friction in parallel (the default) the two fight: the contact's friction
    sits at about 7.6 N against the links. The cup's friction is its model's again once it
    lets go."""
    default = load_scenario()
    assert not default.suction.hold_replaces_friction
    replaced = dataclasses.replace(default.suction, hold_replaces_friction=True)
    held, after, model = _lip_shear_in_transfer(default.replace(suction=replaced))
    assert held["holds"] == 1 and held["mu"] == 0.0
    assert held["shear"] < 0.5, held  # 0.04 N measured (the patch's own tilt)
    friction = model.GetProperty("material", "coulomb_friction")
    restored = after.GetProperty("material", "coulomb_friction")
    assert restored.dynamic_friction() == friction.dynamic_friction() > 0.0
    fought, _, _ = _lip_shear_in_transfer(default, time_limit=2.2)
    assert fought["holds"] == 1 and fought["mu"] == friction.dynamic_friction()
    assert fought["shear"] > 3.0, fought  # 7.6 N measured


def _pinch_run(scenario, part: str, time_limit: float, pads=(0, 2)) -> tuple[np.ndarray, set]:
    """(the grasp point's move from the lift's start to the end of the transfer to the mark,
    relative to the midpoint of ``pads``' lip centres, in the first pad's lip frame [m, 3];
    every pad that held during the trial) for ``part``'s pinch."""
    spec = TrialSpec(
        part=part,
        pick_error=list(PICK_ERROR_2),
        place_error=list(PLACE_ERROR_2),
        scenario=scenario,
        time_limit=time_limit,
    )
    trial = build_trial(spec)
    plant, station = trial.station.plant, trial.station
    lips = [plant.GetFrameByName(f"{hg.cup_names()[k]}_lip") for k in pads]
    X_PG = grasp_pose_in_part(trial.part)
    names = trial.controller.task.phase_names
    seen: dict[str, np.ndarray] = {}
    held: set = set()

    def monitor(root):
        if station.seal_hold is not None:  # None without the hold (friction only)
            held.update(station.seal_hold.holds)
        phase = names[int(trial.controller.output("phase_id", root)[0])]
        if phase.startswith(("lift_pinch", "approach_guide_mark")):
            pc = plant.GetMyContextFromRoot(root)
            X_WL = [lip.CalcPoseInWorld(pc) for lip in lips]
            mid = 0.5 * (X_WL[0].translation() + X_WL[1].translation())
            p_WG = (station.part_pose(root) @ X_PG).translation()
            p = X_WL[0].rotation().inverse().multiply(p_WG - mid)
            seen.setdefault("first", p.copy())
            seen["last"] = p.copy()
        return EventStatus.DidNothing()

    station.attach(trial.simulator, monitor)
    run_trial(spec, trial=trial)
    return seen["last"] - seen["first"], held


@pytest.mark.slow
def test_a_2_pad_pinch_holds_its_part_and_a_3_finger_pinch_does_not():
    """Two facing pads pressing a part with their valves shut hold it as a sealed lip does: the
    peg's slide along its pads in the transfer (the 1 ms step's drift) is gone. What is left is
    across the lips (the pads' squeeze shared unevenly), not along them. The three pads of a
    3-finger pinch never hold (their links fought over the fingers' motion)."""
    moved, held = _pinch_run(load_scenario(), "plastic_peg", 2.6)
    free_moved, free_held = _pinch_run(load_scenario(FRICTION_ONLY), "plastic_peg", 2.6)
    assert not free_held and held == {0, 2}
    assert float(np.linalg.norm(free_moved[:2])) > 0.4e-3
    assert float(np.linalg.norm(moved[:2])) < 0.15e-3
    _, pcb_held = _pinch_run(load_scenario(), "pcb", 4.0)
    assert not pcb_held
