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

Our additions: the phase's speed limits. The linear part is scaled down to |v| ≤ v_max and the
angular part to |ω| ≤ w_max, each keeping its direction (so a large Δx saturates into a straight
approach rather than a distorted one).
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.station import hand_geometry as hg


class ArmCommandGenerator(LeafSystem):
    """f_hnd, Δx, q_act, q̇_cmd → x_cmd (eq. 1), a cached output evaluated once per tick.

    Input ports:
        phase_parameters (abstract), f_hnd (6), delta_x (6), q_act (6, rad),
        qdot_cmd (6, rad/s, from the hand command generator), hand_pose (abstract
        RigidTransform X_WP, the palm's measured pose).
    Output port:
        x_cmd (6): ``[v; ω]`` of the tool point, world frame [m/s, rad/s].
    """

    def __init__(self):
        super().__init__()
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._f_hnd = self.DeclareVectorInputPort("f_hnd", 6)
        self._delta_x = self.DeclareVectorInputPort("delta_x", 6)
        self._q_act = self.DeclareVectorInputPort("q_act", 2 * hg.NUM_FINGERS)
        self._qdot_cmd = self.DeclareVectorInputPort("qdot_cmd", 2 * hg.NUM_FINGERS)
        self._hand_pose = self.DeclareAbstractInputPort("hand_pose", Value(RigidTransform()))
        self._fingers = FingerKinematics()
        self.DeclareVectorOutputPort("x_cmd", 6, self._calc)

    def _calc(self, context, output) -> None:
        p = self._params.Eval(context)
        x = p.r_d.copy()
        if p.use_fh:
            x += p.K_fh @ self._f_hnd.Eval(context)
        if p.use_xa:
            x += p.K_xa @ self._delta_x.Eval(context)
        if p.use_hv:
            x[0:3] -= p.is_hv * self.hv_term(
                self._q_act.Eval(context),
                self._qdot_cmd.Eval(context),
                self._hand_pose.Eval(context).rotation().matrix(),
            )
        limit_twist(x, p.v_max, p.w_max)
        output.SetFromVector(x)

    def hv_term(self, q_act, qdot_cmd, R_WP) -> np.ndarray:
        """ave_i(J(q_act_i) q̇_cmd_i) of eq. (1)-(2) in world axes (3: a velocity)."""
        self._fingers.update(q_act)
        v_P = self._fingers.fingertip_velocities(qdot_cmd).mean(axis=0)
        return R_WP @ v_P


def limit_twist(x: np.ndarray, v_max: float, w_max: float) -> None:
    """Scale (in place) the linear part of ``x`` to norm ≤ v_max and the angular to ≤ w_max."""
    v = float(np.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]))
    if v > v_max:
        x[0:3] *= v_max / v
    w = float(np.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]))
    if w > w_max:
        x[3:6] *= w_max / w
