"""The controller subsystem: the five Figure-2 blocks by name, wired; a few ticks; what the tick
benchmark times (its figures are ``drake-kitting bench``'s; here, that it times the real thing)."""

import numpy as np
import pytest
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
        "camera_features": np.zeros(5),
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


def _spy_on_builds(monkeypatch) -> list:
    """What the tick benchmark builds: ``(phase index, (controller, diagram, simulator,
    context))`` per call of ``bench_tick._build``, inspected after the timing."""
    built = []
    real = bench_tick._build

    def spy(k):
        result = real(k)
        built.append((k, result))
        return result

    monkeypatch.setattr(bench_tick, "_build", spy)
    return built


def _check_ticked(built, k, ticks):
    """The timed diagram is the real controller (the five blocks), it made ``ticks`` control
    periods, and it is still in benchmark phase ``k`` (entered at 0, not ended)."""
    (k_built, (controller, _, _, context)) = built[-1]
    assert k_built == k
    assert set(BLOCKS) <= {s.get_name() for s in controller.diagram.GetSystems()}
    assert context.get_time() == pytest.approx(ticks * controller.config.control_period)
    name = bench_tick.benchmark_phases()[k][0]
    assert controller.phase_log(context) == [{"name": name, "t_start": 0.0, "t_end": None}]
    assert controller.output("status", context)[0] == RUNNING


def test_tick_benchmark_times_one_sample_per_tick_of_the_controller_in_its_phase(monkeypatch):
    built = _spy_on_builds(monkeypatch)
    samples = bench_tick.time_ticks(0, repeats=30, warmup=5)
    assert len(samples) == 30
    _check_ticked(built, 0, 5 + 30)  # one AdvanceTo per control period


def test_tick_benchmark_in_run_times_each_tick_of_long_advances(monkeypatch):
    built = _spy_on_builds(monkeypatch)
    samples = bench_tick.time_ticks_in_run(2, repeats=60, warmup=5, advance=0.01)
    assert len(samples) == 60
    _check_ticked(built, 2, 5 + 60 + 1)  # a sample spans two stamps: one tick more


def test_framework_overhead_divides_by_the_events_and_evals_it_makes(monkeypatch):
    """pydrake's per-call costs (``drake-kitting bench`` reports them) are a time over a count
    of calls: ``ticks`` × ``blocks`` periodic events in each of its two diagrams, the second's
    each making ``evals`` input Evals. Here those counts are the calls really made."""
    calls = []
    real = bench_tick._Probe._update

    def update(self, context, discrete_state):
        calls.append((self._evals, round(context.get_time() / 0.001)))
        return real(self, context, discrete_state)

    monkeypatch.setattr(bench_tick._Probe, "_update", update)
    r = bench_tick.framework_overhead(ticks=300, blocks=4, evals=5)
    assert set(r) == {"framework_us_per_python_event", "framework_us_per_input_eval"}
    for evals in (0, 5):
        ticks = sorted(t for e, t in calls if e == evals)
        assert ticks == sorted(list(range(300)) * 4)  # each block once per 1 ms tick, 0..299
    assert len(calls) == 2 * 300 * 4
