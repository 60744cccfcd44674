"""The arm command generator (eqs. 1, 2) and the hand command generator (eq. 4) as Drake systems,
against hand-computed values."""

import math

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator

from drake_kitting.config.phases import phase_from_data
from drake_kitting.controller.abstraction import AbstractData
from drake_kitting.controller.arm_command_generator import ArmCommandGenerator, braking_speed
from drake_kitting.controller.hand_command_generator import HandCommandGenerator, by_sides
from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.controller.parameters import PhaseParameters
from drake_kitting.robot import hand_geometry as hg

DT = 0.001
R_WP = RollPitchYaw(np.pi, 0.1, 0.4).ToRotationMatrix().matrix()
Q_ACT = np.array([1.0, 0.2, 1.0, 0.3, 0.0, 0.25])


def params(index=0, **fields):
    return PhaseParameters.from_phase(index, "p", phase_from_data(fields, "<test>", "phases.p"))


ZERO6 = np.zeros(6)


def bus(f_hnd=ZERO6, delta_x=ZERO6, q_act=Q_ACT, delta_f_fng=None, f_fng=None):
    d = AbstractData()
    d.f_hnd[:] = f_hnd
    d.delta_x[:] = delta_x
    d.q_act[:] = q_act
    d.R_WP = R_WP
    fk = FingerKinematics()
    fk.update(list(q_act))
    d.fingers = fk
    if delta_f_fng is not None:
        d.delta_f_fng[:] = delta_f_fng
    if f_fng is not None:
        d.f_fng[:] = f_fng
    return d


def x_cmd(p, d, qdot_cmd=ZERO6):
    block = ArmCommandGenerator()
    context = block.CreateDefaultContext()
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p))
    block.GetInputPort("abstract_data").FixValue(context, Value[object](d))
    block.GetInputPort("qdot_cmd").FixValue(context, qdot_cmd)
    return np.asarray(block.GetOutputPort("x_cmd").Eval(context))


def test_eq1_sums_target_velocity_force_and_pose_error_terms():
    K_fh = np.arange(36, dtype=float).reshape(6, 6) * 1e-3
    K_xa = np.diag([3.0, 4.0, 5.0, 1.0, 2.0, 0.5])
    r_d = np.array([0.01, -0.02, 0.03, 0.0, 0.05, -0.01])
    f = np.array([0.5, -0.2, 1.5, 0.0, 0.0, 0.0])
    dx = np.array([0.004, -0.003, 0.002, 0.01, -0.02, 0.005])
    p = params(r_d=r_d.tolist(), K_fh=K_fh.tolist(), K_xa=np.diag(K_xa).tolist(), reference="pick")
    assert np.allclose(x_cmd(p, bus(f, dx)), r_d + K_fh @ f + K_xa @ dx)


def test_ave_term_eq2_follows_the_mean_fingertip_velocity():
    qdot = np.array([0.0, 0.8, 0.0, 0.6, 0.0, 1.0])  # closing
    ave = np.mean(
        [
            hg.fingertip_jacobian(i, Q_ACT[2 * i], Q_ACT[2 * i + 1]) @ qdot[2 * i : 2 * i + 2]
            for i in range(3)
        ],
        axis=0,
    )
    expected = np.concatenate([-R_WP @ ave, np.zeros(3)])
    got = x_cmd(params(is_hv=1), bus(), qdot)
    assert np.allclose(got, expected, atol=1e-12)
    assert np.linalg.norm(expected) > 0.01
    # is_hv = 0 switches the term off.
    assert np.allclose(x_cmd(params(is_hv=0), bus(), qdot), 0.0)


def test_speed_limits_scale_linear_and_angular_parts_keeping_their_directions():
    r_d = [0.6, 0.8, 0.0, 0.0, 3.0, 4.0]  # |v| = 1.0, |ω| = 5.0
    got = x_cmd(params(r_d=r_d, v_max=0.5, w_max=2.0), bus())
    assert np.allclose(got, [0.3, 0.4, 0.0, 0.0, 1.2, 1.6])


@pytest.mark.parametrize("elapsed, expected_speed", [(0.05, 0.2), (0.1, 0.4), (1.0, 0.5)])
def test_speed_limit_ramps_up_at_a_max_after_phase_entry(elapsed, expected_speed):
    p = params(r_d=[0.6, 0.8, 0.0, 0.0, 0.0, 0.0], v_max=0.5, a_max=4.0)
    block = ArmCommandGenerator()
    context = block.CreateDefaultContext()
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p))
    block.GetInputPort("abstract_data").FixValue(context, Value[object](bus()))
    block.GetInputPort("qdot_cmd").FixValue(context, ZERO6)
    block.GetInputPort("phase_start_time").FixValue(context, [2.0])
    context.SetTime(2.0 + elapsed)
    got = np.asarray(block.GetOutputPort("x_cmd").Eval(context))
    assert np.linalg.norm(got[:3]) == pytest.approx(expected_speed)
    assert np.allclose(got[:2] / np.linalg.norm(got[:2]), [0.6, 0.8])


@pytest.mark.parametrize(
    "distance, expected_speed",
    # min(v_max 1.5, √(2 · 8 · d + (8/20)²) − 8/20): below K_xa Δx = 20 d everywhere.
    [(0.2, 1.4330302779823363), (0.1, 0.9266499161421599),
     (0.05, 0.5797958971132713), (0.02, 0.2928203230275509)],
)  # fmt: skip
def test_speed_limit_falls_towards_the_target_at_d_max(distance, expected_speed):
    # K_xa Δx = 20 |Δx|, d_max = 8, holding a part by suction: the braking limit blends into
    # K_xa Δx (braking_speed); in other phases the plain √(2 d_max |Δx|), met by K_xa Δx.
    direction = np.array([0.6, 0.0, -0.8])
    delta_x = np.concatenate([distance * direction, np.zeros(3)])
    cup = ["finger_3_cup_large"]
    p = params(K_xa=20.0, v_max=1.5, d_max=8.0, reference="place", suction=cup, hold_vacuum=cup)
    got = x_cmd(p, bus(delta_x=delta_x))
    assert np.linalg.norm(got[:3]) == pytest.approx(expected_speed)
    assert np.allclose(got[:3] / np.linalg.norm(got[:3]), direction)
    free = x_cmd(params(K_xa=20.0, v_max=1.5, d_max=8.0, reference="place"), bus(delta_x=delta_x))
    expected_free = min(1.5, math.sqrt(16.0 * distance), 20.0 * distance)
    assert np.linalg.norm(free[:3]) == pytest.approx(expected_free)
    # Without d_max: K_xa Δx up to v_max.
    plain = x_cmd(params(K_xa=20.0, v_max=1.5, reference="place"), bus(delta_x=delta_x))
    assert np.linalg.norm(plain[:3]) == pytest.approx(min(1.5, 20.0 * distance))


@pytest.mark.parametrize("gain", [15.0, 30.0])
def test_braking_never_decelerates_harder_than_d_max(gain):
    """Followed from 1.2 m/s to the target, the limit's deceleration stays ≤ d_max; the plain
    √(2 d |Δx|) met by K |Δx| jumps to 2 d_max where they cross."""
    d_max, dt = 4.0, 1e-4

    def peak(limit):
        x, v, worst = 0.3, 1.2, 0.0
        while x > 1e-4:
            v_new = min(1.2, limit(x))
            worst = max(worst, (v - v_new) / dt)
            v = v_new
            x -= v * dt
        return worst

    assert peak(lambda x: braking_speed(d_max, gain, x)) <= d_max * 1.01
    assert peak(lambda x: min(math.sqrt(2 * d_max * x), gain * x)) > 1.9 * d_max


def test_r_d_in_a_given_frame_is_rotated_into_world():
    d = bus()
    R = RollPitchYaw(0.0, 0.0, 0.7).ToRotationMatrix().matrix()
    d.R_rd = R
    p = params(reference="place", r_d_frame="place", r_d=[-0.02, -0.01, 0, 0, 0, 0.1])
    got = x_cmd(p, d)
    assert np.allclose(got[0:3], R @ [-0.02, -0.01, 0.0])
    assert np.allclose(got[3:6], R @ [0.0, 0.0, 0.1])


# ------------------------------------------------------------------------------- eq. (4), hand


def hand_system(p, delta_f_fng, f_fng, q0=Q_ACT):
    block = HandCommandGenerator(DT)
    context = block.CreateDefaultContext()
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p))
    block.GetInputPort("abstract_data").FixValue(
        context, Value[object](bus(q_act=q0, delta_f_fng=delta_f_fng, f_fng=f_fng))
    )
    simulator = Simulator(block, context)
    simulator.Initialize()  # the command starts at the measured fingers
    return block, context, simulator


def q_cmd(block, context):
    return np.asarray(block.GetOutputPort("q_cmd").Eval(context))


def test_eq4_integrates_both_terms_over_n_ticks():
    q_d = np.array([0.9, 0.25, 1.1, 0.35, 0.05, 0.3])
    k_fd = np.array([0.0, 2.0, 0.1, 3.0, 0.0, 1.5])
    k_ff = np.array([0.0, -40.0, 0.0, -25.0, 5.0, -30.0])
    f_ref = np.array([0.002, 0.001, 0.0015])
    df, f = np.array([0.3, -0.2, 0.1]), np.array([0.001, 0.0025, 0.0])
    p = params(q_d=q_d.tolist(), k_fd=k_fd.tolist(), k_ff=k_ff.tolist(), f_fng_ref=f_ref.tolist())
    p.qdot_max = 1e3  # no rate limit in this test
    block, context, sim = hand_system(p, df, f)
    n = 40
    sim.AdvanceTo(n * DT - 1e-9)  # updates at t = 0, dt, ..., (n-1) dt: n ticks
    finger = np.repeat(np.arange(3), 2)
    expected = q_d - k_fd * (n * DT * df[finger]) + k_ff * (n * DT * (f - f_ref)[finger])
    assert np.allclose(q_cmd(block, context), expected, atol=1e-12)
    i_df, i_f = block.integrals(context)
    assert np.allclose(i_df, n * DT * df) and np.allclose(i_f, n * DT * (f - f_ref))


def test_grip_sides_integrate_the_squeeze_and_the_share_within_a_side_not_the_balance():
    # Fingers 1 and 2 oppose 3; the readings as a rigid part with finger 3's pad reading 30 %
    # high would give them at the set-points' forces. Per finger, 1 and 2 would close and 3
    # open (the fingers drift together); by sides, all three move with the mean error S.
    k_ff = [0.0, -40.0] * 3
    f_ref = np.array([0.00075, 0.00075, 0.0015])
    f = np.array([0.0007, 0.0009, 0.0018])
    p = params(q_d=[0.0, 0.3] * 3, k_ff=k_ff, f_fng_ref=f_ref.tolist(), grip_sides=[[1, 2], [3]])
    p.qdot_max = 1e3
    assert p.grip_sides == ((0, 1), (2,))
    block, context, sim = hand_system(p, np.zeros(3), f)
    n = 30
    sim.AdvanceTo(n * DT - 1e-9)
    e = f - f_ref
    squeeze = e.mean()
    share = (e[0] - e[1]) / 2.0
    expected_e = np.array([squeeze + share, squeeze - share, squeeze])
    assert np.allclose(block.integrals(context)[1], n * DT * expected_e, atol=1e-15)
    assert np.allclose(q_cmd(block, context)[1::2], 0.3 - 40.0 * n * DT * expected_e)
    # The sides' balance is left out: the errors' component that closes 1, 2 and opens 3.
    drift = np.array([1.0, 1.0, -1.0])
    assert np.dot(expected_e, drift) != pytest.approx(np.dot(e, drift))
    # Two facing fingers (the 2-finger pinch): both take S, finger 3 (no side) its own.
    p2 = params(k_ff=k_ff, f_fng_ref=f_ref.tolist(), grip_sides=[[1], [2]])
    out = by_sides(p2.grip_sides, tuple(e))
    assert np.allclose(out, [e[:2].mean(), e[:2].mean(), e[2]])


def test_eq4_integrals_reset_on_phase_entry_and_current_q_d_continues_the_command():
    k_ff = [0.0, -50.0] * 3
    p0 = params(0, q_d=[0.0, 0.3] * 3, k_ff=k_ff, f_fng_ref=0.002)
    p0.qdot_max = 1e3
    block, context, sim = hand_system(p0, np.zeros(3), np.zeros(3))
    sim.AdvanceTo(0.0195)  # 20 ticks: f = 0 < f_ref → the fingers close by 50 · 0.02 · 0.002
    q_end = q_cmd(block, context).copy()
    assert np.allclose(q_end[1::2], 0.3 + 50 * 0.02 * 0.002)
    # Next phase: q_d taken from the command in force, integrals from zero.
    p1 = params(1, k_ff=k_ff, f_fng_ref=0.002)  # no q_d: the command in force
    p1.qdot_max = 1e3
    block.GetInputPort("phase_parameters").FixValue(context, Value[object](p1))
    sim.AdvanceTo(0.0295)  # 10 ticks into the new phase
    assert np.allclose(q_cmd(block, context)[1::2], q_end[1::2] + 50 * 0.01 * 0.002)
    assert np.allclose(block.integrals(context)[1], -0.01 * 0.002)


def test_q_cmd_is_rate_limited_and_qdot_cmd_is_that_rate():
    q0 = np.zeros(6)
    p = params(q_d=[0.0, 1.0] * 3, qdot_max=2.0)
    block, context, sim = hand_system(p, np.zeros(3), np.zeros(3), q0=q0)
    sim.AdvanceTo(0.0095)  # 10 ticks
    assert np.allclose(q_cmd(block, context)[1::2], 10 * 2.0 * DT)
    assert np.allclose(block.GetOutputPort("qdot_cmd").Eval(context)[1::2], 2.0)
    assert np.allclose(block.GetOutputPort("qdot_cmd").Eval(context)[0::2], 0.0)


def test_anti_windup_freezes_the_integral_of_a_finger_at_its_limit():
    upper_flex = hg.FLEX_LIMITS[1]
    p = params(q_d=[0.0, upper_flex - 0.001] * 3, k_ff=[0.0, -100.0] * 3, f_fng_ref=0.01)
    p.qdot_max = 1e3
    block, context, sim = hand_system(p, np.zeros(3), np.zeros(3))
    sim.AdvanceTo(0.05)
    q = q_cmd(block, context)
    assert np.all(q[1::2] <= upper_flex + 1e-12)
    # The integral stopped once the target reached the limit (1 ms of 0.01 · 100 = 0.001 rad).
    assert np.all(np.abs(block.integrals(context)[1]) <= 2 * DT * 0.01 + 1e-12)


def test_a_q_d_just_past_a_joint_limit_still_regulates_the_grip():
    """The 2-finger pinch's close sets its spread to -0.5236, just past the spread limit -π/6:
    the ramp aims at the limit, so the grip integrals run (they froze for the whole phase, and
    the close drove the pads to their stop)."""
    lower_spread = hg.SPREAD_LIMITS[0]
    q_d = [lower_spread - 2e-6, 0.15, lower_spread - 2e-6, 0.15, 0.0, -2.0944]
    p = params(q_d=q_d, k_ff=[0.0, -1500.0, 0.0, -1500.0, 0.0, 0.0], f_fng_ref=[0.0015] * 3)
    block, context, sim = hand_system(p, np.zeros(3), np.array([0.004, 0.004, 0.0]))
    n = 20
    sim.AdvanceTo(n * DT - 1e-9)
    i_f = block.integrals(context)[1]
    assert np.allclose(i_f[:2], n * DT * (0.004 - 0.0015))  # pushed in past f_ref: integrating
    assert np.all(q_cmd(block, context)[0::2][:2] >= lower_spread)


def test_no_integral_terms_means_q_cmd_goes_to_q_d():
    q_d = [0.2, -1.5708, 0.0, -2.0, -0.1, 0.4]
    p = params(q_d=q_d, qdot_max=100.0)
    block, context, sim = hand_system(p, np.ones(3), np.ones(3))
    sim.AdvanceTo(0.05)
    assert np.allclose(q_cmd(block, context), q_d)


@pytest.mark.parametrize("hold", [False, True])
def test_hold_parameters_keep_the_fingers_where_they_are(hold):
    base = params(0, q_d=[0.0, 0.5] * 3, k_ff=[0.0, -50.0] * 3, f_fng_ref=0.002)
    p = base.make_hold(1) if hold else base
    p.qdot_max = 1e3
    block, context, sim = hand_system(p, np.zeros(3), np.zeros(3))
    sim.AdvanceTo(0.02)
    moved = not np.allclose(q_cmd(block, context), Q_ACT)
    assert moved != hold
