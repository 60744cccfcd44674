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
nothing. Run ``python -m drake_kitting.bench.plant [--part P] [--camera] [--variants]``
(JSON on stdout); ``--variants`` also prices other physics (a 2 ms step, the ``similar`` and
``lagged`` approximations) on the same recorded inputs.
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

from drake_kitting.station.build import add_plant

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


def record_cycle(part: str = "resin_case_10cm", camera: bool = False, time_limit: float = 10.0):
    """Run one kitting cycle of ``part``; returns ``(record, trial, initial, steps)``: the trial
    record, the trial, the plant's initial ``(time, discrete state)`` and, per Simulator step,
    ``(time, arm desired state, hand desired state, spatial forces)``.

    Without the camera the part's camera-free task is run (as ``drake-kitting bench`` does);
    ``time_limit`` cuts the cycle short (tests)."""
    from drake_kitting.bench.common import bench_trial_spec
    from drake_kitting.kitting.trial import build_trial, run_trial

    spec = bench_trial_spec(part, camera, time_limit)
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

    def monitor(root_context):
        c = plant.GetMyContextFromRoot(root_context)
        if not initial:
            initial.append((c.get_time(), c.get_discrete_state_vector().CopyToVector()))
        arm_x, hand_x, forces = (p.Eval(c) for p in ports)
        steps.append((c.get_time(), arm_x.copy(), hand_x.copy(), _copy_forces(forces)))
        return EventStatus.DidNothing()

    trial.simulator.set_monitor(monitor)
    record, trial = run_trial(spec, trial=trial)
    trial.simulator.clear_monitor()
    return record, trial, initial[0], steps


def replay(scenario, initial, steps) -> dict:
    """Replay ``steps`` (:func:`record_cycle`) on the plant and SceneGraph alone; returns the
    wall time of every ``AdvanceTo`` [s] and the plant's final context."""
    builder = DiagramBuilder()
    plant, _, arm, hand, _, _ = add_plant(builder, scenario)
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
    simulator.Initialize()
    clock = time.perf_counter
    wall = []
    for (t, arm_x, hand_x, forces), (t_next, *_) in zip(steps[:-1], steps[1:], strict=True):
        if t_next <= t:
            continue
        arm_in.FixValue(pc, arm_x)
        hand_in.FixValue(pc, hand_x)
        force_in.FixValue(pc, forces)
        a = clock()
        simulator.AdvanceTo(t_next)
        wall.append(clock() - a)
    return {"wall": wall, "plant": plant, "plant_context": pc}


def bench_plant_floor(
    part: str = "resin_case_10cm",
    camera: bool = False,
    time_limit: float = 10.0,
    variants: dict | None = None,
) -> dict:
    """One cycle of ``part``, then its plant-only replay: the real-time factors of both, the
    plant's step time, and the replay's agreement with the run (see the module docstring).

    ``variants``: name → scenario fields (e.g. ``{"2 ms": {"time_step": 0.002}}``) to replay
    the same recorded inputs on other plants as well; their ``rtf_plant_only`` is the cost of
    that physics along (nearly) the same motion (such a replay drifts from the run, so only its
    cost is reported)."""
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
    for name, fields in (variants or {}).items():
        wall = replay(dataclasses.replace(scenario, **fields), initial, steps)["wall"]
        out.setdefault("variants", {})[name] = {
            "fields": fields,
            "rtf_plant_only": simulated / sum(wall),
        }
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="resin_case_10cm")
    ap.add_argument("--camera", action="store_true", help="run the task that uses the camera")
    ap.add_argument(
        "--variants",
        action="store_true",
        help="also replay on a 2 ms plant and on the 'similar' and 'lagged' approximations",
    )
    args = ap.parse_args(argv)
    variants = None
    if args.variants:
        variants = {
            "time_step 2 ms": {"time_step": 0.002},
            "similar": {"discrete_contact_approximation": "similar"},
            "lagged": {"discrete_contact_approximation": "lagged"},
            "similar, 2 ms": {"time_step": 0.002, "discrete_contact_approximation": "similar"},
        }
    try:
        result = bench_plant_floor(args.part, args.camera, variants=variants)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
