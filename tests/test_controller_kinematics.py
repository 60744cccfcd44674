"""The controller's kinematics: closed-form fingers vs hand_geometry and the hand SDF; the arm
model's Jacobian vs finite differences of its own forward kinematics."""

import numpy as np
import pytest
from pydrake.math import RigidTransform

from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.robot.arm_model import RobotModel

RNG = np.random.default_rng(7)
CONFIGS = [RNG.uniform([-0.5, -2.0] * 3, [1.5, 1.5] * 3) for _ in range(4)]


@pytest.fixture(scope="module")
def model():
    return RobotModel()


@pytest.mark.parametrize("q", CONFIGS)
def test_finger_kinematics_match_hand_geometry(q):
    fk = FingerKinematics()
    fk.update(list(q))
    for i in range(hg.NUM_FINGERS):
        s, f = q[2 * i], q[2 * i + 1]
        R = hg.finger_rotation(i, s, f)
        assert np.allclose(fk.x_f(i), R[:, 0])
        assert np.allclose(fk.tip(i), hg.fingertip_position(i, s, f))
        assert np.allclose(fk.jacobian(i), hg.fingertip_jacobian(i, s, f))
        # h_i: horizontal, in finger i's plane of motion (⊥ the flex axis y_F), towards the axis.
        h = np.array(fk.h(i))
        assert abs(h[2]) < 1e-12 and abs(h @ R[:, 1]) < 1e-12
        assert h @ (-hg.hinge_position(i)) > 0.0
        for j in range(hg.CUPS_PER_FINGER):
            Rc, pc = hg.cup_pose_in_palm(i, j, s, f)
            assert np.allclose(fk.cup_lip(i, j), pc + hg.CUP_HEIGHT[j] * Rc[:, 2])
    qdot = RNG.normal(size=6)
    expected = np.mean(
        [
            hg.fingertip_jacobian(i, q[2 * i], q[2 * i + 1]) @ qdot[2 * i : 2 * i + 2]
            for i in range(3)
        ],
        axis=0,
    )
    assert np.allclose(fk.mean_fingertip_velocity(qdot), expected)
    q_target = q + RNG.normal(scale=0.2, size=6)
    tips_t = [hg.fingertip_position(i, q_target[2 * i], q_target[2 * i + 1]) for i in range(3)]
    expected_hdx = [np.array(fk.h(i)) @ (tips_t[i] - np.array(fk.tip(i))) for i in range(3)]
    assert np.allclose(fk.h_dot_tip_error(q_target), expected_hdx)


def test_cup_lips_match_the_hand_model_frames(model):
    """The closed form against the SDF's ``finger_i_cup_*_lip`` frames via the plant's FK."""
    plant, context = model.plant, model.plant.CreateDefaultContext()
    hand = model.hand
    palm = plant.GetFrameByName("palm", hand)
    fk = FingerKinematics()
    for q in CONFIGS[:2]:
        for name, value in zip(hg.finger_joint_names(), q, strict=True):
            plant.GetJointByName(name, hand).set_angle(context, value)
        fk.update(list(q))
        for i in range(hg.NUM_FINGERS):
            for j, cup in enumerate(hg.CUP_NAMES):
                lip = plant.GetFrameByName(f"finger_{i + 1}_cup_{cup}_lip", hand)
                X = plant.CalcRelativeTransform(context, palm, lip)
                assert np.allclose(X.translation(), fk.cup_lip(i, j), atol=1e-9)


def test_palm_is_mounted_as_hand_geometry_says(model):
    model.set_arm_positions(np.zeros(6))
    plant = model.plant
    X_tool0_P = plant.CalcRelativeTransform(
        model.context, plant.GetFrameByName("tool0", model.arm), plant.GetFrameByName("palm")
    )
    assert np.allclose(X_tool0_P.translation(), [0, 0, hg.PALM_THICKNESS])
    assert np.allclose(X_tool0_P.rotation().matrix(), np.eye(3))


def test_point_jacobian_matches_finite_differences(model):
    q = np.array([0.3, -1.6, 1.7, -1.5, -1.4, 0.2])
    p_PT = np.array([0.02, -0.01, 0.05])
    model.set_arm_positions(q)
    J = model.point_jacobian(p_PT)

    def tool(qq):
        model.set_arm_positions(qq)
        X = RigidTransform(model.palm_pose_matrix())
        return X.rotation(), X.multiply(p_PT)

    R0, p0 = tool(q)
    h = 1e-6
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        R1, p1 = tool(q + dq)
        v = (p1 - p0) / h
        aa = R1.multiply(R0.inverse()).ToAngleAxis()
        w = aa.angle() * aa.axis() / h
        assert np.allclose(J[0:3, k], v, atol=1e-5), k  # rows [v; ω]: linear first
        assert np.allclose(J[3:6, k], w, atol=1e-5), k


def test_the_arm_only_twin_matches_the_full_plant(model):
    """The per-tick FK and Jacobian (on the arm-only twin) equal the full arm + hand plant's."""
    assert model._uses_twin
    plant, context = model.plant, model.plant.CreateDefaultContext()
    palm, world = plant.GetFrameByName("palm", model.hand), plant.world_frame()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(model.position_lower, model.position_upper)
        p_PT = rng.uniform(-0.1, 0.1, 3)
        plant.SetPositions(context, model.arm, q)
        X = plant.CalcRelativeTransform(context, world, palm).GetAsMatrix4()
        J = plant.CalcJacobianSpatialVelocity(context, model._kV, palm, p_PT, world, world)[
            :, model._cols
        ]
        model.set_arm_positions(q)
        assert np.allclose(model.palm_pose_matrix(), X, rtol=0.0, atol=1e-12)
        J_model = model.point_jacobian(p_PT)
        assert np.allclose(J_model[0:3], J[3:6], rtol=0.0, atol=1e-12)
        assert np.allclose(J_model[3:6], J[0:3], rtol=0.0, atol=1e-12)
        # The model's own plant context follows the arm positions set.
        assert np.allclose(plant.GetPositions(model.context, model.arm), q)
