"""A scripted rig around the station (tests, benchmark, demo): a hand frame moved through timed
waypoints, valve and finger schedules, logging. Not the paper's controller: see ``controller``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from drake_kitting.bench.scripted import ScriptedMotion, hand_pose_ik, rest_to_rest_path
from drake_kitting.config.scenario import Scenario, pose6
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.build import make_station

#: Single-finger suction with finger 3: its cups face down, fingers 1 and 2 stowed.
SUCTION_FINGERS = np.array([0.0, hg.FLEX_STOWED, 0.0, hg.FLEX_STOWED, 0.0, hg.FLEX_SUCTION])
#: Lip frame "down": the lip's z along world -z.
DOWN = RotationMatrix.MakeXRotation(np.pi)


@dataclass
class Rig:
    station: object
    diagram: object
    simulator: Simulator
    context: object
    logs: dict

    def log(self, name):
        return self.logs[name].FindLog(self.context)

    def port(self, name):
        d = self.station.diagram
        return d.GetOutputPort(name).Eval(d.GetMyContextFromRoot(self.context))

    def part_pose(self, k=0) -> RigidTransform:
        return self.station.part_pose(self.context, k)

    def frame_pose(self, name) -> RigidTransform:
        plant = self.station.plant
        pc = plant.GetMyContextFromRoot(self.context)
        return plant.CalcRelativeTransform(
            pc,
            plant.world_frame(),
            plant.GetFrameByName(name, plant.GetModelInstanceByName("hand")),
        )

    def advance(self, t):
        self.simulator.AdvanceTo(t)


def part_top_pose(scenario: Scenario, height: float, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    """World position of a point ``height`` above the pick-surface origin (plus an offset)."""
    return pose6(scenario.pick_surface_pose).multiply(np.array(offset) + [0, 0, height])


def build_rig(
    scenario: Scenario,
    frame_name: str,
    times,
    positions,
    rotation: RotationMatrix = DOWN,
    suction=((0.0, (0.0,) * 6),),
    fingers=None,
    camera_on: bool = False,
    with_camera: bool = False,
) -> Rig:
    """Station + a script moving hand frame ``frame_name`` through ``positions`` at ``times``."""
    fingers = fingers if fingers is not None else ((0.0, SUCTION_FINGERS),)
    q_fingers0 = np.asarray(fingers[0][1], dtype=float)
    scenario = scenario.replace(
        hand=type(scenario.hand)(
            initial_position=list(q_fingers0), velocity_limit=scenario.hand.velocity_limit
        )
    )
    station = make_station(scenario, camera=with_camera)
    plant = station.plant
    frame = plant.GetFrameByName(frame_name, plant.GetModelInstanceByName("hand"))
    poses = [RigidTransform(rotation, np.asarray(p, dtype=float)) for p in positions]
    # IK with the fingers at their initial targets (the plant's default positions).
    q0 = hand_pose_ik(plant, frame, poses[0], scenario.arm.initial_position)
    builder = DiagramBuilder()
    builder.AddSystem(station.diagram)
    script = builder.AddSystem(
        ScriptedMotion(
            plant,
            frame,
            rest_to_rest_path(times, poses),
            suction=suction,
            fingers=fingers,
            camera=((0.0, np.ones(1) if camera_on else np.zeros(1)),),
        )
    )
    d = station.diagram
    builder.Connect(d.GetOutputPort("arm_position"), script.GetInputPort("arm_position"))
    for name in ("arm_joint_rate_command", "suction_command", "finger_position_command"):
        builder.Connect(script.GetOutputPort(name), d.GetInputPort(name))
    if with_camera:
        builder.Connect(script.GetOutputPort("camera_enable"), d.GetInputPort("camera_enable"))
    logs = {}
    for name in ("pad_readings", "suction_pressure", "arm_position", "finger_position"):
        sink = builder.AddSystem(VectorLogSink(d.GetOutputPort(name).size(), 0.001))
        builder.Connect(d.GetOutputPort(name), sink.get_input_port())
        logs[name] = sink
    diagram = builder.Build()
    simulator = Simulator(diagram)
    station.attach(simulator)
    context = simulator.get_mutable_context()
    station.set_arm_position(context, q0)
    station.set_finger_position(context, q_fingers0)
    simulator.Initialize()
    return Rig(station, diagram, simulator, context, logs)
