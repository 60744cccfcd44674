"""The abstract data layer as one Drake subsystem: Figure 2's five blocks and the converters.

:func:`build_controller` adds a ``Diagram`` named ``controller`` to a builder. Inside: the blocks
``phase_parameter_extractor``, ``abstraction``, ``arm_command_generator``,
``hand_command_generator``, ``goal_judgement`` and the raw-layer converters
``twist_to_joint_rates``, ``finger_targets``, ``suction_commands``, ``camera_enable``.

Input ports of the controller (names = the station's outputs they connect to):
``arm_position``, ``arm_velocity``, ``finger_position``, ``finger_velocity``, ``pad_readings``,
``suction_pressure``, ``camera_features`` and ``camera_plane`` (from the camera feature
extractor; the plane is optional, read only by phases with ``height_from_camera``), and the upper
system's ``pick_pose``, ``place_pose`` (abstract RigidTransform: the given part poses in world,
with their errors), ``grasp_point`` (abstract RigidTransform X_part,G), ``mark_pose`` (the
given pose of the place fixture's visual mark, with the place pose's error) and
``feature_point`` (X_part,F: where the camera aims on the part's taught visual feature,
``kitting/teach.py``; read only by the pick-side vision references).

Output ports (names = the station's inputs they drive): ``arm_joint_rate_command``,
``finger_position_command``, ``suction_command``, ``camera_enable`` (also the camera feature
extractor's ``enable``); and, for monitoring and logs: ``phase_id``, ``phase_start_time``,
``status``, ``task_end_time``, ``phase_start_times``, ``delta_x``, ``pose_error``, ``f_hnd``,
``delta_f_fng``, ``f_fng``, ``q_act``, ``v_arm_norm``, ``qdot_act_norm``, ``x_cmd``, ``q_cmd``,
``qdot_cmd``, ``hand_pose``, ``tool_pose``, ``suction_sealed``, ``camera_valid``.

Timing: every block updates at the control period, sampling the station's outputs at the tick.
The goal judgement decides first (an unrestricted update, which Drake applies before the
discrete ones), so a new phase's parameters reach the other blocks at the very tick it began.
The commands are held (state) until the next tick, so the station's step at tick k uses the
commands computed from tick k−1's measurements — one control period of latency, as on a real
controller (the paper's cycle is 2 ms).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_kitting.config.phases import Task
from drake_kitting.controller.abstraction import Abstraction
from drake_kitting.controller.arm_command_generator import ArmCommandGenerator
from drake_kitting.controller.converters import (
    CameraEnable,
    FingerTargets,
    SuctionCommands,
    TwistToJointRates,
)
from drake_kitting.controller.goal_judgement import GoalJudgement
from drake_kitting.controller.hand_command_generator import HandCommandGenerator
from drake_kitting.controller.parameters import ControllerConfig
from drake_kitting.controller.phase_parameter_extractor import PhaseParameterExtractor
from drake_kitting.robot.arm_model import RobotModel, make_controller_plant

#: Station outputs the controller reads (same names on both sides).
RAW_INPUTS = (
    "arm_position",
    "arm_velocity",
    "finger_position",
    "finger_velocity",
    "pad_readings",
    "suction_pressure",
)
#: Controller outputs that drive the station's inputs (same names on both sides).
RAW_OUTPUTS = (
    "arm_joint_rate_command",
    "finger_position_command",
    "suction_command",
    "camera_enable",
)
#: The upper system's inputs.
UPPER_INPUTS = ("pick_pose", "place_pose", "grasp_point", "mark_pose", "feature_point")


@dataclass
class Controller:
    """The built controller subsystem and handles to its blocks."""

    diagram: Diagram
    task: Task
    config: ControllerConfig
    phase_parameter_extractor: PhaseParameterExtractor
    abstraction: Abstraction
    arm_command_generator: ArmCommandGenerator
    hand_command_generator: HandCommandGenerator
    goal_judgement: GoalJudgement
    twist_to_joint_rates: TwistToJointRates
    finger_targets: FingerTargets
    suction_commands: SuctionCommands
    camera_enable: CameraEnable

    def output(self, name: str, root_context):
        """Evaluate controller output ``name`` in a root context."""
        port = self.diagram.GetOutputPort(name)
        return port.Eval(self.diagram.GetMyContextFromRoot(root_context))

    def phase_log(self, root_context) -> list[dict]:
        """``[{name, t_start, t_end}]`` of the phases reached so far (t_end None if running)."""
        starts = np.asarray(self.output("phase_start_times", root_context), dtype=float)
        end = float(self.output("task_end_time", root_context)[0])
        names = self.task.phase_names
        log = []
        for k, name in enumerate(names):
            if starts[k] < 0.0:
                break
            later = [s for s in starts[k + 1 :] if s >= 0.0]
            t_end = later[0] if later else (end if end >= 0.0 else None)
            log.append({"name": name, "t_start": float(starts[k]), "t_end": t_end})
        return log


def build_controller(
    builder: DiagramBuilder,
    task: Task,
    config: ControllerConfig | None = None,
    plant=None,
    name: str = "controller",
    initial_finger_position=None,
) -> Controller:
    """Add the controller subsystem for ``task`` to ``builder``; see the module docstring.

    ``plant``: the controller's kinematic model (default: :func:`make_controller_plant`).
    ``initial_finger_position``: the hand command before the first tick (by default the hand
    command generator starts from the measured finger angles at initialisation).
    """
    config = config or ControllerConfig()
    dt = config.control_period
    plant = plant if plant is not None else make_controller_plant()
    b = DiagramBuilder()

    def add(system, system_name):
        system.set_name(system_name)
        return b.AddSystem(system)

    extractor = add(PhaseParameterExtractor(task), "phase_parameter_extractor")
    abstraction = add(Abstraction(RobotModel(plant), config), "abstraction")
    arm = add(ArmCommandGenerator(), "arm_command_generator")
    hand = add(
        HandCommandGenerator(
            dt, config.finger_lower, config.finger_upper, initial_q=initial_finger_position
        ),
        "hand_command_generator",
    )
    goal = add(GoalJudgement(len(task.phases), dt), "goal_judgement")
    twist = add(
        TwistToJointRates(config, abstraction.robot_model.velocity_limit), "twist_to_joint_rates"
    )
    fingers = add(FingerTargets(config), "finger_targets")
    suction = add(SuctionCommands(), "suction_commands")
    camera = add(CameraEnable(), "camera_enable")

    def wire(src, out_name, dst, in_name=None):
        b.Connect(src.GetOutputPort(out_name), dst.GetInputPort(in_name or out_name))

    wire(goal, "phase_id", extractor)
    wire(goal, "status", extractor)
    for block in (abstraction, arm, hand, goal, suction, camera):
        wire(extractor, "phase_parameters", block)
    for block in (goal, hand, arm):
        wire(abstraction, "abstract_data", block)
    wire(hand, "qdot_cmd", arm)
    wire(goal, "phase_start_time", arm)
    wire(hand, "q_cmd", abstraction)
    b.Connect(hand.GetOutputPort("q_cmd"), fingers.get_input_port())
    wire(arm, "x_cmd", twist)
    wire(abstraction, "abstract_data", twist)

    for port in (*RAW_INPUTS, "camera_features", "camera_plane", *UPPER_INPUTS):
        b.ExportInput(abstraction.GetInputPort(port), port)

    b.ExportOutput(twist.GetOutputPort("arm_joint_rate_command"), "arm_joint_rate_command")
    b.ExportOutput(fingers.get_output_port(), "finger_position_command")
    b.ExportOutput(suction.GetOutputPort("suction_command"), "suction_command")
    b.ExportOutput(camera.GetOutputPort("camera_enable"), "camera_enable")
    for out in ("phase_id", "phase_start_time", "status", "task_end_time", "phase_start_times"):
        b.ExportOutput(goal.GetOutputPort(out), out)
    for out in (
        "delta_x",
        "pose_error",
        "f_hnd",
        "delta_f_fng",
        "f_fng",
        "q_act",
        "v_arm_norm",
        "qdot_act_norm",
        "hand_pose",
        "tool_pose",
        "suction_sealed",
        "camera_valid",
    ):
        b.ExportOutput(abstraction.GetOutputPort(out), out)
    b.ExportOutput(arm.GetOutputPort("x_cmd"), "x_cmd")
    b.ExportOutput(hand.GetOutputPort("q_cmd"), "q_cmd")
    b.ExportOutput(hand.GetOutputPort("qdot_cmd"), "qdot_cmd")

    diagram = b.Build()
    diagram.set_name(name)
    builder.AddSystem(diagram)
    return Controller(
        diagram=diagram,
        task=task,
        config=config,
        phase_parameter_extractor=extractor,
        abstraction=abstraction,
        arm_command_generator=arm,
        hand_command_generator=hand,
        goal_judgement=goal,
        twist_to_joint_rates=twist,
        finger_targets=fingers,
        suction_commands=suction,
        camera_enable=camera,
    )


def connect_to_station(builder: DiagramBuilder, controller: Controller, station, features=None):
    """Wire ``controller`` to a station diagram (and a camera feature extractor) by port name.

    ``station``: a Diagram with the raw-layer ports of ``station/build.py``. ``features``: the
    camera feature extractor (its ``camera_features`` output and ``enable`` input), or None, in
    which case the controller's ``camera_features`` input is left for the caller.
    """
    c = controller.diagram
    for name in RAW_INPUTS:
        builder.Connect(station.GetOutputPort(name), c.GetInputPort(name))
    for name in RAW_OUTPUTS:
        if station.HasInputPort(name):
            builder.Connect(c.GetOutputPort(name), station.GetInputPort(name))
    if features is not None:
        builder.Connect(
            features.GetOutputPort("camera_features"), c.GetInputPort("camera_features")
        )
        builder.Connect(c.GetOutputPort("camera_enable"), features.GetInputPort("enable"))
        if station.HasOutputPort("camera_image"):
            builder.Connect(
                station.GetOutputPort("camera_image"), features.GetInputPort("color_image")
            )
            connect_depth(builder, controller, station, features)


def connect_depth(builder: DiagramBuilder, controller: Controller, station, features) -> None:
    """The palm camera's depth image → the feature extractor's plane fit → the controller's
    ``camera_plane`` (read by the phases with ``height_from_camera``)."""
    builder.Connect(
        station.GetOutputPort("camera_depth_image"), features.GetInputPort("depth_image")
    )
    builder.Connect(
        features.GetOutputPort("camera_plane"), controller.diagram.GetInputPort("camera_plane")
    )
