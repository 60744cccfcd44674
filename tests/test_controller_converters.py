"""Raw-layer converters: twist → joint rates (eq. 3's J⁻¹, damped), finger targets, suction
valves, camera enable."""

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.systems.analysis import Simulator

from drake_kitting.config.phases import phase_from_data
from drake_kitting.controller.abstraction import AbstractData
from drake_kitting.controller.converters import (
    CameraEnable,
    FingerTargets,
    SuctionCommands,
    TwistToJointRates,
    dls_joint_rates,
)
from drake_kitting.controller.parameters import ControllerConfig, PhaseParameters
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.robot.arm_model import RobotModel

HOME = np.array([0.0, -1.8, 1.9, -1.67, -1.5708, 0.0])
P_PT = np.array([-0.085, 0.0, 0.026])  # about finger 3's folded large cup


@pytest.fixture(scope="module")
def model():
    return RobotModel()


def jacobian(model, q, p=P_PT):
    model.set_arm_positions(q)
    return model.point_jacobian(p).copy()


def params(**fields):
    return PhaseParameters.from_phase(0, "p", phase_from_data(fields, "<test>", "phases.p"))


def test_joint_rates_reproduce_the_twist_through_j(model):
    rng = np.random.default_rng(4)
    conv = TwistToJointRates(ControllerConfig(arm_velocity_limit=[100.0] * 6))
    for _ in range(5):
        q = HOME + rng.uniform(-0.4, 0.4, 6)
        J = jacobian(model, q)
        x = np.concatenate([rng.normal(scale=0.1, size=3), rng.normal(scale=0.3, size=3)])
        qdot = conv.joint_rates(J, x)
        assert np.allclose(J @ qdot, x, rtol=1e-9, atol=1e-12)


def test_near_a_singularity_the_rates_are_damped_and_bounded(model):
    q = HOME.copy()
    q[4] = 1e-5  # wrist 2 at zero: wrist 1 and wrist 3 axes align
    J = jacobian(model, q)
    U, s, Vt = np.linalg.svd(J)
    x = 0.1 * U[:, -1] + 0.05 * U[:, 0]  # partly along the lost direction
    damping = 0.02
    qdot = dls_joint_rates(J, x, damping, 0.005)
    assert np.linalg.norm(qdot) <= np.linalg.norm(x) / (2 * damping) + 1e-9
    plain = np.linalg.solve(J, x)
    assert np.linalg.norm(plain) > 100 * np.linalg.norm(qdot)  # what J⁻¹ alone would ask
    # The well-conditioned part of the twist is still produced.
    achieved = J @ qdot
    assert abs(U[:, 0] @ achieved - 0.05) < 1e-3


def test_joint_speed_limits_scale_the_whole_vector(model):
    limit = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    conv = TwistToJointRates(ControllerConfig(arm_velocity_limit=limit.tolist()))
    J = jacobian(model, HOME)
    x = np.array([2.0, -1.0, 0.5, 0.0, 0.0, 1.0])
    qdot = conv.joint_rates(J, x)
    assert np.max(np.abs(qdot) / limit) == pytest.approx(1.0)
    free = np.linalg.solve(J, x)
    assert np.allclose(qdot / np.linalg.norm(qdot), free / np.linalg.norm(free))


def test_twist_converter_system_holds_the_rates_it_computed_at_the_tick(model):
    conv = TwistToJointRates()
    context = conv.CreateDefaultContext()
    d = AbstractData()
    d.jacobian[:] = jacobian(model, HOME)
    x = np.array([0.05, 0.0, -0.02, 0.0, 0.1, 0.0])
    conv.GetInputPort("x_cmd").FixValue(context, x)
    conv.GetInputPort("abstract_data").FixValue(context, Value[object](d))
    port = conv.GetOutputPort("arm_joint_rate_command")
    assert np.allclose(port.Eval(context), 0.0)  # nothing before the first tick
    Simulator(conv, context).AdvanceTo(0.0005)
    assert np.allclose(d.jacobian @ port.Eval(context), x)


def test_finger_targets_clamp_to_the_joint_limits():
    ft = FingerTargets()
    context = ft.CreateDefaultContext()
    q = np.array([2.0, -3.0, -1.0, 0.2, 0.5, 2.5])
    ft.get_input_port().FixValue(context, q)
    out = ft.get_output_port().Eval(context)
    (s_lo, s_hi), (f_lo, f_hi) = hg.SPREAD_LIMITS, hg.FLEX_LIMITS
    assert np.allclose(out, [s_hi, f_lo, s_lo, 0.2, 0.5, f_hi])


def test_suction_commands_and_camera_enable_follow_the_phase():
    p = params(suction=["finger_1_cup_small", "finger_3_cup_large"], i_VFB=1)
    sc, ce = SuctionCommands(), CameraEnable()
    for system in (sc, ce):
        context = system.CreateDefaultContext()
        system.GetInputPort("phase_parameters").FixValue(context, Value[object](p))
        value = system.get_output_port().Eval(context)
        if system is sc:
            assert value.tolist() == [0, 1, 0, 0, 1, 0]
        else:
            assert value.tolist() == [1.0]
