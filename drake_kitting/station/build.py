"""Build the kitting station — the raw data layer — from a scenario, as one Drake ``Diagram``.

In the manner of Drake's ``examples/hardware_sim`` and the manipulation course's ``station.py``:
one function turns typed scenario data into a diagram with named, documented ports.

Raw-layer ports of the station (what a real cell offers its controller):

=============================  =====  ==========================================================
output                         size   meaning
=============================  =====  ==========================================================
``arm_position``               6      arm joint encoders [rad] (shoulder_pan … wrist_3)
``arm_velocity``               6      arm joint speeds [rad/s]
``finger_position``            6      finger encoders [rad], per finger (spread, flex)
``finger_velocity``            6      finger joint speeds [rad/s]
``pad_readings``               18     per cup (push-in m, tilt_x rad, tilt_y rad), sensor-imperfect
``suction_pressure``           6      measured vacuum per cup [kPa]
``camera_image``               image  palm camera RGBA, taken at the frame rate while enabled
``camera_frame_count``         1      frames taken so far (each one a render)
``camera_depth_image``         image  palm camera depths [m], rendered when read (the plane fit)
``ground_truth_body_poses``    list   **scoring only**: true poses of every body
``ground_truth_suction_seal``  6      **scoring only**: each cup's seal factor
``query_object``               —      SceneGraph queries (visualisation, tests)
=============================  =====  ==========================================================

=============================  =====  ==========================================================
input                          size   meaning
=============================  =====  ==========================================================
``arm_joint_rate_command``     6      commanded arm joint rates [rad/s]
``finger_position_command``    6      commanded finger joint targets [rad]
``suction_command``            6      valve per cup (> 0.5 = on), cups in ``cup_names()`` order
``camera_enable``              1      > 0.5: take frames (render) at the camera rate
=============================  =====  ==========================================================

``fix_default_inputs`` fixes unconnected inputs so that the arm holds still, the fingers hold their
initial targets, the valves are shut and the camera is off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pydrake.common.schema import Rotation, Transform
from pydrake.geometry import (
    CollisionFilterDeclaration,
    GeometrySet,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import (
    AddWeld,
    LoadModelDirectives,
    ModelDirective,
    ModelDirectives,
    Parser,
    ProcessModelDirectives,
)
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import MatrixGain

from drake_kitting.config.part import PartSpec, load_part
from drake_kitting.config.part_sdf import part_sdf
from drake_kitting.config.scenario import Scenario, pose6
from drake_kitting.paths import ARM_JOINT_NAMES, MODELS_DIR, register_package
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.arm_driver import ArmDriver
from drake_kitting.station.camera import CameraShutter, add_palm_camera
from drake_kitting.station.hand_driver import HandDriver
from drake_kitting.station.idle_lock import IdleLock, IdleLockApplier
from drake_kitting.station.indexing import instance_actuator_indices, instance_position_indices
from drake_kitting.station.pad_sensor import PadSensors
from drake_kitting.station.seal_hold import SealHoldApplier, add_seal_constraints
from drake_kitting.station.suction import SuctionCups

ARM_JOINTS = list(ARM_JOINT_NAMES)
#: The work cell's fixed scene: the arm, the hand on its flange, the conveyor, the place fixture
#: and the table, as Drake model directives.
CELL_DIRECTIVES = MODELS_DIR / "scene" / "cell.dmd.yaml"


def cell_directives(scenario: Scenario) -> ModelDirectives:
    """The scene's model directives: ``models/scene/cell.dmd.yaml`` followed by the welds of
    the conveyor's belt top and the fixture's seat corner at the scenario's poses (as Drake's
    ``examples/hardware_sim`` builds its directives from the scenario)."""

    def weld(child: str, pose) -> ModelDirective:
        rotation = Rotation()
        rotation.set_rpy_deg(pose[3:6])  # pose6's [x, y, z, roll, pitch, yaw] in degrees
        X_PC = Transform(translation=pose[0:3], rotation=rotation)
        return ModelDirective(add_weld=AddWeld(parent="world", child=child, X_PC=X_PC))

    fixed = LoadModelDirectives(str(CELL_DIRECTIVES))
    return ModelDirectives(
        directives=[
            *fixed.directives,
            weld("conveyor::belt_top", scenario.pick_surface_pose),
            weld("place_fixture::seat_corner", scenario.fixture_pose),
        ]
    )


@dataclass
class Station:
    """The built station diagram and handles to what is inside it."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: object
    scenario: Scenario
    parts: list[PartSpec]
    part_bodies: list
    arm_driver: ArmDriver
    hand_driver: HandDriver
    meshcat: Meshcat | None = None
    visualizer: MeshcatVisualizer | None = None
    #: The SceneGraph holding the renderer (a mirror of the plant's perception geometry; None
    #: without the camera).
    render_scene_graph: object = None
    #: The idle-joint lock's decision system and its applier (``idle_lock.py``; None unless the
    #: scenario's ``lock_idle_joints``).
    idle_lock: object = None
    idle_lock_applier: object = None
    #: The sealed lips' hold (``seal_hold.py``; None when the scenario has none).
    seal_hold: object = None

    def attach(self, simulator, monitor=None) -> None:
        """Make ``simulator`` (of a diagram holding this station) run what the station does
        between steps: apply the sealed lips' hold (``seal_hold.py``) and the idle-joint locks
        (``idle_lock.py``), each if the scenario has it. ``monitor``: another Simulator monitor
        to call after every step as well. Every simulator of a station must be attached (the
        hold's links are inert until then)."""
        hold, locks = self.seal_hold, self.idle_lock_applier
        if hold is not None:
            hold.reset_on_initialize()

        def on_step(root_context):
            if hold is not None:
                hold(root_context)
            if locks is not None:
                locks(root_context)
            if monitor is not None:
                return monitor(root_context)
            return EventStatus.DidNothing()

        if hold is not None or locks is not None or monitor is not None:
            simulator.set_monitor(on_step)

    def part_pose(self, context, k: int = 0) -> RigidTransform:
        """Ground truth for scoring: the true pose of part k in world."""
        plant_context = self.plant.GetMyContextFromRoot(context)
        return self.plant.EvalBodyPoseInWorld(plant_context, self.part_bodies[k])

    def set_arm_position(self, context, q) -> None:
        """Put the arm at rest at ``q`` (plant state and driver target together)."""
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        arm = self.plant.GetModelInstanceByName("ur5e")
        self.plant.SetPositions(plant_context, arm, q)
        self.plant.SetVelocities(plant_context, arm, np.zeros(6))
        self.arm_driver.set_position(self.arm_driver.GetMyMutableContextFromRoot(context), q)

    def set_finger_position(self, context, q) -> None:
        """Put the fingers at rest at ``q`` (per finger spread, flex) with undeflected pads."""
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        hand = self.plant.GetModelInstanceByName("hand")
        x = self.plant.GetPositions(plant_context, hand)
        x[instance_position_indices(self.plant, hand, hg.finger_joint_names())] = q
        self.plant.SetPositions(plant_context, hand, x)
        self.plant.SetVelocities(plant_context, hand, np.zeros(self.plant.num_velocities(hand)))
        self.hand_driver.set_position(self.hand_driver.GetMyMutableContextFromRoot(context), q)


def _add_parts(plant: MultibodyPlant, parser: Parser, scenario: Scenario):
    specs, bodies = [], []
    for placement in scenario.parts:
        spec = load_part(placement.part)
        sdf = part_sdf(spec)
        if len(scenario.parts) > 1:
            parser.SetAutoRenaming(True)
        (instance,) = parser.AddModelsFromString(sdf, "sdf")
        body = plant.GetBodyByName(spec.name, instance)
        specs.append(spec)
        bodies.append(body)
    return specs, bodies


def _filter_unreachable_pairs(plant, scene_graph, arm, hand, scene, part_bodies) -> None:
    """Exclude collision pairs that cannot touch, so that neither the broadphase's candidates
    nor the narrowphase see them (Drake filters them before any geometry query).

    * hand ↔ arm: over the finger joints' whole range (spread and flex at every pair of limits)
      no hand geometry comes closer than 6 mm to an arm link (the palm is welded to the flange,
      which Drake already filters); yet the stowed fingers' bounding boxes overlap the wrist's,
      8–18 candidate pairs every step.
    * arm ↔ scene (conveyor, fixture, table) and arm ↔ parts: the arm's links stay ≥ 0.1 m
      above the hand's work (the hand and the part it holds hang below the flange), so only the
      hand and the parts can touch the scene and each other.
    """

    def geometries(instances=(), bodies=()):
        ids = []
        for instance in instances:
            for index in plant.GetBodyIndices(instance):
                ids += plant.GetCollisionGeometriesForBody(plant.get_body(index))
        for body in bodies:
            ids += plant.GetCollisionGeometriesForBody(body)
        return GeometrySet(ids)

    arm_set = geometries([arm])
    others = geometries([hand, *scene], part_bodies)
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(arm_set, others)
    )


def add_plant(builder: DiagramBuilder, scenario: Scenario):
    """Add the station's physics to ``builder``: the ``MultibodyPlant`` (discrete at the
    scenario's time step, SAP-family contact, hydroelastic with fallback) and its SceneGraph,
    with the arm, the hand, the scene and the scenario's parts at their true poses.

    Returns ``(plant, scene_graph, arm, hand, part_specs, part_bodies, seal_links)``, the last
    the sealed lips' hold links (``seal_hold.py``; empty when the scenario has no hold).
    ``make_station`` wires the raw layer around it; ``bench_plant`` replays a cycle on it alone.
    """
    config = MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation=scenario.discrete_contact_approximation,
        contact_model="hydroelastic_with_fallback",
        use_sampled_output_ports=scenario.sampled_output_ports,
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.set_name("plant")
    parser = Parser(plant)
    register_package(parser)
    infos = ProcessModelDirectives(cell_directives(scenario), parser)
    arm, hand, conveyor, fixture, table = (info.model_instance for info in infos)
    specs, bodies = _add_parts(plant, parser, scenario)
    # The arm's and hand's own controllers compensate their weight (as a UR's does).
    plant.set_gravity_enabled(arm, False)
    plant.set_gravity_enabled(hand, False)
    seal_links = {}
    if scenario.suction.hold_stiffness > 0.0:
        seal_links = add_seal_constraints(plant, hand, bodies, scenario.suction)
    plant.Finalize()
    _filter_unreachable_pairs(plant, scene_graph, arm, hand, [conveyor, fixture, table], bodies)

    X_WS = pose6(scenario.pick_surface_pose)
    for placement, body in zip(scenario.parts, bodies, strict=True):
        plant.SetDefaultFloatingBaseBodyPose(body, X_WS @ pose6(placement.pose))
    plant.SetDefaultPositions(arm, scenario.arm.initial_position)
    q_hand = np.zeros(plant.num_positions(hand))
    q_hand[instance_position_indices(plant, hand, hg.finger_joint_names())] = (
        scenario.hand.initial_position
    )
    plant.SetDefaultPositions(hand, q_hand)

    return plant, scene_graph, arm, hand, specs, bodies, seal_links


def pad_sensor_config(scenario: Scenario):
    """The pad sensors' configuration as built: the scenario's, with the FIFO shortened by one
    plant step when the plant's output ports are live (``sampled_output_ports: false``).

    With sampled ports the plant's step is an unrestricted update, which Drake's Simulator does
    before every discrete update: the sensors sampling at time t read the state of t + dt. With
    live ports the plant's step is a discrete update like theirs, and they read the state of t,
    one step older. The FIFO is shortened by that step so that the readings lag the pads as
    they did (and as the controller was tuned on)."""
    c = scenario.pad_sensor
    if scenario.sampled_output_ports:
        return c
    shift = round(scenario.time_step / c.period) * c.period
    return replace(c, latency=max(0.0, c.latency - shift))


def make_station(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    camera: bool = True,
) -> Station:
    """Build the station diagram for ``scenario``; see the module docstring for its ports.

    ``meshcat``: visualise in this Meshcat (None: no visualisation). ``camera``: add the palm
    RgbdSensor and its renderer (tests of pure mechanics may leave it out).
    """
    builder = DiagramBuilder()
    plant, scene_graph, arm, hand, specs, bodies, seal_links = add_plant(builder, scenario)

    dt = scenario.time_step
    # Arm: joint-rate command → desired state of its PD actuators.
    arm_joints = [plant.GetJointByName(n, arm) for n in ARM_JOINTS]
    arm_driver = builder.AddSystem(
        ArmDriver(
            scenario.arm,
            [j.position_lower_limits()[0] for j in arm_joints],
            [j.position_upper_limits()[0] for j in arm_joints],
            dt,
        )
    )
    arm_driver.set_name("arm_driver")
    assert list(instance_actuator_indices(plant, arm, ARM_JOINTS)) == list(range(6))
    builder.Connect(
        arm_driver.GetOutputPort("desired_state"), plant.get_desired_state_input_port(arm)
    )

    # Hand: finger targets → desired state of its PD actuators (pads held at zero).
    finger_joints = [plant.GetJointByName(n, hand) for n in hg.finger_joint_names()]
    hand_driver = builder.AddSystem(
        HandDriver(
            instance_actuator_indices(plant, hand, hg.finger_joint_names()),
            plant.num_actuated_dofs(hand),
            scenario.hand.initial_position,
            [j.position_lower_limits()[0] for j in finger_joints],
            [j.position_upper_limits()[0] for j in finger_joints],
            scenario.hand.velocity_limit,
            dt,
        )
    )
    hand_driver.set_name("hand_driver")
    builder.Connect(
        hand_driver.GetOutputPort("desired_state"), plant.get_desired_state_input_port(hand)
    )

    # Suction cups.
    suction = builder.AddSystem(SuctionCups(plant, scenario.suction, bodies, dt))
    suction.set_name("suction_cups")
    builder.Connect(plant.get_body_poses_output_port(), suction.GetInputPort("body_poses"))
    builder.Connect(scene_graph.get_query_output_port(), suction.GetInputPort("query_object"))
    builder.Connect(
        suction.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port()
    )

    # Pad sensors.
    pads = builder.AddSystem(PadSensors(plant, pad_sensor_config(scenario), scenario.seed))
    pads.set_name("pad_sensors")
    builder.Connect(plant.get_state_output_port(hand), pads.GetInputPort("hand_state"))

    # Encoders: the arm's and fingers' joint positions and velocities, selected out of the
    # plant's state by Drake's selector matrix (rows [q_s; v_s], one 1 per row).
    def encoders(instance, names, name):
        joints = [plant.GetJointByName(n, instance).index() for n in names]
        S = plant.MakeStateSelectorMatrix(joints)
        for kind, rows in (("position", S[: len(joints)]), ("velocity", S[len(joints) :])):
            gain = builder.AddNamedSystem(f"{name}_{kind}_encoder", MatrixGain(rows))
            builder.Connect(plant.get_state_output_port(), gain.get_input_port())
            builder.ExportOutput(gain.get_output_port(), f"{name}_{kind}")

    encoders(arm, ARM_JOINTS, "arm")
    encoders(hand, hg.finger_joint_names(), "finger")
    builder.ExportOutput(pads.GetOutputPort("pad_readings"), "pad_readings")
    builder.ExportOutput(suction.GetOutputPort("suction_pressure"), "suction_pressure")

    # Inputs.
    inputs = {
        "arm_joint_rate_command": arm_driver.GetInputPort("arm_joint_rate_command"),
        "finger_position_command": hand_driver.GetInputPort("finger_position_command"),
        "suction_command": suction.GetInputPort("suction_command"),
    }
    render_scene_graph = None
    if camera:
        sensor, render_scene_graph = add_palm_camera(builder, plant, scene_graph, scenario.camera)
        shutter = builder.AddSystem(CameraShutter(scenario.camera))
        shutter.set_name("camera_shutter")
        builder.Connect(sensor.color_image_output_port(), shutter.GetInputPort("color_image"))
        builder.ExportOutput(shutter.GetOutputPort("camera_image"), "camera_image")
        builder.ExportOutput(shutter.GetOutputPort("camera_frame_count"), "camera_frame_count")
        # Rendered when evaluated (the feature extractor's plane fit, at its frame's instant).
        builder.ExportOutput(sensor.depth_image_32F_output_port(), "camera_depth_image")
        inputs["camera_enable"] = shutter.GetInputPort("camera_enable")
    for name, port in inputs.items():
        builder.ExportInput(port, name)

    idle_lock = applier = None
    if scenario.lock_idle_joints:
        idle_lock = builder.AddSystem(
            IdleLock(
                plant,
                dt,
                (
                    [j.position_lower_limits()[0] for j in finger_joints],
                    [j.position_upper_limits()[0] for j in finger_joints],
                ),
            )
        )
        idle_lock.set_name("idle_lock")
        builder.Connect(scene_graph.get_query_output_port(), idle_lock.GetInputPort("query_object"))
        builder.Connect(plant.get_state_output_port(hand), idle_lock.GetInputPort("hand_state"))
        builder.Connect(
            hand_driver.GetOutputPort("desired_state"),
            idle_lock.GetInputPort("hand_desired_state"),
        )
        builder.ConnectInput(
            "finger_position_command", idle_lock.GetInputPort("finger_position_command")
        )
        applier = IdleLockApplier(plant, idle_lock)
    seal_hold = None
    if seal_links:
        seal_hold = SealHoldApplier(plant, hand, suction, seal_links, scenario.suction, scene_graph)

    builder.ExportOutput(plant.get_body_poses_output_port(), "ground_truth_body_poses")
    builder.ExportOutput(suction.GetOutputPort("suction_seal"), "ground_truth_suction_seal")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration)
        )
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(
        diagram=diagram,
        plant=plant,
        scene_graph=scene_graph,
        scenario=scenario,
        parts=specs,
        part_bodies=bodies,
        arm_driver=arm_driver,
        hand_driver=hand_driver,
        meshcat=meshcat,
        visualizer=visualizer,
        render_scene_graph=render_scene_graph,
        idle_lock=idle_lock,
        idle_lock_applier=applier,
        seal_hold=seal_hold,
    )


def fix_default_inputs(station: Station, context) -> None:
    """Fix every unconnected station input of a root context to its resting default."""
    s = station.scenario
    defaults = {
        "arm_joint_rate_command": np.zeros(6),
        "finger_position_command": np.asarray(s.hand.initial_position, dtype=float),
        "suction_command": np.zeros(hg.NUM_CUPS),
        "camera_enable": np.zeros(1),
    }
    d = station.diagram
    for name, value in defaults.items():
        if d.HasInputPort(name):
            d.GetInputPort(name).FixValue(d.GetMyContextFromRoot(context), value)
