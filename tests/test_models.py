"""The SDFormat models (arm, hand, conveyor, place fixture) against their specifications.

Real Drake: every model is parsed into a MultibodyPlant through ``package://drake_kitting/...``.
The arm is checked against the published UR5e DH forward kinematics, the hand against
``drake_kitting.robot.hand_geometry`` (the single source of its numbers and frames), the scene
models against their stated dimensions. Two short simulations at the station's 1 ms SAP step check
that the PD-held hand (gravity on) is quiet and that the arm tracks a moving desired state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.geometry import Box, Cylinder
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import LoadModelDirectives, Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    AddMultibodyPlantSceneGraph,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import JointIndex, PrismaticJoint, RevoluteJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_kitting import paths
from drake_kitting.paths import register_package
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.station.build import CELL_DIRECTIVES

#: The files of the work cell's models by name, as the station loads them (CELL_DIRECTIVES).
CELL_MODEL_URLS = {
    d.add_model.name: d.add_model.file
    for d in LoadModelDirectives(str(CELL_DIRECTIVES)).directives
    if d.add_model is not None
}
UR5E_URL = CELL_MODEL_URLS["ur5e"]
HAND_URL = CELL_MODEL_URLS["hand"]
CONVEYOR_URL = CELL_MODEL_URLS["conveyor"]
FIXTURE_URL = CELL_MODEL_URLS["place_fixture"]

# Published UR5e (standard DH) parameters.
DH_D = np.array([0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996])
DH_A = np.array([0.0, -0.425, -0.3922, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0])
UR5E_MASS = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
UR5E_COM = [
    (0.0, -0.02561, 0.00193),
    (0.2125, 0.0, 0.11336),
    (0.15, 0.0, 0.0265),
    (0.0, -0.0018, 0.01634),
    (0.0, 0.0018, 0.01634),
    (0.0, 0.0, -0.001159),
]
UR5E_LINKS = [
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
]
UR5E_JOINTS = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
]
UR5E_EFFORT = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
UR5E_POS_LIMIT = [2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi]
# A typical working posture: tool pointing down in front of the robot.
Q_WORK = np.array([0.0, -1.9, 1.9, -1.571, -1.571, 0.0])


# ---------------------------------------------------------------------------------------- helpers
def _plant(urls, *, scene_graph=True, time_step=0.0):
    """Parse ``urls`` into a (not yet finalized) plant; returns (builder, plant, sg, instances)."""
    builder = DiagramBuilder()
    if scene_graph:
        plant, sg = AddMultibodyPlantSceneGraph(builder, time_step)
    else:
        plant, sg = builder.AddSystem(MultibodyPlant(time_step)), None
    parser = Parser(plant)
    register_package(parser)
    instances = [parser.AddModels(url=u)[0] for u in urls]
    return builder, plant, sg, instances


def _model_joints(plant, instance):
    """The model's own 1-DOF joints, in the order they were added (i.e. the SDFormat order)."""
    out = []
    for j in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(j))
        if joint.model_instance() == instance and joint.num_velocities() == 1:
            out.append(joint)
    return out


def _dh_fk(q):
    """Standard DH forward kinematics: prod_i Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
    T = np.eye(4)
    for qi, d, a, al in zip(q, DH_D, DH_A, DH_ALPHA, strict=True):
        ct, st, ca, sa = math.cos(qi), math.sin(qi), math.cos(al), math.sin(al)
        T = T @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return T


def _set_joint_positions(plant, context, joints, values):
    q = plant.GetPositions(context)
    for joint, value in zip(joints, values, strict=True):
        q[joint.position_start()] = value
    plant.SetPositions(context, q)


def _pose_in(plant, context, frame, base):
    return plant.GetFrameByName(frame).CalcPose(context, plant.GetFrameByName(base))


def _friction(sg, geometry_id):
    props = sg.model_inspector().GetProximityProperties(geometry_id)
    f = props.GetProperty("material", "coulomb_friction")
    return f.static_friction(), f.dynamic_friction()


def _box_extent_in(sg, geometry_id):
    """(lo, hi) corners of a box geometry that is axis-aligned with its frame."""
    insp = sg.model_inspector()
    shape = insp.GetShape(geometry_id)
    assert isinstance(shape, Box)
    X = insp.GetPoseInFrame(geometry_id)
    np.testing.assert_allclose(X.rotation().matrix(), np.eye(3), atol=1e-12)
    half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
    return X.translation() - half, X.translation() + half


# ------------------------------------------------------------------------------------------ parse
@pytest.mark.parametrize(
    "url, model_name, weld_frame",
    [
        (UR5E_URL, "ur5e", "base_link"),
        (HAND_URL, "hand", "palm_mount"),
        (CONVEYOR_URL, "conveyor", "belt_top"),
        (FIXTURE_URL, "place_fixture", "seat_corner"),
    ],
)
def test_each_model_parses_and_welds(url, model_name, weld_frame):
    _, plant, sg, (instance,) = _plant([url], time_step=0.001)
    assert plant.GetModelInstanceName(instance) == model_name
    X_WF = RigidTransform(RollPitchYaw(0.0, 0.026, 0.3), [0.4, -0.2, 0.1])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(weld_frame, instance), X_WF)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    X = plant.GetFrameByName(weld_frame, instance).CalcPoseInWorld(context)
    assert X.IsNearlyEqualTo(X_WF, 1e-12)
    # Every body of the model carries geometry (visual at least).
    for b in plant.GetBodyIndices(instance):
        body = plant.get_body(b)
        assert plant.GetVisualGeometriesForBody(body), body.name()


def test_kinematic_model_is_the_stations():
    """The controller's kinematic model (``paths.ARM_URL``/``HAND_URL``, ``robot/arm_model.py``)
    parses the arm and hand files the station's scene loads."""
    assert (paths.ARM_URL, paths.HAND_URL) == (UR5E_URL, HAND_URL)


# ------------------------------------------------------------------------------------------- UR5e
@pytest.fixture(scope="module")
def ur5e():
    _, plant, _, (arm,) = _plant([UR5E_URL], scene_graph=False)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.Finalize()
    return plant, arm


def test_ur5e_tool0_matches_dh_forward_kinematics(ur5e):
    plant, arm = ur5e
    context = plant.CreateDefaultContext()
    joints = [plant.GetJointByName(n) for n in UR5E_JOINTS]
    rng = np.random.default_rng(7)
    configs = [np.zeros(6), Q_WORK] + [rng.uniform(-math.pi, math.pi, 6) for _ in range(20)]
    for q in configs:
        _set_joint_positions(plant, context, joints, q)
        X = plant.GetFrameByName("tool0").CalcPoseInWorld(context).GetAsMatrix4()
        np.testing.assert_allclose(X, _dh_fk(q), atol=1e-9, rtol=0)
    # Known value at q = 0: the arm stretched along -x, flange looking along -y.
    np.testing.assert_allclose(_dh_fk(np.zeros(6))[:3, 3], [-0.8172, -0.2329, 0.0628], atol=1e-12)


def test_ur5e_joints_limits_actuators(ur5e):
    plant, arm = ur5e
    joints = _model_joints(plant, arm)
    assert [j.name() for j in joints] == UR5E_JOINTS
    for j, lim in zip(joints, UR5E_POS_LIMIT, strict=True):
        assert isinstance(j, RevoluteJoint)
        np.testing.assert_allclose(j.position_lower_limits(), [-lim], rtol=1e-12)
        np.testing.assert_allclose(j.position_upper_limits(), [lim], rtol=1e-12)
        np.testing.assert_allclose(j.velocity_lower_limits(), [-math.pi], rtol=1e-12)
        np.testing.assert_allclose(j.velocity_upper_limits(), [math.pi], rtol=1e-12)
        assert 0.0 < j.default_damping() < 10.0
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(arm)]
    assert [a.joint().name() for a in actuators] == UR5E_JOINTS
    for a, effort in zip(actuators, UR5E_EFFORT, strict=True):
        assert a.effort_limit() == effort
        assert a.has_controller()
        gains = a.get_controller_gains()
        assert gains.p > 0.0 and gains.d > 0.0
    assert not plant.HasBodyNamed("tool0")  # tool0 is a frame on wrist_3_link
    assert plant.GetFrameByName("tool0").body().name() == "wrist_3_link"


def test_ur5e_published_masses_and_centres_of_mass(ur5e):
    plant, _ = ur5e
    for name, m, com in zip(UR5E_LINKS, UR5E_MASS, UR5E_COM, strict=True):
        body = plant.GetBodyByName(name)
        assert body.default_mass() == pytest.approx(m, rel=1e-12)
        np.testing.assert_allclose(body.default_com(), com, atol=1e-12)
        M = body.default_spatial_inertia()
        assert M.IsPhysicallyValid()


def test_ur5e_collision_geometry_on_every_link():
    _, plant, sg, (arm,) = _plant([UR5E_URL])
    plant.Finalize()
    for name in ["base_link", *UR5E_LINKS]:
        geoms = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name))
        assert geoms, name
        for g in geoms:
            assert _friction(sg, g) == pytest.approx((0.5, 0.5))
    # Self-collisions within the arm are filtered.
    assert not sg.model_inspector().GetCollisionCandidates()


# ------------------------------------------------------------------------------------------- hand
@pytest.fixture(scope="module")
def hand():
    _, plant, _, (hand,) = _plant([HAND_URL], scene_graph=False)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm_mount"))
    plant.Finalize()
    return plant, hand


def test_hand_joint_names_order_and_actuators(hand):
    plant, instance = hand
    expected = hg.finger_joint_names() + hg.pad_joint_names()
    assert [j.name() for j in _model_joints(plant, instance)] == expected
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(instance)]
    assert [a.joint().name() for a in actuators] == expected
    assert all(a.has_controller() for a in actuators)


def test_hand_joint_limits_and_pad_gains(hand):
    plant, _ = hand
    for i in range(hg.NUM_FINGERS):
        spread = plant.GetJointByName(f"finger_{i + 1}_spread")
        flex = plant.GetJointByName(f"finger_{i + 1}_flex")
        for joint, limits in ((spread, hg.SPREAD_LIMITS), (flex, hg.FLEX_LIMITS)):
            assert isinstance(joint, RevoluteJoint)
            np.testing.assert_allclose(joint.position_lower_limits(), [limits[0]], rtol=1e-12)
            np.testing.assert_allclose(joint.position_upper_limits(), [limits[1]], rtol=1e-12)
    for cup in hg.cup_names():
        push = plant.GetJointByName(f"{cup}_push")
        assert isinstance(push, PrismaticJoint)
        np.testing.assert_allclose(push.position_lower_limits(), [hg.PUSH_LIMITS[0]])
        np.testing.assert_allclose(push.position_upper_limits(), [hg.PUSH_LIMITS[1]])
        gains = plant.GetJointActuatorByName(f"{cup}_push").get_controller_gains()
        assert (gains.p, gains.d) == (hg.PUSH_STIFFNESS, hg.PUSH_DAMPING)
        # Never clamps inside the working range: effort limit above the bottomed-out force.
        effort = plant.GetJointActuatorByName(f"{cup}_push").effort_limit()
        assert effort > 2 * hg.PUSH_STIFFNESS * max(abs(v) for v in hg.PUSH_LIMITS)
        for axis in ("x", "y"):
            tilt = plant.GetJointByName(f"{cup}_tilt_{axis}")
            assert isinstance(tilt, RevoluteJoint)
            np.testing.assert_allclose(tilt.position_lower_limits(), [hg.TILT_LIMITS[0]])
            np.testing.assert_allclose(tilt.position_upper_limits(), [hg.TILT_LIMITS[1]])
            act = plant.GetJointActuatorByName(f"{cup}_tilt_{axis}")
            gains = act.get_controller_gains()
            assert (gains.p, gains.d) == (hg.TILT_STIFFNESS, hg.TILT_DAMPING)
            assert act.effort_limit() > 2 * hg.TILT_STIFFNESS * max(map(abs, hg.TILT_LIMITS))


def test_hand_masses(hand):
    plant, _ = hand
    assert plant.GetBodyByName("palm").default_mass() == pytest.approx(hg.PALM_MASS)
    for i in range(hg.NUM_FINGERS):
        finger = plant.GetBodyByName(f"finger_{i + 1}")
        assert finger.default_mass() == pytest.approx(hg.FINGER_MASS)
        np.testing.assert_allclose(finger.default_com(), [0, 0, hg.FINGER_LENGTH / 2], atol=1e-12)
    for b in plant.GetBodyIndices(plant.GetModelInstanceByName("hand")):
        assert plant.get_body(b).default_spatial_inertia().IsPhysicallyValid()


def test_hand_fixed_frames(hand):
    plant, _ = hand
    context = plant.CreateDefaultContext()
    X_PC = _pose_in(plant, context, "palm_camera", "palm")
    np.testing.assert_allclose(X_PC.translation(), hg.CAMERA_IN_P, atol=1e-15)
    np.testing.assert_allclose(X_PC.rotation().matrix(), np.eye(3), atol=1e-15)
    X_PM = _pose_in(plant, context, "palm_mount", "palm")
    np.testing.assert_allclose(X_PM.translation(), [0, 0, -hg.PALM_THICKNESS], atol=1e-15)
    np.testing.assert_allclose(X_PM.rotation().matrix(), np.eye(3), atol=1e-15)
    # X_tool0_P = (0, 0, PALM_THICKNESS) when tool0 is welded to palm_mount.
    np.testing.assert_allclose(X_PM.inverse().translation(), [0, 0, hg.PALM_THICKNESS])


def test_hand_kinematics_match_hand_geometry(hand):
    plant, _ = hand
    context = plant.CreateDefaultContext()
    finger_joints = [plant.GetJointByName(n) for n in hg.finger_joint_names()]
    rng = np.random.default_rng(3)
    for trial in range(12):
        if trial == 0:
            spreads, flexes = np.zeros(3), np.zeros(3)
        elif trial == 1:
            spreads = np.array([hg.SPREAD_PARALLEL, hg.SPREAD_PARALLEL, 0.0])
            flexes = np.full(3, hg.FLEX_SUCTION)
        else:
            spreads = rng.uniform(*hg.SPREAD_LIMITS, 3)
            flexes = rng.uniform(*hg.FLEX_LIMITS, 3)
        values = [v for pair in zip(spreads, flexes, strict=True) for v in pair]
        _set_joint_positions(plant, context, finger_joints, values)
        for i in range(hg.NUM_FINGERS):
            s, f = spreads[i], flexes[i]
            X_PF = _pose_in(plant, context, f"finger_{i + 1}", "palm")
            np.testing.assert_allclose(
                X_PF.rotation().matrix(), hg.finger_rotation(i, s, f), atol=1e-12
            )
            np.testing.assert_allclose(X_PF.translation(), hg.hinge_position(i), atol=1e-12)
            # The knuckle's frame is B_i turned by the spread (the flex does not move it).
            X_PB = _pose_in(plant, context, f"finger_{i + 1}_base", "palm")
            np.testing.assert_allclose(
                X_PB.rotation().matrix(), hg.finger_rotation(i, s, 0.0), atol=1e-12
            )
            np.testing.assert_allclose(X_PB.translation(), hg.hinge_position(i), atol=1e-12)
            tip = X_PF.multiply(hg.FINGERTIP_IN_F)
            np.testing.assert_allclose(tip, hg.fingertip_position(i, s, f), atol=1e-12)
            for j, cname in enumerate(hg.CUP_NAMES):
                cup = f"finger_{i + 1}_cup_{cname}"
                R_PC, p_PC = hg.cup_pose_in_palm(i, j, s, f)
                for body in (f"{cup}_slider", f"{cup}_tilt", cup):  # all at C_ij undeflected
                    X = _pose_in(plant, context, body, "palm")
                    np.testing.assert_allclose(X.rotation().matrix(), R_PC, atol=1e-12)
                    np.testing.assert_allclose(X.translation(), p_PC, atol=1e-12)
                X_lip = _pose_in(plant, context, f"{cup}_lip", "palm")
                np.testing.assert_allclose(X_lip.rotation().matrix(), R_PC, atol=1e-12)
                np.testing.assert_allclose(
                    X_lip.translation(), p_PC + hg.CUP_HEIGHT[j] * R_PC[:, 2], atol=1e-12
                )


def test_hand_fingers_parallel_layout(hand):
    """SPREAD_PARALLEL turns fingers 1 and 2 to face finger 3 (the paper's 2-vs-1 pinch)."""
    plant, _ = hand
    context = plant.CreateDefaultContext()
    joints = [plant.GetJointByName(n) for n in hg.finger_joint_names()]
    _set_joint_positions(
        plant, context, joints, [hg.SPREAD_PARALLEL, 0, hg.SPREAD_PARALLEL, 0, 0, 0]
    )
    x = [
        _pose_in(plant, context, f"finger_{i}", "palm").rotation().matrix()[:, 0] for i in (1, 2, 3)
    ]
    np.testing.assert_allclose(x[0], -x[2], atol=1e-12)
    np.testing.assert_allclose(x[1], -x[2], atol=1e-12)


def test_hand_pad_joint_semantics(hand):
    """push > 0 moves the cup along -z_C; tilt_x turns it about x_C, then tilt_y about y_C, both
    about the lip centre (hand_geometry: a remote centre of compliance), so tilts leave the lip
    where it is."""
    plant, _ = hand
    context = plant.CreateDefaultContext()
    push, ax, ay = 0.004, 0.2, -0.15
    for i in range(hg.NUM_FINGERS):
        for j, cname in enumerate(hg.CUP_NAMES):
            cup = f"finger_{i + 1}_cup_{cname}"
            joints = [plant.GetJointByName(f"{cup}_{k}") for k in ("push", "tilt_x", "tilt_y")]
            _set_joint_positions(plant, context, joints, [push, ax, ay])
            R_PC, p_PC = hg.cup_pose_in_palm(i, j, 0.0, 0.0)
            h = hg.CUP_HEIGHT[j]
            X_P_lip = (
                RigidTransform(RotationMatrix(R_PC), p_PC)
                .multiply(RigidTransform([0, 0, h - push]))
                .multiply(RigidTransform(RotationMatrix.MakeXRotation(ax)))
                .multiply(RigidTransform(RotationMatrix.MakeYRotation(ay)))
            )
            X_lip = _pose_in(plant, context, f"{cup}_lip", "palm")
            assert X_lip.IsNearlyEqualTo(X_P_lip, 1e-12), cup
            X_cup = _pose_in(plant, context, cup, "palm")
            assert X_cup.IsNearlyEqualTo(X_P_lip.multiply(RigidTransform([0, 0, -h])), 1e-12)
            _set_joint_positions(plant, context, joints, [0.0, 0.0, 0.0])


def test_hand_geometry_and_contact_properties():
    _, plant, sg, (instance,) = _plant([HAND_URL])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm_mount"))
    plant.Finalize()
    insp = sg.model_inspector()
    # No two hand bodies can touch each other.
    assert not insp.GetCollisionCandidates()

    (palm_geom,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("palm"))
    shape = insp.GetShape(palm_geom)
    assert isinstance(shape, Cylinder)
    assert (shape.radius(), shape.length()) == pytest.approx((hg.PALM_RADIUS, hg.PALM_THICKNESS))
    np.testing.assert_allclose(
        insp.GetPoseInFrame(palm_geom).translation(), [0, 0, -hg.PALM_THICKNESS / 2]
    )

    for i in range(hg.NUM_FINGERS):
        (g,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(f"finger_{i + 1}"))
        lo, hi = _box_extent_in(sg, g)
        t, w, length = hg.FINGER_THICKNESS, hg.FINGER_WIDTH, hg.FINGER_LENGTH
        np.testing.assert_allclose(lo, [-t / 2, -w / 2, 0.0], atol=1e-15)
        np.testing.assert_allclose(hi, [t / 2, w / 2, length], atol=1e-15)
        props = insp.GetProximityProperties(g)
        assert not props.HasProperty("hydroelastic", "compliance_type")  # point contact
        for j, cname in enumerate(hg.CUP_NAMES):
            cup = plant.GetBodyByName(f"finger_{i + 1}_cup_{cname}")
            (g,) = plant.GetCollisionGeometriesForBody(cup)
            shape = insp.GetShape(g)
            assert isinstance(shape, Cylinder)
            assert shape.radius() == pytest.approx(hg.CUP_RADIUS[j])
            assert shape.length() == pytest.approx(hg.CUP_HEIGHT[j])
            X = insp.GetPoseInFrame(g)
            np.testing.assert_allclose(X.translation(), [0, 0, hg.CUP_HEIGHT[j] / 2], atol=1e-15)
            np.testing.assert_allclose(X.rotation().matrix(), np.eye(3), atol=1e-15)
            props = insp.GetProximityProperties(g)
            # Compliant hydroelastic (only compliant geometry carries a modulus).
            assert props.HasProperty("hydroelastic", "compliance_type")
            assert props.GetProperty("hydroelastic", "hydroelastic_modulus") > 0
            assert props.GetProperty("hydroelastic", "margin") == pytest.approx(1e-4)
            assert props.HasProperty("hydroelastic", "resolution_hint")
            assert _friction(sg, g) == pytest.approx((1.0, 1.0))


def test_hand_camera_view_is_not_occluded_by_the_hand_itself():
    """Nothing on the palm lies inside a 120° cone in front of palm_camera (the bezel is outside);
    fingers folded to the suction pose leave the central 60° cone clear too."""
    _, plant, sg, _ = _plant([HAND_URL])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm_mount"))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    joints = [plant.GetJointByName(f"finger_{i}_flex") for i in (1, 2, 3)]
    _set_joint_positions(plant, context, joints, [hg.FLEX_SUCTION] * 3)
    insp = sg.model_inspector()
    camera = plant.GetFrameByName("palm_camera")
    u = np.linspace(-0.5, 0.5, 9)
    grid = np.array(np.meshgrid(u, u, u)).reshape(3, -1)

    def angles_from_axis(geometry_id, body):
        shape = insp.GetShape(geometry_id)
        if isinstance(shape, Box):
            pts = grid * np.array([[shape.width()], [shape.depth()], [shape.height()]])
        elif isinstance(shape, Cylinder):
            r, phi = np.meshgrid(np.linspace(0, shape.radius(), 5), np.linspace(0, 2 * np.pi, 24))
            pts = np.vstack([(r * np.cos(phi)).ravel(), (r * np.sin(phi)).ravel(), 0 * r.ravel()])
            pts = np.hstack(
                [
                    pts + [[0], [0], [zz]]
                    for zz in np.linspace(-shape.length() / 2, shape.length() / 2, 5)
                ]
            )
        else:
            raise AssertionError(type(shape))
        X_CB = body.body_frame().CalcPose(context, camera)
        p = X_CB.multiply(insp.GetPoseInFrame(geometry_id).multiply(pts))
        in_front = p[2] > 1e-9
        return np.degrees(np.arctan2(np.hypot(p[0], p[1]), p[2]))[in_front]

    palm = plant.GetBodyByName("palm")
    for g in plant.GetVisualGeometriesForBody(palm) + plant.GetCollisionGeometriesForBody(palm):
        a = angles_from_axis(g, palm)
        assert a.size == 0 or a.min() > 60.0, insp.GetName(g)
    for b in plant.GetBodyIndices(plant.GetModelInstanceByName("hand")):
        body = plant.get_body(b)
        if body.name() == "palm":
            continue
        for g in plant.GetVisualGeometriesForBody(body):
            a = angles_from_axis(g, body)
            assert a.size == 0 or a.min() > 30.0, insp.GetName(g)


# ---------------------------------------------------------------------------------- scene models
def test_conveyor_geometry_and_contact():
    _, plant, sg, (instance,) = _plant([CONVEYOR_URL])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("belt_top", instance))
    plant.Finalize()
    (body,) = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    (g,) = plant.GetCollisionGeometriesForBody(body)
    lo, hi = _box_extent_in(sg, g)
    X_BT = plant.GetFrameByName("belt_top").GetFixedPoseInBodyFrame()
    assert X_BT.IsExactlyIdentity()
    np.testing.assert_allclose(lo, [-0.25, -0.20, -0.05], atol=1e-15)
    np.testing.assert_allclose(hi, [0.25, 0.20, 0.0], atol=1e-15)
    props = sg.model_inspector().GetProximityProperties(g)
    assert props.HasProperty("hydroelastic", "compliance_type")  # pads make hydroelastic contact
    assert _friction(sg, g) == pytest.approx((0.6, 0.6))


def test_place_fixture_geometry_frames_and_mark():
    _, plant, sg, (instance,) = _plant([FIXTURE_URL])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("seat_corner", instance))
    plant.Finalize()
    insp = sg.model_inspector()
    body = plant.GetBodyByName("fixture", instance)
    assert plant.GetFrameByName("seat_corner").GetFixedPoseInBodyFrame().IsExactlyIdentity()
    X_mark = plant.GetFrameByName("guide_mark").GetFixedPoseInBodyFrame()
    assert X_mark.IsNearlyEqualTo(RigidTransform([0.060, 0.110, 0.0]), 1e-15)

    boxes = sorted(
        (tuple(np.round(lo, 9)), tuple(np.round(hi, 9)))
        for lo, hi in (_box_extent_in(sg, g) for g in plant.GetCollisionGeometriesForBody(body))
    )
    expected = sorted(
        [
            ((-0.05, -0.05, -0.015), (0.15, 0.15, 0.0)),  # plate, top face at z = 0
            ((-0.008, -0.008, 0.0), (0.15, 0.0, 0.006)),  # wall A along +x, inner face y = 0
            ((-0.008, -0.008, 0.0), (0.0, 0.15, 0.006)),  # wall B along +y, inner face x = 0
        ]
    )
    assert boxes == expected
    for g in plant.GetCollisionGeometriesForBody(body):
        props = insp.GetProximityProperties(g)
        assert props.HasProperty("hydroelastic", "compliance_type")  # pads and parts: hydroelastic
        assert _friction(sg, g) == pytest.approx((0.3, 0.3))

    # The mark: a black 24 x 6 mm bar (a point and a direction) along x at guide_mark, standing
    # proud of a white 30 mm patch.
    bars, patches = [], []
    for g in plant.GetVisualGeometriesForBody(body):
        shape = insp.GetShape(g)
        p = insp.GetPoseInFrame(g).translation()
        diffuse = insp.GetIllustrationProperties(g).GetProperty("phong", "diffuse")
        rgb = (diffuse.r(), diffuse.g(), diffuse.b())
        if isinstance(shape, Box) and shape.width() == pytest.approx(0.024):
            bars.append((shape, p, rgb))
        elif isinstance(shape, Box) and shape.width() == pytest.approx(0.03):
            patches.append((shape, p, rgb))
    ((disc, p_disc, rgb_disc),) = bars
    ((patch, p_patch, rgb_patch),) = patches
    assert (disc.width(), disc.depth(), disc.height()) == pytest.approx((0.024, 0.006, 0.0005))
    np.testing.assert_allclose(p_disc[:2], [0.060, 0.110], atol=1e-15)
    np.testing.assert_allclose(p_disc[2] - disc.height() / 2, 0.0, atol=1e-15)  # on the plate
    np.testing.assert_allclose(p_patch[:2], [0.060, 0.110], atol=1e-15)
    assert (patch.width(), patch.depth()) == pytest.approx((0.03, 0.03))
    assert p_disc[2] + disc.height() / 2 > p_patch[2] + patch.height() / 2
    assert max(rgb_disc) < 0.1 and min(rgb_patch) > 0.9


# ------------------------------------------------------------------------------------- dynamics
SAP_CONFIG = MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap")


def _gravity_static(plant, context, joints, q_target, kp):
    """Static joint values of PD-held joints under gravity: q = q_d + tau_g(q) / kp."""
    q = np.array(q_target, dtype=float)
    for _ in range(10):
        _set_joint_positions(plant, context, joints, q)
        tau_g = plant.CalcGravityGeneralizedForces(context)
        q = q_target + np.array([tau_g[j.velocity_start()] for j in joints]) / kp
    return q


@pytest.mark.parametrize(
    "pose_name, targets",
    [
        ("suction", {f"finger_{i}_flex": hg.FLEX_SUCTION for i in (1, 2, 3)}),
        (
            "pinch",
            {
                "finger_1_spread": hg.SPREAD_PARALLEL,
                "finger_2_spread": hg.SPREAD_PARALLEL,
                "finger_1_flex": 0.3,
                "finger_2_flex": 0.3,
                "finger_3_flex": 0.3,
            },
        ),
    ],
)
def test_hand_held_by_pd_is_quiet_at_1ms_sap(pose_name, targets):
    """Palm facing down (the working orientation), gravity on, fingers held: the pad chains stay
    at their gravity-sag values and the fingers on target."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(SAP_CONFIG, builder)
    parser = Parser(plant)
    register_package(parser)
    (hand,) = parser.AddModels(url=HAND_URL)
    X_WM = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0, 0, 0.5])
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm_mount"), X_WM)
    plant.Finalize()
    assert plant.is_gravity_enabled(hand)
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(hand)]
    joints = [a.joint() for a in actuators]
    q_d = np.array([targets.get(j.name(), 0.0) for j in joints])
    source = builder.AddSystem(ConstantVectorSource(np.concatenate([q_d, np.zeros_like(q_d)])))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(hand))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(context)
    kp = np.array([a.get_controller_gains().p for a in actuators])
    q_static = _gravity_static(plant, pc, joints, q_d, kp)
    is_pad = np.array(["_cup_" in j.name() for j in joints])
    # Start the pads at their static values and the fingers slightly (4 mrad) off target.
    q0 = np.where(is_pad, q_static, q_d + 0.004)
    _set_joint_positions(plant, pc, joints, q0)

    simulator = Simulator(diagram, context)
    pad_dev, finger_err = 0.0, 0.0
    for k in range(1, 1001):
        simulator.AdvanceTo(k * 1e-3)
        q = np.array([j.GetOnePosition(pc) for j in joints])
        assert np.all(np.isfinite(q)), f"NaN at t = {k} ms"
        pad_dev = max(pad_dev, np.abs(q - q_static)[is_pad].max())
        finger_err = max(finger_err, np.abs(q - q_d)[~is_pad].max())
    # 0.44 mrad and 3.7 mrad (the fingers' 4 mrad start) here: no kick, no overshoot.
    assert pad_dev < 1e-3
    assert finger_err < 0.02
    # Settled: pads at their static sag, fingers at the target up to the gravity sag.
    # Here 1e-11 rad (pads) and 0.12 mrad (the fingers' gravity sag): well inside both.
    np.testing.assert_allclose(q[is_pad], q_static[is_pad], atol=1e-4)
    np.testing.assert_allclose(q[~is_pad], q_d[~is_pad], atol=2e-3)
    assert np.abs(plant.GetVelocities(pc, hand)).max() < 1e-3


class _SineDesiredState(LeafSystem):
    """x_d(t) = [q0 + A sin(2 pi f t), 2 pi f A cos(2 pi f t)]."""

    def __init__(self, q0, amplitude, frequency):
        super().__init__()
        self.q0, self.amplitude, self.w = np.asarray(q0), amplitude, 2 * math.pi * frequency
        self.DeclareVectorOutputPort("x_d", BasicVector(2 * len(q0)), self._calc)

    def desired(self, t):
        return (
            self.q0 + self.amplitude * math.sin(self.w * t),
            self.amplitude * self.w * math.cos(self.w * t) * np.ones_like(self.q0),
        )

    def _calc(self, context, output):
        q, v = self.desired(context.get_time())
        output.SetFromVector(np.concatenate([q, v]))


def test_arm_pd_tracks_a_moving_desired_state_at_1ms_sap():
    """1 s of a 0.3 rad, 1 Hz sinusoid on every joint (with the hand on the flange, the arm's own
    gravity off as in the station): joint error < 0.01 rad. This includes the one-step lag of a
    discrete plant fed the desired state at t (about |v| dt = 1.9 mrad here)."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(SAP_CONFIG, builder)
    parser = Parser(plant)
    register_package(parser)
    (arm,) = parser.AddModels(url=UR5E_URL)
    (hand,) = parser.AddModels(url=HAND_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.WeldFrames(plant.GetFrameByName("tool0"), plant.GetFrameByName("palm_mount"))
    plant.set_gravity_enabled(arm, False)
    plant.Finalize()
    desired = builder.AddSystem(_SineDesiredState(Q_WORK, 0.3, 1.0))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(arm))
    hand_joints = [plant.get_joint_actuator(a).joint() for a in plant.GetJointActuatorIndices(hand)]
    q_hand = np.array([hg.FLEX_SUCTION if j.name().endswith("_flex") else 0.0 for j in hand_joints])
    hold = builder.AddSystem(ConstantVectorSource(np.concatenate([q_hand, 0 * q_hand])))
    builder.Connect(hold.get_output_port(), plant.get_desired_state_input_port(hand))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(context)
    arm_joints = [plant.GetJointByName(n) for n in UR5E_JOINTS]
    q0, v0 = desired.desired(0.0)
    _set_joint_positions(plant, pc, arm_joints + hand_joints, np.concatenate([q0, q_hand]))
    v = plant.GetVelocities(pc)
    for j, vj in zip(arm_joints, v0, strict=True):
        v[j.velocity_start()] = vj
    plant.SetVelocities(pc, v)

    simulator = Simulator(diagram, context)
    err = 0.0
    for k in range(1, 1001):
        t = k * 1e-3
        simulator.AdvanceTo(t)
        q = np.array([j.GetOnePosition(pc) for j in arm_joints])
        assert np.all(np.isfinite(q))
        err = max(err, np.abs(q - desired.desired(t)[0]).max())
    assert err < 0.01
