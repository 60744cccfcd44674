"""The abstraction block (eqs. 5-7 and the goal-attainment data) against hand-computed values.

Expected values are computed here from ``hand_geometry`` (an independent implementation of the
finger kinematics) and Drake's own RigidTransform algebra, not from the block's helpers.
"""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue, Value
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from drake_kitting.config.phases import phase_from_data
from drake_kitting.controller.abstraction import Abstraction
from drake_kitting.controller.parameters import ControllerConfig, PhaseParameters
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.robot.arm_model import RobotModel, make_controller_plant

Q_ARM = np.array([0.2, -1.7, 1.8, -1.6, -1.5, 0.3])
Q_FINGERS = np.array([0.1, -1.2, -0.2, 0.4, 0.3, -1.5708])
PICK = RigidTransform(RollPitchYaw(0.01, -0.02, 0.4), [0.5, -0.25, 0.03])
PLACE = RigidTransform(RollPitchYaw(0.0, 0.02, -0.3), [0.45, 0.2, 0.02])
GRASP = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.2), [0.01, 0.0, 0.03])
MARK = RigidTransform(RollPitchYaw(0.0, 0.02, -0.3), [0.51, 0.31, 0.02])
FEATURE = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.2), [0.004, -0.002, 0.03])


@pytest.fixture(scope="module")
def plant():
    return make_controller_plant()


def params(key_index=0, **fields):
    phase = phase_from_data(fields, "<test>", "phases.p")
    return PhaseParameters.from_phase(key_index, "p", phase)


def make(plant, p, config=None, **inputs):
    block = Abstraction(RobotModel(plant), config or ControllerConfig(k_tilt=0.0))
    context = block.CreateDefaultContext()
    values = dict(
        arm_position=Q_ARM,
        arm_velocity=np.zeros(6),
        finger_position=Q_FINGERS,
        finger_velocity=np.zeros(6),
        pad_readings=np.zeros(18),
        suction_pressure=np.zeros(6),
        camera_features=np.zeros(5),
        q_cmd=Q_FINGERS,
    )
    values.update(inputs)
    for name, v in values.items():
        block.GetInputPort(name).FixValue(context, np.asarray(v, dtype=float))
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p))
    for name, X in (
        ("pick_pose", PICK),
        ("place_pose", PLACE),
        ("grasp_point", GRASP),
        ("mark_pose", MARK),
        ("feature_point", FEATURE),
    ):
        block.GetInputPort(name).FixValue(context, AbstractValue.Make(X))
    return block, context


def out(block, context, name):
    return np.asarray(block.GetOutputPort(name).Eval(context))


def palm_pose(plant, q=Q_ARM) -> RigidTransform:
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, plant.GetModelInstanceByName("ur5e"), q)
    return plant.CalcRelativeTransform(context, plant.world_frame(), plant.GetFrameByName("palm"))


def lip(i, j, q=Q_FINGERS):
    R, p = hg.cup_pose_in_palm(i, j, q[2 * i], q[2 * i + 1])
    return p + hg.CUP_HEIGHT[j] * R[:, 2]


def test_f_hnd_eq6_averages_k_p_n_p_over_the_pads(plant):
    push = np.array([0.002, 0.0005, 0.0, 0.003, 0.001, 0.0015])
    pads = np.zeros(18)
    pads[0::3] = push
    pads[1::3] = 0.05  # tilts: ignored by eq. (6) (k_tilt = 0)
    pads[2::3] = -0.03
    k_p = 1500.0
    block, context = make(plant, params(), ControllerConfig(k_p=k_p, k_tilt=0.0), pad_readings=pads)
    R_WP = palm_pose(plant).rotation().matrix()
    expected = np.zeros(6)
    for c in range(6):
        i, j = divmod(c, 2)
        R_PC, _ = hg.cup_pose_in_palm(i, j, Q_FINGERS[2 * i], Q_FINGERS[2 * i + 1])
        n_W = R_WP @ (-R_PC[:, 2])  # into the pad: the force on the hand
        expected[0:3] += k_p * n_W * push[c] / 6.0
    f = out(block, context, "f_hnd")
    assert np.allclose(f, expected, atol=1e-12)
    assert np.all(f[3:6] == 0.0)
    # f_fng_i: the push-in of finger i's pads.
    assert np.allclose(out(block, context, "f_fng"), push[0::2] + push[1::2])


def test_f_hnd_is_zero_without_contact_and_upward_when_pressing_down(plant):
    down = np.array([0.0, hg.FLEX_SUCTION] * 3)  # every cup faces +z_P
    q_arm = np.array([0.0, -1.8, 1.9, -1.67, -1.5708, 0.0])  # palm +z ≈ world -z
    block, context = make(plant, params(), arm_position=q_arm, finger_position=down, q_cmd=down)
    assert np.allclose(out(block, context, "f_hnd"), 0.0)
    pads = np.zeros(18)
    pads[0] = 0.003
    block, context = make(
        plant, params(), arm_position=q_arm, finger_position=down, q_cmd=down, pad_readings=pads
    )
    f = out(block, context, "f_hnd")
    assert f[2] > 0.9 * np.linalg.norm(f) > 0.0


def test_tangential_extension_adds_the_tilt_forces(plant):
    pads = np.zeros(18)
    tilts = np.random.default_rng(2).normal(scale=0.05, size=(6, 2))
    pads[1::3], pads[2::3] = tilts[:, 0], tilts[:, 1]
    k_t = 30.0
    block, context = make(plant, params(), ControllerConfig(k_tilt=k_t), pad_readings=pads)
    R_WP = palm_pose(plant).rotation().matrix()
    expected = np.zeros(3)
    for c in range(6):
        i, j = divmod(c, 2)
        R_PC, _ = hg.cup_pose_in_palm(i, j, Q_FINGERS[2 * i], Q_FINGERS[2 * i + 1])
        # A force F at a lever ℓ beyond the lip tilts it by (ℓ/k)(-F·y_C, F·x_C).
        F_C = np.array([tilts[c, 1], -tilts[c, 0], 0.0])
        expected += k_t / 6.0 * (R_WP @ R_PC @ F_C)
    assert np.allclose(out(block, context, "f_hnd")[0:3], expected, atol=1e-12)


def test_delta_f_fng_eq7(plant):
    push = np.array([0.003, 0.001, 0.002, 0.0015, 0.004, 0.0])  # per finger: tip side, root side
    pads = np.zeros(18)
    pads[0::3] = push
    q_cmd = Q_FINGERS + np.array([0.05, 0.1, -0.05, 0.08, 0.0, 0.12])
    k_hnd = 800.0
    p = params(k_fd=[0, 1, 0, 1, 0, 1])  # a phase that uses eq. (4)'s first integral
    block, context = make(
        plant, p, ControllerConfig(k_hnd=k_hnd, k_tilt=0.0), pad_readings=pads, q_cmd=q_cmd
    )
    gate = abs(np.mean(push[0::2] - push[1::2]))
    expected = []
    for i in range(3):
        s, f = Q_FINGERS[2 * i], Q_FINGERS[2 * i + 1]
        R_PB = hg.finger_rotation(i, s, 0.0)
        h = R_PB[:, 0]  # horizontal, in the finger's plane of motion, towards the palm axis
        dx = hg.fingertip_position(i, q_cmd[2 * i], q_cmd[2 * i + 1]) - hg.fingertip_position(
            i, s, f
        )
        expected.append(k_hnd * (h @ dx) * gate)
    assert np.allclose(out(block, context, "delta_f_fng"), expected, atol=1e-12)
    assert np.any(np.abs(expected) > 1e-4)
    # Balanced pads (tip = root on average): no imbalance.
    pads[0::3] = 0.002
    block.GetInputPort("pad_readings").FixValue(context, pads)
    assert np.allclose(out(block, context, "delta_f_fng"), 0.0)


def test_delta_x_eq5_pose_error_without_vfb(plant):
    offset = [0.01, -0.02, -0.04, 2.0, -1.0, 10.0]
    p = params(reference="pick", offset=offset, tool_point="finger_3_cup_large")
    block, context = make(plant, p)
    X_off = RigidTransform(RollPitchYaw(np.radians(offset[3:6])), offset[0:3])
    X_target = PICK @ GRASP @ X_off
    X_WP = palm_pose(plant)
    p_WT = X_WP.multiply(lip(2, 0))
    aa = X_target.rotation().multiply(X_WP.rotation().inverse()).ToAngleAxis()
    expected = np.concatenate([X_target.translation() - p_WT, aa.angle() * aa.axis()])
    assert np.allclose(out(block, context, "pose_error"), expected, atol=1e-9)
    assert np.allclose(out(block, context, "delta_x"), expected, atol=1e-9)
    assert np.allclose(out(block, context, "tool_point"), lip(2, 0))


def test_mark_reference_targets_the_camera_over_the_given_mark(plant):
    offset = [0.0, 0.0, 0.08, 180.0, 0.0, 0.0]
    block, context = make(plant, params(reference="mark", offset=offset, tool_point="camera"))
    X_target = MARK @ RigidTransform(RollPitchYaw(np.radians(offset[3:6])), offset[0:3])
    p_WC = palm_pose(plant).multiply(hg.CAMERA_IN_P)
    assert np.allclose(out(block, context, "pose_error")[0:3], X_target.translation() - p_WC)


def test_place_by_mark_corrects_the_given_place_by_what_the_camera_found(plant):
    """C = X_WC (mark ∘ mark_offset)⁻¹; target = C ∘ place ∘ X_PG ∘ offset (offset in part)."""
    mark_offset = [0.0, 0.0, 0.08, 180.0, 0.0, 0.0]
    offset = [0.0, 0.0, 0.015, 0.0, 0.0, 0.0]
    p = params(
        reference="place_by_mark",
        mark_offset=mark_offset,
        offset=offset,
        offset_frame="part",
        tool_point="finger_3_cup_small",
    )
    block, context = make(plant, p)
    X_WP = palm_pose(plant)
    X_WC = X_WP @ RigidTransform(hg.CAMERA_IN_P)
    X_mo = RigidTransform(RollPitchYaw(np.radians(mark_offset[3:6])), mark_offset[0:3])
    C = X_WC @ (MARK @ X_mo).inverse()
    X_target = C @ PLACE @ RigidTransform(offset[0:3]) @ GRASP
    p_WT = X_WP.multiply(lip(2, 1))
    assert np.allclose(
        out(block, context, "pose_error")[0:3], X_target.translation() - p_WT, atol=1e-9
    )
    # The test arm pose is not over the given mark, so the correction is not trivial.
    assert not np.allclose(C.GetAsMatrix4(), np.eye(4))


def test_pick_view_aims_the_camera_at_the_taught_feature(plant):
    """pick_view: target = pick ∘ X_part,F ∘ offset, for the camera tool point."""
    offset = [0.0, 0.0, -0.1, 0.0, 0.0, 0.0]
    p = params(reference="pick_view", offset=offset, tool_point="camera")
    block, context = make(plant, p)
    X_target = PICK @ FEATURE @ RigidTransform(offset[0:3])
    p_WC = palm_pose(plant).multiply(hg.CAMERA_IN_P)
    assert np.allclose(out(block, context, "pose_error")[0:3], X_target.translation() - p_WC)


def test_pick_by_view_corrects_the_given_pick_by_what_the_camera_found(plant):
    """C = X_WC (pick ∘ X_part,F ∘ view_offset)⁻¹; target = C ∘ pick ∘ X_PG ∘ offset."""
    view_offset = [0.0, 0.0, -0.1, 0.0, 0.0, 0.0]
    offset = [0.0, 0.0, -0.015, 0.0, 0.0, 0.0]
    p = params(
        reference="pick_by_view",
        view_offset=view_offset,
        offset=offset,
        tool_point="finger_3_cup_small",
    )
    block, context = make(plant, p)
    X_WP = palm_pose(plant)
    X_WC = X_WP @ RigidTransform(hg.CAMERA_IN_P)
    C = X_WC @ (PICK @ FEATURE @ RigidTransform(view_offset[0:3])).inverse()
    X_target = C @ PICK @ GRASP @ RigidTransform(offset[0:3])
    p_WT = X_WP.multiply(lip(2, 1))
    assert np.allclose(
        out(block, context, "pose_error")[0:3], X_target.translation() - p_WT, atol=1e-9
    )
    assert not np.allclose(C.GetAsMatrix4(), np.eye(4))
    # Had the camera been exactly where the given pick said, C = I: the given pick itself.
    p_plain = params(reference="pick", offset=offset, tool_point="finger_3_cup_small")
    block2, context2 = make(plant, p_plain)
    plain = out(block2, context2, "pose_error")[0:3]
    assert not np.allclose(plain, out(block, context, "pose_error")[0:3])


def _correction_after_a_vision_phase(plant, yaw_seen: bool):
    """(C, X_WE): the vision correction a pick_by_view phase makes right after a vision phase
    whose last valid feature had (or had no) yaw; X_WE is the camera the given pick expected."""
    view_offset = [0.0, 0.0, -0.1, 0.0, 0.0, -15.0]  # [m, deg]
    p = params(reference="pick_by_view", view_offset=view_offset, tool_point="finger_3_cup_small")
    block, context = make(plant, p)
    entry = context.get_mutable_discrete_state(block._s_entry).get_mutable_value()
    entry[28] = 1.0  # the previous phase was a vision phase (_I_VIS)
    vfb = context.get_mutable_discrete_state(block._s_vfb).get_mutable_value()
    vfb[6] = 1.0 if yaw_seen else 0.0
    e = block.GetOutputPort("abstract_data").Eval(context).entry
    C = RigidTransform(RotationMatrix(np.reshape(e[30:39], (3, 3))), e[39:42])
    R_view = RollPitchYaw(0.0, 0.0, math.radians(view_offset[5]))
    X_WE = PICK @ FEATURE @ RigidTransform(R_view, view_offset[0:3])
    return C, X_WE


def test_pick_by_view_keeps_the_given_yaw_when_the_feature_had_none(plant):
    """A feature without a yaw (a disc, a near-square) measured the camera's position and tilt
    only: C keeps them and drops the camera's turn about its optical axis (the view's residual)."""
    X_WC = palm_pose(plant) @ RigidTransform(hg.CAMERA_IN_P)
    seen, X_WE = _correction_after_a_vision_phase(plant, yaw_seen=True)
    assert np.allclose(seen.GetAsMatrix4(), (X_WC @ X_WE.inverse()).GetAsMatrix4(), atol=1e-9)
    unseen, _ = _correction_after_a_vision_phase(plant, yaw_seen=False)
    # The expected camera is moved onto the actual camera's origin and optical axis ...
    assert np.allclose(unseen.multiply(X_WE.translation()), X_WC.translation(), atol=1e-9)
    z_E, z_C = X_WE.rotation().col(2), X_WC.rotation().col(2)
    assert np.allclose(unseen.rotation().multiply(z_E), z_C, atol=1e-9)
    # ... by the shortest turn (about an axis across both optical axes), not about the axis.
    aa = unseen.rotation().ToAngleAxis()
    assert aa.angle() > 0.01 and abs(aa.axis() @ z_E) < 1e-6
    # The camera was turned about its axis against the expected one: the two corrections differ.
    turn = (X_WE.rotation().inverse() @ X_WC.rotation()).ToQuaternion()
    assert abs(turn.z()) > 0.05
    assert not np.allclose(seen.rotation().matrix(), unseen.rotation().matrix(), atol=1e-3)


def test_offset_frame_world_stands_off_straight_up(plant):
    """offset_frame world: the translation is along world axes however the reference tilts."""
    offset = [0.0, 0.0, 0.015, 0.0, 0.0, 0.0]
    p = params(reference="place", offset=offset, offset_frame="world", tool_point="palm")
    block, context = make(plant, p)
    X_target_p = (PLACE @ GRASP).translation() + np.array(offset[0:3])
    p_WP = palm_pose(plant).translation()
    assert np.allclose(out(block, context, "pose_error")[0:3], X_target_p - p_WP, atol=1e-12)
    # In the reference frame instead, the tilted frame moves it sideways too.
    p_ref = params(reference="place", offset=offset, tool_point="palm")
    block2, context2 = make(plant, p_ref)
    along = out(block2, context2, "pose_error")[0:3]
    assert np.linalg.norm(along - (X_target_p - p_WP)) > 1e-4


def test_level_drops_roll_and_pitch_keeping_the_heading():
    """abstraction.level: the least rotation that puts the approach axis on the vertical."""
    from drake_kitting.controller.abstraction import level

    X = RigidTransform(RollPitchYaw(math.pi + 0.026, -0.017, 0.5), [0.4, 0.1, 0.03])
    L = level(X)
    R = L.rotation().matrix()
    assert np.allclose(R[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    assert np.allclose(L.translation(), X.translation(), atol=0.0)
    # The least rotation: by the tilt itself (acos of the approach axis' vertical part).
    tilt = math.acos(-X.rotation().matrix()[2, 2])
    assert L.rotation().InvertAndCompose(X.rotation()).ToAngleAxis().angle() == pytest.approx(tilt)
    # The heading: the x axis' bearing, to second order in the tilt (3e-4 rad here).
    bearing = [math.atan2(M.rotation().matrix()[1, 0], M.rotation().matrix()[0, 0]) for M in (X, L)]
    assert abs(bearing[1] - bearing[0]) < 5e-4
    flat = RigidTransform(RollPitchYaw(math.pi, 0.0, 0.5), [0.4, 0.1, 0.03])
    assert level(flat).rotation().InvertAndCompose(flat.rotation()).IsNearlyIdentity(1e-12)


def test_level_given_phase_targets_the_given_place_without_its_tilt(plant):
    """A ``level_given`` phase's target: the given place turned upright about its origin, ∘ grasp:
    the grasp point where it lies in the part on the level frame, not turned with the given tilt
    (levelled after composing, it stayed 0.4 mm aside here)."""
    from drake_kitting.controller.abstraction import level

    p = params(reference="place", tool_point="palm", level=True, level_given=True)
    block, context = make(plant, p)
    target = level(level(PLACE) @ GRASP)
    # The grasp point as it lies in the part, on the level frame: 30 mm straight up.
    expected = PLACE.translation() + level(PLACE).rotation() @ GRASP.translation()
    assert np.allclose(target.translation(), expected, atol=1e-12)
    assert expected[2] - PLACE.translation()[2] == pytest.approx(0.03, abs=1e-12)
    assert np.linalg.norm(expected - level(PLACE @ GRASP).translation()) > 0.4e-3
    X_WP = palm_pose(plant)
    assert np.allclose(
        out(block, context, "pose_error")[0:3],
        target.translation() - X_WP.translation(),
        atol=1e-12,
    )
    e = out(block, context, "pose_error")[3:6]
    R_err = target.rotation().multiply(X_WP.rotation().inverse())
    aa = R_err.ToAngleAxis()
    assert np.allclose(e, aa.angle() * aa.axis(), atol=1e-9)
    tilted = out(*make(plant, params(reference="place", tool_point="palm")), "pose_error")
    assert np.linalg.norm(tilted[3:6] - e) > 0.01  # PLACE's 0.02 rad pitch, dropped


def test_plain_level_turns_the_composed_target_upright_about_its_own_origin(plant):
    """Without ``level_given`` the target is the given place ∘ grasp, turned upright about the
    grasp point: its position is the tilted composition's (the small cup's and 3-finger
    places)."""
    from drake_kitting.controller.abstraction import level

    block, context = make(plant, params(reference="place", tool_point="palm", level=True))
    X_WP = palm_pose(plant)
    target = level(PLACE @ GRASP)
    assert np.allclose(
        out(block, context, "pose_error")[0:3],
        target.translation() - X_WP.translation(),
        atol=1e-12,
    )


def test_camera_enable_selects_the_feature():
    mark = params(i_VFB=1)
    part = params(i_VFB=1, camera_feature="part")
    off = params(camera_feature="part")
    assert [mark.camera_enable[0], part.camera_enable[0], off.camera_enable[0]] == [1.0, 2.0, 0.0]


def test_delta_x_eq5_switches_to_the_camera_with_i_vfb(plant):
    K_cam = np.diag([5e-4, 4e-4, 0.0, 0.0, 0.0, 0.8])
    p = params(reference="place", i_VFB=1, K_cam=np.diag(K_cam).tolist())
    cam = np.array([1.0, 12.0, -7.0, 0.05, 1.0])
    block, context = make(plant, p, camera_features=cam)
    R_WP = palm_pose(plant).rotation().matrix()
    dcam = np.zeros(6)
    dcam[0:3] = R_WP @ [cam[1], cam[2], 0.0]
    dcam[3:6] = R_WP @ [0.0, 0.0, cam[3]]
    assert np.allclose(out(block, context, "delta_x"), K_cam @ dcam, atol=1e-12)
    assert out(block, context, "camera_valid")[0] == 1.0
    # The given-pose error is still computed (for logs) but does not enter Δx.
    assert np.linalg.norm(out(block, context, "pose_error")) > 0.01
    # No feature: Δx = 0, and the block says so.
    block.GetInputPort("camera_features").FixValue(context, np.array([0.0, 12.0, -7.0, 0.05, 1.0]))
    assert np.allclose(out(block, context, "delta_x"), 0.0)
    assert out(block, context, "camera_valid")[0] == 0.0


def test_current_reference_is_latched_at_phase_entry(plant):
    p = params(reference="current", offset=[0, 0, -0.03, 0, 0, 0], tool_point="palm")
    block, context = make(plant, p)
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.0025)  # a few ticks: the entry pose is latched
    e0 = out(block, context, "pose_error")
    X_WP0 = palm_pose(plant)
    assert np.allclose(e0[0:3], X_WP0.rotation().matrix() @ [0, 0, -0.03], atol=1e-12)
    # The arm moves: the target stays where it was at entry.
    q1 = Q_ARM + np.array([0.01, -0.02, 0.01, 0.0, 0.01, 0.0])
    block.GetInputPort("arm_position").FixValue(context, q1)
    simulator.AdvanceTo(0.006)
    X_WP1 = palm_pose(plant, q1)
    expected = X_WP0.multiply(np.array([0, 0, -0.03])) - X_WP1.translation()
    assert np.allclose(out(block, context, "pose_error")[0:3], expected, atol=1e-12)
    # A new phase (new key) latches anew: the error is back to the offset alone.
    p2 = params(key_index=1, reference="current", offset=[0, 0, -0.03, 0, 0, 0], tool_point="palm")
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p2))
    e2 = out(block, context, "pose_error")
    assert np.allclose(e2[0:3], X_WP1.rotation().matrix() @ [0, 0, -0.03], atol=1e-12)


def test_v_arm_norm_is_the_tool_point_speed_and_qdot_norm_the_mean_joint_speed(plant):
    v_arm = np.array([0.1, -0.05, 0.08, 0.02, -0.1, 0.3])
    v_fingers = np.array([0.1, -0.2, 0.0, 0.4, -0.3, 0.05])
    rho = 0.05
    p = params(tool_point="finger_1_cup_small")
    block, context = make(
        plant,
        p,
        ControllerConfig(rotation_radius=rho, k_tilt=0.0),
        arm_velocity=v_arm,
        finger_velocity=v_fingers,
    )
    # Finite differences of the tool point's pose along the joint velocity.
    h = 1e-7
    X0, X1 = palm_pose(plant), palm_pose(plant, Q_ARM + h * v_arm)
    p_PT = lip(0, 1)
    v = (X1.multiply(p_PT) - X0.multiply(p_PT)) / h
    aa = X1.rotation().multiply(X0.rotation().inverse()).ToAngleAxis()
    w = aa.angle() * aa.axis() / h
    expected = math.sqrt(v @ v + rho**2 * (w @ w))
    assert out(block, context, "v_arm_norm")[0] == pytest.approx(expected, rel=1e-5)
    assert out(block, context, "qdot_act_norm")[0] == pytest.approx(np.mean(np.abs(v_fingers)))
    assert np.allclose(out(block, context, "q_act"), Q_FINGERS)


def test_suction_sealed_is_read_in_phases_that_check_the_vacuum(plant):
    pressure = np.array([55.0, 2.0, 31.0, 29.0, 0.0, 60.0])
    p = params(require_vacuum=["finger_1_cup_large"])
    block, context = make(plant, p, suction_pressure=pressure)
    assert np.array_equal(out(block, context, "suction_sealed"), [1, 0, 1, 0, 0, 1])


def test_tare_zeroes_f_hnd_at_phase_entry(plant):
    pads = np.zeros(18)
    pads[0::3] = 0.001
    p = params(f_hnd_tare=True)
    block, context = make(plant, p, pad_readings=pads)
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.002)
    assert np.allclose(out(block, context, "f_hnd"), 0.0)
    pads2 = pads.copy()
    pads2[0] += 0.002
    block.GetInputPort("pad_readings").FixValue(context, pads2)
    block_ref, context_ref = make(plant, params(), pad_readings=pads2)
    block_zero, context_zero = make(plant, params(), pad_readings=pads)
    expected = out(block_ref, context_ref, "f_hnd") - out(block_zero, context_zero, "f_hnd")
    assert np.allclose(out(block, context, "f_hnd"), expected, atol=1e-12)


def test_a_carried_tare_is_the_phase_befores(plant):
    """With ``f_hnd_tare_carry`` the next phase reads f_hnd against the tare the phase before
    latched at its entry (a push continued across the two keeps its stop); without it, against
    its own entry."""
    pads = np.zeros(18)
    pads[0::3] = 0.001
    block, context = make(plant, params(0, f_hnd_tare=True), pad_readings=pads)
    simulator = Simulator(block, context)
    simulator.AdvanceTo(0.002)  # the first phase's tare: these pads
    pushed = pads.copy()
    pushed[0] += 0.002  # a wall's push builds up in the first phase
    block.GetInputPort("pad_readings").FixValue(context, pushed)
    f_push = out(block, context, "f_hnd").copy()
    assert np.linalg.norm(f_push) > 1e-4
    for carry, expected in ((True, f_push), (False, np.zeros(6))):
        block2, context2 = make(plant, params(0, f_hnd_tare=True), pad_readings=pads)
        sim2 = Simulator(block2, context2)
        sim2.AdvanceTo(0.002)
        block2.GetInputPort("pad_readings").FixValue(context2, pushed)
        nxt = params(1, f_hnd_tare=True, f_hnd_tare_carry=carry)
        block2.GetInputPort("phase_parameters").FixValue(context2, Value[object](nxt))
        sim2.AdvanceTo(0.004)  # the next phase's entry latched, on the wall
        assert np.allclose(out(block2, context2, "f_hnd"), expected, atol=1e-12)
    assert not params(f_hnd_tare_carry=True).f_hnd_tare_carry  # nothing to carry untared


def test_f_hnd_tilt_false_drops_the_cups_tilt_term(plant):
    pads = np.zeros(18)
    pads[0::3] = 0.001
    pads[2::3] = 0.05  # every cup tilted (tilt_y)
    config = ControllerConfig(k_tilt=0.3)
    with_tilt = out(*make(plant, params(), config, pad_readings=pads), "f_hnd")
    push_only = out(*make(plant, params(f_hnd_tilt=False), config, pad_readings=pads), "f_hnd")
    eq6 = out(*make(plant, params(), ControllerConfig(k_tilt=0.0), pad_readings=pads), "f_hnd")
    assert np.allclose(push_only, eq6, atol=1e-12)
    assert np.linalg.norm(with_tilt - eq6) > 1e-4


@pytest.mark.parametrize("tilt", [0.05, -0.05])
def test_f_hnd_z_larger_takes_the_larger_upward_push_of_the_two_tared_readings(plant, tilt):
    """A touch-down read as a push down by the tilt term still reads upward by the push-in (and
    the other way round); x and y stay the tilt term's. Each reading is tared at entry."""
    config = ControllerConfig(k_tilt=0.3)
    pads = np.zeros(18)
    pads[0::3] = 0.001
    pads2 = pads.copy()
    pads2[0::3] += 0.001  # pushed in further
    pads2[2::3] = tilt  # and tilted, one way or the other

    def tared(**fields):
        block, context = make(plant, params(f_hnd_tare=True, **fields), config, pad_readings=pads)
        Simulator(block, context).AdvanceTo(0.002)  # the entry latched: its tare
        block.GetInputPort("pad_readings").FixValue(context, pads2)
        return out(block, context, "f_hnd")

    with_tilt, push_only = tared(), tared(f_hnd_tilt=False)
    larger = tared(f_hnd_z_larger=True)
    assert with_tilt[2] != pytest.approx(push_only[2])
    assert larger[2] == pytest.approx(max(with_tilt[2], push_only[2]), abs=1e-12)
    assert np.allclose(larger[[0, 1, 3, 4, 5]], with_tilt[[0, 1, 3, 4, 5]], atol=1e-12)
    # Off without the tilt term or the tare (nothing to take the larger of).
    assert not params(f_hnd_z_larger=True).f_hnd_z_larger
    assert not params(f_hnd_z_larger=True, f_hnd_tare=True, f_hnd_tilt=False).f_hnd_z_larger
    # The hold after such a phase (a timeout) reads f_hnd untared: a 6-vector still.
    hold = params(f_hnd_z_larger=True, f_hnd_tare=True).make_hold(1)
    assert not hold.f_hnd_z_larger
    assert out(*make(plant, hold, config, pad_readings=pads2), "f_hnd").shape == (6,)


def test_the_bus_survives_a_context_clone(plant):
    # The bus's vectors are views into one buffer: a cloned context (Drake deep-copies the
    # abstract value) must keep them so, and its own.
    pads = np.zeros(18)
    pads[0::3] = 0.001
    block, context = make(plant, params(reference="pick"), pad_readings=pads)
    bus = block.GetOutputPort("abstract_data")
    d = bus.Eval(context)
    f0, dx0 = d.f_hnd.copy(), d.delta_x.copy()
    clone = context.Clone()
    pads2 = pads.copy()
    pads2[3] = 0.004
    block.GetInputPort("pad_readings").FixValue(clone, pads2)
    block.GetInputPort("arm_position").FixValue(clone, Q_ARM + 0.01)
    d2 = bus.Eval(clone)
    assert d2 is not d
    for name in ("f_hnd", "delta_x", "f_fng", "v_arm_norm", "sealed"):
        assert np.array_equal(
            getattr(d2, name), out(block, clone, name if name != "sealed" else "suction_sealed")
        )
    assert not np.allclose(d2.f_hnd, f0) and not np.allclose(d2.delta_x, dx0)
    assert np.array_equal(bus.Eval(context).f_hnd, f0)  # the original is untouched
    assert np.array_equal(out(block, context, "f_hnd"), f0)


def test_the_tick_s_rotation_vector_equals_the_general_one():
    from drake_kitting.controller.abstraction import (
        _mul_t,
        _rotation_vector_of_difference,
        rotation_vector,
    )

    rng = np.random.default_rng(3)
    for k in range(200):
        rpy = rng.uniform(-np.pi, np.pi, 3) if k % 4 else rng.uniform(-1e-8, 1e-8, 3)
        R_t = RollPitchYaw(rpy).ToRotationMatrix().matrix()
        R = RollPitchYaw(rng.uniform(-np.pi, np.pi, 3)).ToRotationMatrix().matrix()
        if k % 4 == 0:
            R = R_t  # no rotation between them
        if k % 9 == 0:  # about π apart
            R = (RollPitchYaw(0.0, 0.0, np.pi - 1e-6).ToRotationMatrix().matrix() @ R_t.T).T
        e = [0.0, *R_t.ravel().tolist()]
        expected = rotation_vector(_mul_t(R_t.tolist(), R.tolist()))
        assert _rotation_vector_of_difference(e, R.tolist()) == expected
