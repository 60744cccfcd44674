"""Benchmark of one controller tick: all five Figure-2 blocks and the raw-layer converters.

No physics, no rendering: the controller subsystem alone, with its inputs fixed to a plausible
mid-task situation (arm moving near the home pose, pads pressed, a camera feature in view). A
tick is what a real controller does every control period:

1. the Simulator's step to the next control period: every block's periodic update at that time
   (goal judgement; hand command generator; the abstraction's phase-entry latch; the twist →
   joint-rate converter, which pulls the arm command generator, the abstraction and the phase
   parameter extractor through their cached outputs);
2. the command outputs the station reads: arm joint rates, finger targets, suction valves,
   camera enable.

Each tick advances the time and the state, so every cache is recomputed as in a run (except
what genuinely did not change: the phase parameters between phase changes).
The headline figures time the ticks as a run executes them: ``AdvanceTo`` 50 ms per call, as
``kitting/trial.py`` does, each tick's end stamped by the Simulator's monitor
(:func:`time_ticks_in_run`). The ``isolated`` figures make each tick its own ``AdvanceTo``
(:func:`time_ticks`): conservative, as each call also redetermines the witness functions
(about 1 µs per Python LeafSystem), which a run pays once per 50 ticks.
Run ``python -m drake_kitting.bench.tick`` for the figures (JSON on stdout).
"""

import argparse
import json
import statistics
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_kitting.config.phases import Phase, load_phase_library, make_task
from drake_kitting.controller.diagram import RAW_OUTPUTS, build_controller
from drake_kitting.robot import hand_geometry as hg

HOME = np.array([0.0, -1.8, 1.9, -1.67, -1.5708, 0.0])


def _diag(values) -> list[list[float]]:
    return [[float(values[r]) if r == c else 0.0 for c in range(6)] for r in range(6)]


def benchmark_phases() -> list[tuple[str, Phase]]:
    """The phases timed: every term of eqs. (1), (4), (5)-(7) active, and a vision phase."""
    all_terms = Phase(
        description="benchmark: every term on",
        reference="pick",
        offset=[0.0, 0.0, -0.02, 0.0, 0.0, 0.0],
        tool_point="finger_1_cup_large",
        r_d=[0.0, 0.0, -0.05, 0.0, 0.0, 0.0],
        K_fh=_diag([0.0, 0.0, 0.02, 0.0, 0.0, 0.0]),
        K_xa=_diag([8.0, 8.0, 0.0, 4.0, 4.0, 4.0]),
        is_hv=1,
        q_d=[0.0, 0.3] * 3,
        k_fd=[0.0, 0.5] * 3,
        k_ff=[0.0, -20.0] * 3,
        f_fng_ref=[0.001] * 3,
        suction=["finger_1_cup_large"],
        hold_vacuum=["finger_1_cup_large"],
        timeout=1e6,
    )
    vision = Phase(
        description="benchmark: visual feedback",
        reference="place",
        i_VFB=1,
        K_cam=_diag([5e-4, 5e-4, 0.0, 0.0, 0.0, 1.0]),
        K_xa=_diag([8.0, 8.0, 0.0, 0.0, 0.0, 4.0]),
        tool_point="pinch_centre",
        timeout=1e6,
    )
    typical = load_phase_library()["descend_to_part_large_cup"]
    typical.timeout = 1e6
    return [("all_terms", all_terms), ("vision", vision), ("typical", typical)]


def _fixed_inputs(controller, context) -> None:
    d = controller.diagram
    c = d.GetMyContextFromRoot(context)
    values = {
        "arm_position": HOME,
        "arm_velocity": np.array([0.05, -0.04, 0.06, 0.02, -0.03, 0.01]),
        "finger_position": np.array([0.0, 0.25] * 3),
        "finger_velocity": np.array([0.01, 0.2] * 3),
        "pad_readings": np.tile([0.0012, 0.01, -0.02], hg.NUM_CUPS)
        + np.linspace(0.0, 3e-4, 3 * hg.NUM_CUPS),
        "suction_pressure": np.full(hg.NUM_CUPS, 55.0),
        "camera_features": np.array([1.0, 4.0, -3.0, 0.02, 1.0]),
    }
    for name, v in values.items():
        d.GetInputPort(name).FixValue(c, v)
    pick = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.5, -0.25, 0.02])
    place = RigidTransform(RollPitchYaw(0.0, 0.0, -0.2), [0.45, 0.2, 0.03])
    grasp = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 0.01])
    mark = RigidTransform(RollPitchYaw(0.0, 0.0, -0.2), [0.47, 0.22, 0.03])
    feature = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 0.01])
    for name, X in (
        ("pick_pose", pick),
        ("place_pose", place),
        ("grasp_point", grasp),
        ("mark_pose", mark),
        ("feature_point", feature),
    ):
        d.GetInputPort(name).FixValue(c, AbstractValue.Make(X))


def _build(phase_index: int):
    name, phase = benchmark_phases()[phase_index]
    task = make_task(f"bench_{name}", [(name, phase)])
    builder = DiagramBuilder()
    controller = build_controller(builder, task)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    _fixed_inputs(controller, context)
    simulator.Initialize()
    return controller, diagram, simulator, context


def _stats(samples_s: list[float]) -> dict:
    us = sorted(s * 1e6 for s in samples_s)
    n = len(us)
    return {
        "median": statistics.median(us),
        "p10": us[int(0.10 * (n - 1))],
        "p90": us[int(0.90 * (n - 1))],
        "min": us[0],
        "mean": statistics.fmean(us),
    }


def time_ticks(phase_index: int, repeats: int, warmup: int = 200) -> list[float]:
    """Wall time [s] of each of ``repeats`` ticks (after ``warmup``) in benchmark phase k, as
    isolated calls: each tick its own ``Simulator.AdvanceTo`` by one control period (every
    block's periodic events at that time), then the command outputs the station reads.

    Conservative: each call also pays the Simulator's per-``AdvanceTo`` costs (its entry and
    exit, and the witness functions' redetermination, ~1 µs per Python LeafSystem), which a
    run advancing 50 ms per call pays once per 50 ticks (:func:`time_ticks_in_run`)."""
    controller, _, simulator, context = _build(phase_index)
    c = controller.diagram
    cc = c.GetMyContextFromRoot(context)
    outputs = [c.GetOutputPort(n) for n in RAW_OUTPUTS]
    dt = controller.config.control_period
    status = c.GetOutputPort("status")
    clock = time.perf_counter
    samples = []
    k0 = round(context.get_time() / dt)
    for k in range(warmup + repeats):
        t = (k0 + k + 1) * dt  # exactly the periodic events' times
        t0 = clock()
        simulator.AdvanceTo(t)
        for port in outputs:
            port.Eval(cc)
        t1 = clock()
        if k >= warmup:
            samples.append(t1 - t0)
    if status.Eval(cc)[0] != 0.0:
        raise RuntimeError("benchmark phase ended; its inputs no longer exercise the tick")
    return samples


def time_ticks_in_run(
    phase_index: int, repeats: int, warmup: int = 200, advance: float = 0.05
) -> list[float]:
    """Wall time [s] of each of ``repeats`` ticks (after ``warmup``) in benchmark phase k, as a
    run executes them: ``Simulator.AdvanceTo`` in steps of ``advance`` (``kitting/trial.py``
    advances 50 ms per call), each tick's end stamped by the Simulator's monitor, which first
    evaluates the command outputs the station reads. A sample is the time from one tick's
    stamp to the next: the Simulator's step (event collection, every block's periodic events,
    cache invalidation), the command outputs, and, once per ``advance``, the ``AdvanceTo``
    call's own costs."""
    controller, _, simulator, context = _build(phase_index)
    c = controller.diagram
    cc = c.GetMyContextFromRoot(context)
    evals = [c.GetOutputPort(n).Eval for n in RAW_OUTPUTS]
    dt = controller.config.control_period
    clock = time.perf_counter
    stamps: list[float] = []
    stamp = stamps.append

    def monitor(root_context):
        for port_eval in evals:
            port_eval(cc)
        stamp(clock())
        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    t_end = context.get_time() + (warmup + repeats + 1) * dt
    while context.get_time() < t_end - 0.5 * dt:
        simulator.AdvanceTo(min(context.get_time() + advance, t_end))
    simulator.clear_monitor()
    status = c.GetOutputPort("status").Eval(cc)
    if status[0] != 0.0:
        raise RuntimeError("benchmark phase ended; its inputs no longer exercise the tick")
    ticks = [b - a for a, b in zip(stamps[:-1], stamps[1:], strict=True)]
    return ticks[warmup : warmup + repeats]


def bench_controller_tick(repeats: int = 3000) -> dict:
    """Median and spread [µs] of one controller tick; see the module docstring.

    ``controller_tick_us_*``: the every-term phase (the costliest), ticks as a run executes
    them (:func:`time_ticks_in_run`); ``..._vision``: a visual-feedback phase;
    ``..._typical``: a contact phase of the shipped library (``descend_to_part_large_cup``:
    r_d, K_fh, K_xa, suction); ``controller_tick_us_isolated_*``: the every-term phase with
    each tick its own ``AdvanceTo`` (:func:`time_ticks`, conservative).
    """
    out: dict = {"repeats": int(repeats)}
    for key, k, timer in (
        ("controller_tick_us", 0, time_ticks_in_run),
        ("controller_tick_us_vision", 1, time_ticks_in_run),
        ("controller_tick_us_typical", 2, time_ticks_in_run),
        ("controller_tick_us_isolated", 0, time_ticks),
    ):
        for stat, value in _stats(timer(k, repeats)).items():
            out[f"{key}_{stat}"] = value
    return out


class _Probe(LeafSystem):
    """A Python block that does nothing but ``evals`` input evaluations in a periodic update."""

    def __init__(self, evals: int, period: float):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", 6)
        self._evals = int(evals)
        self.DeclareDiscreteState(6)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state):
        for _ in range(self._evals):
            self._u.Eval(context)


def framework_overhead(ticks: int = 2000, blocks: int = 10, evals: int = 5) -> dict:
    """What pydrake itself charges per tick, with no work done: [µs] per Python periodic
    update event (``blocks`` empty blocks) and per input-port ``Eval`` of a cached 6-vector
    (``evals`` per block), from ``ticks`` ticks of 1 ms advanced in one ``AdvanceTo``. The
    floor under any controller tick made of Python LeafSystems."""

    def tick_us(n_blocks: int, n_evals: int) -> float:
        builder = DiagramBuilder()
        source = builder.AddSystem(ConstantVectorSource(np.ones(6)))
        for _ in range(n_blocks):
            probe = builder.AddSystem(_Probe(n_evals, 0.001))
            builder.Connect(source.get_output_port(), probe.get_input_port())
        simulator = Simulator(builder.Build())
        simulator.Initialize()
        t0 = time.perf_counter()
        simulator.AdvanceTo(ticks * 0.001)
        return 1e6 * (time.perf_counter() - t0) / ticks

    empty = tick_us(blocks, 0)
    loaded = tick_us(blocks, evals)
    return {
        "framework_us_per_python_event": empty / blocks,
        "framework_us_per_input_eval": (loaded - empty) / (blocks * evals),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3000)
    parser.add_argument(
        "--overhead",
        action="store_true",
        help="also measure pydrake's own cost per Python event and per input Eval",
    )
    args = parser.parse_args(argv)
    from drake_kitting.bench.common import host_python_speed_us

    result = {"host_python_us": host_python_speed_us(), **bench_controller_tick(args.repeats)}
    if args.overhead:
        result.update(framework_overhead())
    print(json.dumps({k: round(v, 2) if isinstance(v, float) else v for k, v in result.items()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
