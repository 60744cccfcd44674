"""アーム指令値生成 — the arm command generator of Figure 2: eqs. (1), (2) of Abe et al. (§2.3.2).

    x_cmd = r_d + K_fh f_hnd + K_xa Δx − is_hv · ave_i( J(q_act_i) q̇_cmd_i )              (1)
    ave_i(a_i) = (1/n_f) Σ_i a_i                                                           (2)

x_cmd is the "position/orientation error correction velocity": a twist of the phase's tool
point, ``[v; ω]`` (linear first, as the paper's 6-vectors) in the world frame [m/s, rad/s].
J(q_i) maps finger i's joint rates to its fingertip velocity in the palm frame P
(``hand_geometry.fingertip_jacobian``); the average is turned into world axes with the palm's
measured orientation R_WP and enters the linear part only (a velocity; the angular part of the
term is 0). Sign: when the fingertips move towards the work (+z_P) relative to the palm, the
arm moves the other way, so the fingertips keep their height while the fingers pinch — the
paper's purpose for the term.

Our additions: r_d may be given in another frame's axes (``r_d_frame``: the target tool frame
or a given pose's, e.g. "towards the guide's corner" of a fixture whose pose is given); the
phase's speed limits, with an optional ramp of the linear limit at phase entry
(v_lim = min(v_max, a_max · (t − t_entry)); ``a_max`` = 0: none) and a braking limit towards
the target (v_lim ≤ √(2 d_max |Δx_lin| + (d_max/K)²) − d_max/K, Δx_lin the linear part of eq.
(5)'s Δx, K the largest linear gain of K_xa in phases that hold a part by suction, else 0:
:func:`braking_speed`; ``d_max`` = 0: none): a trapezoidal speed profile. The linear part is
scaled down to |v| ≤ v_lim and the angular part to |ω| ≤ w_max, each keeping its direction
(so a large Δx saturates into a straight approach rather than a distorted one).
"""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem

from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.robot import hand_geometry as hg


class ArmCommandGenerator(LeafSystem):
    """f_hnd, Δx, q_act, q̇_cmd → x_cmd (eq. 1), a cached output evaluated once per tick.

    Input ports:
        phase_parameters (abstract), abstract_data (abstract ``AbstractData`` from the
        abstraction: f_hnd, Δx, the finger kinematics at q_act and the palm's orientation R_WP
        are read from it),
        qdot_cmd (6, rad/s, from the hand command generator),
        phase_start_time (1, s, from the goal judgement: t_entry of the speed ramp).
        The phase parameters are read from the bus (``AbstractData.params``: the abstraction's
        own phase_parameters input, the same extractor output): one evaluation less per tick;
        the phase_parameters port is read only when the bus carries none (one built by hand).
    Output port:
        x_cmd (6): ``[v; ω]`` of the tool point, world frame [m/s, rad/s].
    """

    def __init__(self):
        super().__init__()
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._data = self.DeclareAbstractInputPort("abstract_data", Value[object](None))
        self._qdot_cmd = self.DeclareVectorInputPort("qdot_cmd", 2 * hg.NUM_FINGERS)
        self._t_entry = self.DeclareVectorInputPort("phase_start_time", 1)
        self._fingers = FingerKinematics()
        self._eval_params, self._eval_data = self._params.EvalAbstract, self._data.EvalAbstract
        self._eval_qdot_cmd = self._qdot_cmd.Eval
        self.DeclareVectorOutputPort("x_cmd", 6, self._calc)

    def _calc(self, context, output) -> None:
        d = self._eval_data(context).get_value()
        p = d.phase_parameters(self._eval_params, context)
        qdot_cmd = self._eval_qdot_cmd(context) if p.use_hv else None
        ramp_time = None
        if p.a_max > 0.0:
            ramp_time = context.get_time() - self._t_entry.Eval(context)[0]
        output.SetFromVector(
            self._command(
                p, d.f_hnd, d.delta_x, d.fingers, d.R_WP_rows, qdot_cmd, d.R_rd, ramp_time
            )
        )

    def command(self, p, f_hnd, delta_x, fingers, R_WP, context=None, qdot_cmd=None, R_rd=None):
        """Eq. (1) for given abstract data (the output's calculation; also for tests).

        ``fingers``: a :class:`FingerKinematics` updated to q_act (or the six angles q_act).
        ``R_rd``: the rotation of the frame r_d is given in (when not the world)."""
        if p.use_hv and qdot_cmd is None:
            qdot_cmd = self._qdot_cmd.Eval(context)
        ramp_time = None
        if p.a_max > 0.0 and context is not None:
            ramp_time = context.get_time() - self._t_entry.Eval(context)[0]
        return np.array(self._command(p, f_hnd, delta_x, fingers, R_WP, qdot_cmd, R_rd, ramp_time))

    def _command(self, p, f_hnd, delta_x, fingers, R_WP, qdot_cmd, R_rd, ramp_time) -> list:
        """Eq. (1) on plain floats (a 6-list); gains' zero entries are skipped."""
        if p.r_d_frame:
            R = R_rd.tolist()
            r = p.r_d_list
            x = [*_mul(R, r[0:3]), *_mul(R, r[3:6])]
        else:
            x = p.r_d_list.copy()
        if p.use_fh:
            f = f_hnd.tolist()
            for i, j, k in p.K_fh_terms:  # rows with one nonzero gain (diagonal K_fh)
                x[i] += k * f[j]
            for i, terms in p.K_fh_rows:
                x[i] += sum([k * f[j] for j, k in terms])
        if p.use_xa:
            dx = delta_x.tolist()
            for i, j, k in p.K_xa_terms:
                x[i] += k * dx[j]
            for i, terms in p.K_xa_rows:
                x[i] += sum([k * dx[j] for j, k in terms])
        if p.use_hv:
            hx, hy, hz = self._hv(fingers, qdot_cmd, R_WP)
            is_hv = p.is_hv
            x[0] -= is_hv * hx
            x[1] -= is_hv * hy
            x[2] -= is_hv * hz
        v_max = p.v_max
        if ramp_time is not None:
            v_max = min(v_max, max(p.a_max * ramp_time, 1e-3))
        if p.d_max > 0.0:
            distance = math.hypot(delta_x[0], delta_x[1], delta_x[2])
            v_max = min(v_max, max(braking_speed(p.d_max, p.brake_gain, distance), 1e-3))
        _limit(x, v_max, p.w_max)
        return x

    def hv_term(self, fingers, qdot_cmd, R_WP) -> np.ndarray:
        """ave_i(J(q_act_i) q̇_cmd_i) of eqs. (1)-(2) in world axes (3: a velocity).

        ``fingers``: a :class:`FingerKinematics` at q_act, or the six angles q_act."""
        return np.array(self._hv(fingers, qdot_cmd, R_WP))

    def _hv(self, fingers, qdot_cmd, R_WP) -> list:
        if not isinstance(fingers, FingerKinematics):
            self._fingers.update(list(fingers))
            fingers = self._fingers
        R = R_WP.tolist() if isinstance(R_WP, np.ndarray) else R_WP
        return _mul(R, fingers.mean_fingertip_velocity(qdot_cmd))


def _mul(R, v) -> list:
    """R v for a 3x3 nested list R and a 3-sequence v."""
    x, y, z = v
    r0, r1, r2 = R
    return [
        r0[0] * x + r0[1] * y + r0[2] * z,
        r1[0] * x + r1[1] * y + r1[2] * z,
        r2[0] * x + r2[1] * y + r2[2] * z,
    ]


def braking_speed(d_max: float, gain: float, distance: float) -> float:
    """The braking limit at ``distance`` [m] from the target: the speed from which a deceleration
    of ``d_max`` [m/s²] stops there, blended into the phase's proportional approach (``gain``
    [1/s], the largest linear gain of K_xa, in phases that hold a part by suction; 0: the plain
    √(2 d_max |Δx|))::

        v_lim = √(2 d_max |Δx| + (d_max / K)²) − d_max / K

    It decelerates the tool no harder than d_max all the way (−dv/dt = d_max v / (v + d_max / K))
    and ends as K |Δx| near the target. Our addition; the plain √(2 d_max |Δx|) is crossed by
    K |Δx| at |Δx| = 2 d_max / K², where the deceleration jumps to K v = 2 d_max: measured on
    generated small-suction parts, the braking at the end of the transfer twisted parts held off
    their centre of mass by 3-55° in the cup, 0.1-10° with this limit."""
    if gain <= 0.0:
        return math.sqrt(2.0 * d_max * distance)
    blend = d_max / gain
    return math.sqrt(2.0 * d_max * distance + blend * blend) - blend


def _limit(x: list, v_max: float, w_max: float) -> None:
    """:func:`limit_twist` on a 6-list."""
    x0, x1, x2, x3, x4, x5 = x
    v = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    if v > v_max:
        s = v_max / v
        x[0], x[1], x[2] = x0 * s, x1 * s, x2 * s
    w = math.sqrt(x3 * x3 + x4 * x4 + x5 * x5)
    if w > w_max:
        s = w_max / w
        x[3], x[4], x[5] = x3 * s, x4 * s, x5 * s


def limit_twist(x: np.ndarray, v_max: float, w_max: float) -> None:
    """Scale (in place) the linear part of ``x`` to norm ≤ v_max and the angular to ≤ w_max."""
    x0, x1, x2, x3, x4, x5 = x.tolist()
    v = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    if v > v_max:
        x[0:3] *= v_max / v
    w = math.sqrt(x3 * x3 + x4 * x4 + x5 * x5)
    if w > w_max:
        x[3:6] *= w_max / w
