"""The physics floor of a kitting cycle: the plant alone, replayed along a recorded run.

A full cycle's real-time factor (issue 6) is bounded by what Drake's ``MultibodyPlant`` step
costs on its own: the SAP contact solve and the hydroelastic geometry queries, with no Python
system in the loop. To measure that bound along a real cycle, :func:`record_cycle` runs one
kitting trial and records, after every Simulator step, everything the plant reads from the
rest of the diagram (the arm's and the hand's desired states, the suction forces); then
:func:`replay` builds the plant and its SceneGraph alone (``build.add_plant``, the same models
and scenario), fixes those inputs step by step and times only ``Simulator.AdvanceTo``.

The replay reproduces the run's state (it checks the part's final pose, :data:`REPLAY_TOLERANCE`),
so ``rtf_plant_only`` is the real-time factor the cycle could reach if every other system cost
nothing. Run ``python -m drake_kitting.bench.plant [--part P] [--camera] [--variants]
[--approximations] [--runs N]`` (JSON on stdout).

``--variants`` prices each of issue 14's levers on its own (:data:`LEVERS`: the reference
physics of ``scenarios/reference.yaml`` with one physics field changed) on the same recorded
inputs; ``--approximations`` adds the ``similar`` and ``lagged`` approximations (which DESIGN.md
§4 records letting the pads tunnel). ``--runs N`` also times N whole kitting cycles (the same
trial as the recording) on every variant, interleaved so that the machine's load falls alike on
each, and reports their median real-time factor beside the replay's.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

import numpy as np
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.build import add_plant
from drake_kitting.station.idle_lock import IdleLock, IdleLockApplier
from drake_kitting.station.indexing import instance_actuator_indices
from drake_kitting.station.seal_hold import SealHoldApplier

#: Largest difference [m] between the part's final position in the run and in its replay.
REPLAY_TOLERANCE = 1e-6


def _copy_forces(forces) -> list:
    # The suction system reuses its force objects from step to step: copy the values.
    out = []
    for f in forces:
        g = ExternallyAppliedSpatialForce()
        g.body_index, g.p_BoBq_B, g.F_Bq_W = f.body_index, np.array(f.p_BoBq_B), f.F_Bq_W
        out.append(g)
    return out


def record_cycle(
    part: str = "resin_case_10cm",
    camera: bool = False,
    time_limit: float = 10.0,
    scenario=None,
):
    """Run one kitting cycle of ``part``; returns ``(record, trial, initial, steps)``: the trial
    record, the trial, the plant's initial ``(time, discrete state)`` and, per Simulator step,
    ``(time, arm desired state, hand desired state, spatial forces, joint locks, lip holds)``,
    the locks the idle-joint lock applied for the next step (``station/idle_lock.py``; None
    without it) and the sealed lips' hold (``station/seal_hold.py``, ``SealHoldApplier.state``).

    Without the camera the part's camera-free task is run (as ``drake-kitting bench`` does);
    ``time_limit`` cuts the cycle short (tests); ``scenario``: the world (default
    ``scenarios/default.yaml``)."""
    from drake_kitting.bench.common import bench_trial_spec
    from drake_kitting.kitting.trial import build_trial, run_trial

    spec = dataclasses.replace(bench_trial_spec(part, camera, time_limit), scenario=scenario)
    trial = build_trial(spec)
    plant = trial.station.plant
    arm, hand = plant.GetModelInstanceByName("ur5e"), plant.GetModelInstanceByName("hand")
    ports = (
        plant.get_desired_state_input_port(arm),
        plant.get_desired_state_input_port(hand),
        plant.get_applied_spatial_force_input_port(),
    )
    recorded = {int(p.get_index()) for p in ports}
    recorded.add(int(plant.get_geometry_query_input_port().get_index()))
    pc = plant.GetMyContextFromRoot(trial.context)
    for i in range(plant.num_input_ports()):
        port = plant.get_input_port(i)
        if i not in recorded and port.HasValue(pc):
            raise RuntimeError(f"plant input {port.get_name()} is connected but not recorded")
    steps: list = []
    initial: list = []
    applier = trial.station.idle_lock_applier
    joints = applier.joints if applier is not None else None
    hold = trial.station.seal_hold

    def monitor(root_context):
        c = plant.GetMyContextFromRoot(root_context)
        if not initial:
            initial.append((c.get_time(), c.get_discrete_state_vector().CopyToVector()))
        arm_x, hand_x, forces = (p.Eval(c) for p in ports)
        locks = tuple(j.is_locked(c) for j in joints) if joints is not None else None
        holds = hold.state() if hold is not None else ()
        steps.append(
            (c.get_time(), arm_x.copy(), hand_x.copy(), _copy_forces(forces), locks, holds)
        )
        return EventStatus.DidNothing()

    # The station's own between-step work (the lips' hold, the idle-joint locks) first, then
    # the recording.
    trial.station.attach(trial.simulator, monitor)
    record, trial = run_trial(spec, trial=trial)
    trial.simulator.clear_monitor()
    return record, trial, initial[0], steps


def replay(scenario, initial, steps) -> dict:
    """Replay ``steps`` (:func:`record_cycle`) on the plant and SceneGraph alone; returns the
    wall time of every ``AdvanceTo`` [s] and the plant's final context.

    The joint locks are those recorded (the run's); if the run had none and ``scenario`` locks
    idle joints, an ``idle_lock`` decides them in the replay from the recorded hand set-points
    (its finger command taken as the driver's set-point) and the replay's own geometry."""
    builder = DiagramBuilder()
    plant, scene_graph, arm, hand, _, _, seal_links = add_plant(builder, scenario)
    recorded_locks = steps[0][4] is not None
    idle = None
    if scenario.lock_idle_joints and not recorded_locks:
        finger_joints = [plant.GetJointByName(n, hand) for n in hg.finger_joint_names()]
        idle = builder.AddSystem(
            IdleLock(
                plant,
                scenario.time_step,
                (
                    [j.position_lower_limits()[0] for j in finger_joints],
                    [j.position_upper_limits()[0] for j in finger_joints],
                ),
            )
        )
        builder.Connect(scene_graph.get_query_output_port(), idle.GetInputPort("query_object"))
        builder.Connect(plant.get_state_output_port(hand), idle.GetInputPort("hand_state"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(context)
    t0, x0 = initial
    context.SetTime(t0)
    pc.SetDiscreteState(x0)
    arm_in = plant.get_desired_state_input_port(arm)
    hand_in = plant.get_desired_state_input_port(hand)
    force_in = plant.get_applied_spatial_force_input_port()
    joints = None
    if recorded_locks:
        hand_instance = plant.GetModelInstanceByName("hand")
        names = hg.pad_joint_names() + hg.finger_joint_names()
        joints = [plant.GetJointByName(n, hand_instance) for n in names]
    applier = None
    if idle is not None:
        applier = IdleLockApplier(plant, idle)
        ic = idle.GetMyMutableContextFromRoot(context)
        slots = instance_actuator_indices(plant, hand, hg.finger_joint_names())
        idle_desired = idle.GetInputPort("hand_desired_state")
        idle_command = idle.GetInputPort("finger_position_command")
        simulator.set_monitor(lambda c: (applier(c), EventStatus.DidNothing())[1])
    simulator.Initialize()
    clock, cpu_clock = time.perf_counter, time.process_time
    wall, cpu = [], []
    # The lips' hold as the run applied it (``station/seal_hold.py``).
    hold = None
    if seal_links:
        hold = SealHoldApplier(plant, hand, None, seal_links, scenario.suction, scene_graph)
        hold.reset(context)
    for (t, arm_x, hand_x, forces, locks, holds), (t_next, *_) in zip(
        steps[:-1], steps[1:], strict=True
    ):
        if t_next <= t:
            continue
        arm_in.FixValue(pc, arm_x)
        hand_in.FixValue(pc, hand_x)
        force_in.FixValue(pc, forces)
        if joints is not None:
            for joint, lock in zip(joints, locks, strict=True):
                if lock != joint.is_locked(pc):
                    (joint.Lock if lock else joint.Unlock)(pc)
        if hold is not None:
            hold.apply_state(context, holds)
        if idle is not None:
            idle_desired.FixValue(ic, hand_x)
            idle_command.FixValue(ic, hand_x[slots])
        a, c = clock(), cpu_clock()
        simulator.AdvanceTo(t_next)
        wall.append(clock() - a)
        cpu.append(cpu_clock() - c)
    return {"wall": wall, "cpu": cpu, "plant": plant, "plant_context": pc}


#: Issue 14's levers, each alone: physics fields set on the reference physics
#: (``scenarios/reference.yaml``). The first is the reference itself.
LEVERS = {
    "reference": {},
    "live output ports": {"sampled_output_ports": False},
    "time_step 2 ms": {"time_step": 0.002},
    "time_step 2 ms, live output ports": {"time_step": 0.002, "sampled_output_ports": False},
    "lock idle joints": {"lock_idle_joints": True},
    "all three: 2 ms, live ports, idle locks": {
        "time_step": 0.002,
        "sampled_output_ports": False,
        "lock_idle_joints": True,
    },
}
#: The other SAP-family approximations (``--approximations``).
APPROXIMATIONS = {
    "similar": {"discrete_contact_approximation": "similar"},
    "lagged": {"discrete_contact_approximation": "lagged"},
    "similar, 2 ms": {"time_step": 0.002, "discrete_contact_approximation": "similar"},
}


def reference_scenario():
    """``scenarios/reference.yaml``: the physics the levers are priced against."""
    from drake_kitting.config.scenario import load_scenario
    from drake_kitting.paths import SCENARIOS_DIR

    return load_scenario(SCENARIOS_DIR / "reference.yaml")


def _variant_scenario(scenario, fields: dict):
    """``scenario`` on the reference physics with ``fields`` changed."""
    from drake_kitting.bench.fidelity import physics_of, with_physics

    return with_physics(scenario, {**physics_of(reference_scenario()), **fields})


def _whole_run_rtf(part: str, camera: bool, scenario, time_limit: float) -> tuple[float, float]:
    from drake_kitting.bench.common import bench_trial_spec
    from drake_kitting.kitting.trial import build_trial, run_trial

    spec = dataclasses.replace(bench_trial_spec(part, camera, time_limit), scenario=scenario)
    trial = build_trial(spec)
    trial.station.attach(trial.simulator)
    c0 = time.process_time()
    record, trial = run_trial(spec, trial=trial)
    simulated = trial.context.get_time()
    return simulated / record.wall_time_s, simulated / (time.process_time() - c0)


def bench_plant_floor(
    part: str = "resin_case_10cm",
    camera: bool = False,
    time_limit: float = 10.0,
    variants: dict | None = None,
    runs: int = 0,
) -> dict:
    """One cycle of ``part``, then its plant-only replay: the real-time factors of both, the
    plant's step time, and the replay's agreement with the run (see the module docstring).

    ``variants``: name → physics fields set on the reference physics (:data:`LEVERS`) to replay
    the same recorded inputs on other plants as well; their ``rtf_plant_only`` is the cost of
    that physics along (nearly) the same motion (such a replay drifts from the run, so only its
    cost is reported). ``runs``: also time that many whole cycles on each variant and replay it
    that many times (interleaved), ``rtf_run`` and ``rtf_plant_only`` the medians; ``cpu_*``
    the same over this process's CPU time (steadier on a shared machine)."""
    record, trial, initial, steps = record_cycle(part, camera, time_limit)
    scenario = trial.station.scenario
    r = replay(scenario, initial, steps)
    p_run = trial.station.part_pose(trial.context).translation()
    replay_body = r["plant"].GetBodyByName(trial.station.part_bodies[0].name())
    p_replay = r["plant"].EvalBodyPoseInWorld(r["plant_context"], replay_body).translation()
    diff = float(np.max(np.abs(p_run - p_replay)))
    simulated = steps[-1][0] - initial[0]
    plant_wall = float(sum(r["wall"]))
    step_ms = [1e3 * w for w in r["wall"]]
    out = {
        "part": part,
        "camera": camera,
        "simulated_s": simulated,
        "success": bool(record.success),
        "rtf_run": simulated / record.wall_time_s,
        "rtf_plant_only": simulated / plant_wall,
        "plant_share_of_run": plant_wall / record.wall_time_s,
        "plant_step_ms_median": float(np.median(step_ms)),
        "plant_step_ms_p90": float(np.percentile(step_ms, 90)),
        "replay_part_position_diff_m": diff,
        "replay_faithful": diff <= REPLAY_TOLERANCE,
    }
    out["cpu_rtf_plant_only"] = simulated / sum(r["cpu"])
    worlds = {name: _variant_scenario(scenario, f) for name, f in (variants or {}).items()}
    # Every variant replayed ``max(1, runs)`` times, interleaved; medians.
    replays: dict = {name: [] for name in worlds}
    for _ in range(max(1, runs)):
        for name, world in worlds.items():
            v = replay(world, initial, steps)
            replays[name].append((simulated / sum(v["wall"]), simulated / sum(v["cpu"])))
    for name, values in replays.items():
        out.setdefault("variants", {})[name] = {
            "fields": variants[name],
            "rtf_plant_only": float(np.median([v[0] for v in values])),
            "cpu_rtf_plant_only": float(np.median([v[1] for v in values])),
        }
    rtfs: dict = {name: [] for name in worlds}
    for _ in range(runs):
        for name, world in worlds.items():
            rtfs[name].append(_whole_run_rtf(part, camera, world, time_limit))
    for name, values in rtfs.items():
        if values:
            v = out["variants"][name]
            v["rtf_run"] = float(np.median([x[0] for x in values]))
            v["cpu_rtf_run"] = float(np.median([x[1] for x in values]))
            v["rtf_run_all"] = [x[0] for x in values]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="resin_case_10cm")
    ap.add_argument("--camera", action="store_true", help="run the task that uses the camera")
    ap.add_argument(
        "--variants",
        action="store_true",
        help="also replay on each of issue 14's levers alone (LEVERS), on the reference physics",
    )
    ap.add_argument(
        "--approximations",
        action="store_true",
        help="also replay on the 'similar' and 'lagged' approximations",
    )
    ap.add_argument(
        "--runs",
        type=int,
        default=0,
        help="whole cycles to time on every variant as well (interleaved; default 0)",
    )
    args = ap.parse_args(argv)
    variants = {}
    if args.variants:
        variants.update(LEVERS)
    if args.approximations:
        variants.update(APPROXIMATIONS)
    try:
        result = bench_plant_floor(args.part, args.camera, variants=variants, runs=args.runs)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
