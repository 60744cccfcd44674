"""The controller subsystem: the five Figure-2 blocks by name, wired; a few ticks; the benchmark."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_kitting.bench import tick as bench_tick
from drake_kitting.config.phases import Phase, make_task
from drake_kitting.controller.diagram import RAW_INPUTS, RAW_OUTPUTS, UPPER_INPUTS, build_controller
from drake_kitting.controller.parameters import RUNNING

BLOCKS = (
    "abstraction",
    "arm_command_generator",
    "hand_command_generator",
    "goal_judgement",
    "phase_parameter_extractor",
)
HOME = np.array([0.0, -1.8, 1.9, -1.67, -1.5708, 0.0])


def build(phases):
    builder = DiagramBuilder()
    controller = build_controller(builder, make_task("t", phases))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    c = controller.diagram
    cc = c.GetMyContextFromRoot(context)
    values = {
        "arm_position": HOME,
        "arm_velocity": np.zeros(6),
        "finger_position": np.array([0.0, -1.5708] * 3),
        "finger_velocity": np.zeros(6),
        "pad_readings": np.zeros(18),
        "suction_pressure": np.zeros(6),
        "camera_features": np.zeros(4),
    }
    for name, v in values.items():
        c.GetInputPort(name).FixValue(cc, v)
    pick = RigidTransform(RollPitchYaw(np.pi, 0, 0), [0.5, -0.25, 0.05])
    for name in UPPER_INPUTS:
        c.GetInputPort(name).FixValue(
            cc, AbstractValue.Make(pick if name != "grasp_point" else RigidTransform())
        )
    return controller, simulator, context


def test_the_five_blocks_are_named_and_the_raw_layer_ports_exposed():
    controller, _, _ = build([("a", Phase())])
    c = controller.diagram
    names = {s.get_name() for s in c.GetSystems()}
    assert set(BLOCKS) <= names
    assert {"twist_to_joint_rates", "finger_targets", "suction_commands", "camera_enable"} <= names
    for port in (*RAW_INPUTS, "camera_features", *UPPER_INPUTS):
        assert c.HasInputPort(port)
    for port in (*RAW_OUTPUTS, "phase_id", "status", "x_cmd", "q_cmd", "delta_x", "f_hnd"):
        assert c.HasOutputPort(port)
    dot = c.GetGraphvizString()
    for block in BLOCKS:
        assert block in dot


def test_a_task_runs_through_its_phases_and_commands_the_raw_layer():
    phases = [
        (
            "move",
            Phase(
                reference="pick",
                K_xa=[[5.0 if i == j else 0.0 for j in range(6)] for i in range(6)],
                tool_point="finger_3_cup_large",
                suction=["finger_3_cup_large"],
                min_duration=0.01,
                timeout=0.05,
            ),
        ),
    ]
    controller, sim, context = build(phases)
    sim.Initialize()
    sim.AdvanceTo(0.01)
    rates = controller.output("arm_joint_rate_command", context)
    x = controller.output("x_cmd", context)
    assert np.linalg.norm(x[0:3]) > 0.01  # the pick pose is far: the arm is told to go there
    assert np.linalg.norm(rates) > 0.0
    assert controller.output("suction_command", context).tolist() == [0, 0, 0, 0, 1, 0]
    assert controller.output("camera_enable", context)[0] == 0.0
    assert np.allclose(controller.output("finger_position_command", context), [0.0, -1.5708] * 3)
    assert controller.output("status", context)[0] == RUNNING
    sim.AdvanceTo(0.06)  # the arm never moves (fixed encoders): the phase times out
    log = controller.phase_log(context)
    assert [p["name"] for p in log] == ["move"] and log[0]["t_end"] is not None


def test_two_phases_at_rest_finish_one_after_the_other():
    controller, sim, context = build(
        [("a", Phase(min_duration=0.01)), ("b", Phase(min_duration=0.02))]
    )
    sim.Initialize()
    sim.AdvanceTo(0.05)
    log = controller.phase_log(context)
    assert [p["name"] for p in log] == ["a", "b"]
    assert abs(log[1]["t_start"] - 0.01) < 0.0015 and abs(log[1]["t_end"] - 0.03) < 0.0015


def test_tick_benchmark_runs_and_reports_its_figures():
    samples = bench_tick.time_ticks(0, repeats=30, warmup=5)
    assert len(samples) == 30 and all(s > 0 for s in samples)


def test_tick_benchmark_in_run_times_each_tick_of_long_advances():
    samples = bench_tick.time_ticks_in_run(0, repeats=60, warmup=5, advance=0.01)
    assert len(samples) == 60 and all(s > 0 for s in samples)


def test_framework_overhead_prices_python_events_and_input_evals():
    """pydrake's own per-call costs, the floor under the tick: a Python event and an input Eval
    each cost a measurable time (a Python call through pybind11 takes well over 0.1 µs)."""
    r = bench_tick.framework_overhead(ticks=300, blocks=4, evals=5)
    assert 0.1 < r["framework_us_per_python_event"] < 1000.0
    assert 0.1 < r["framework_us_per_input_eval"] < 1000.0
