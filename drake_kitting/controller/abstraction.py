"""抽象データ化 — the abstraction block of Figure 2 (Abe et al. §2.2, §3.3).

Raw data (encoders, pad sensors, suction pressure, camera features) → the abstract data that
mean the same for every part and task. All 6-vectors are ``[linear; angular]`` in the world
frame (the paper's ordering: eq. (6)'s pad normals have entries 4-6 zero).

* **Δx** (eq. 5): Δx = (1 − i_VFB) ΔX + i_VFB K_cam R_arm Δcam.
  ΔX = [p_WT* − p_WT; θ·k] is the target tool pose minus the measured one: position difference
  and the rotation vector of R_WT* R_WTᵀ, both in world. The target T* is the phase's reference
  frame composed with its offset (``phases.py``), latched at phase entry (the upper system's
  poses are read once per phase, as a real controller would).
  Δcam = [du, dv, 0, 0, 0, dyaw] from the camera features (pixels, pixels, rad; the camera's
  axes are the palm's); R_arm = diag(R_WP, R_WP) turns it into world axes; K_cam (per phase)
  converts units. Without a valid feature, the camera term is 0 (and the goal judgement does
  not count the arm as at rest).
* **f_hnd** (eq. 6): ave over the six pads of k_p · n_i · p_i, with p_i the pad push-in reading
  and n_i = −z_C (into the pad: the direction of the contact force on the hand) as a 6-vector
  in world with entries 4-6 zero. With the pads' normals known from the finger angles, this is
  a force sensor built from pads; internal grip forces cancel in the sum.
* **Δf_fng_i** (eq. 7): k_hnd (h_i · Δx_hnd_i) |ave_i(Δp_i)|, with Δp_i = push-in of finger i's
  tip-side (large) cup minus its root-side (small) cup, Δx_hnd_i = fingertip at q_cmd minus
  fingertip at q_act (finger i's commanded minus actual tip position), h_i the unit horizontal
  vector of finger i's plane of motion. The paper leaves the target and the direction of h_i
  open: we take the command q_cmd as the target and h_i pointing *towards the palm axis*
  (closing), so Δf_fng_i > 0 when finger i is held back from its command while closing (it
  presses), and eq. (4)'s −k_fd ∫Δf_fng with k_fd > 0 eases that finger off.
* **f_fng_i**: the pad push-in of finger i (sum of its two cups' readings) [m].
* **q_act**: the finger encoders. **|v_arm|**: the tool point's speed from the arm Jacobian,
  sqrt(|v|² + (ρ |ω|)²) with ρ = ``rotation_radius`` (the paper gives one scalar; turning in
  place is motion too). **|q̇_act|**: mean absolute finger joint speed.

Also output (what the other blocks and the converters need): ``hand_pose`` (X_WP by FK),
``tool_pose`` (X_WT), ``tool_point`` (p_PT, the tool point in the palm frame), ``pose_error``
(ΔX alone, for logs), ``suction_sealed`` (vacuum ≥ threshold per cup), ``camera_valid``.
"""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.controller.parameters import (
    REF_CURRENT,
    REF_NONE,
    REF_PICK,
    TOOL_CUP,
    TOOL_PINCH,
    ControllerConfig,
)
from drake_kitting.controller.robot_model import RobotModel
from drake_kitting.station import hand_geometry as hg

_NF = hg.NUM_FINGERS
_NJ = 2 * _NF


def rotation_vector(R: np.ndarray) -> list[float]:
    """θ·k of a rotation matrix (3x3 array): the axis-angle vector, 0 ≤ θ ≤ π."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    c = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    wx, wy, wz = r21 - r12, r02 - r20, r10 - r01
    theta = math.acos(c)
    if theta < 1e-7:
        return [0.5 * wx, 0.5 * wy, 0.5 * wz]
    if theta > math.pi - 1e-4:  # sin θ → 0: take the axis from Drake's robust conversion
        aa = RotationMatrix(R).ToAngleAxis()
        return (aa.angle() * aa.axis()).tolist()
    k = theta / (2.0 * math.sin(theta))
    return [k * wx, k * wy, k * wz]


class _Data:
    """One tick's abstract data (the cache entry's value; arrays reused between ticks)."""

    def __init__(self):
        self.delta_x = np.zeros(6)
        self.pose_error = np.zeros(6)
        self.f_hnd = np.zeros(6)
        self.delta_f_fng = np.zeros(_NF)
        self.f_fng = np.zeros(_NF)
        self.v_arm_norm = np.zeros(1)
        self.qdot_act_norm = np.zeros(1)
        self.sealed = np.zeros(hg.NUM_CUPS)
        self.camera_valid = np.zeros(1)
        self.p_PT = np.zeros(3)
        self.p_WT = np.zeros(3)
        self.jacobian = np.zeros(36)
        self.X_WP = RigidTransform()
        self.target = np.zeros(13)  # [key, R_WT* (9, row-major), p_WT* (3)]

    def tool_pose(self) -> RigidTransform:
        return RigidTransform(self.X_WP.rotation(), self.p_WT)


class Abstraction(LeafSystem):
    """Raw-layer signals → Δx, f_hnd, Δf_fng, f_fng, q_act, |v_arm|, |q̇_act| (eqs. 5-7).

    Input ports: arm_position (6, rad), arm_velocity (6, rad/s), finger_position (6, rad),
    finger_velocity (6, rad/s), pad_readings (18), suction_pressure (6, kPa),
    camera_features (4: valid, du, dv, dyaw), q_cmd (6, the hand command in force),
    phase_parameters (abstract), pick_pose, place_pose (abstract RigidTransform: the given
    part poses X_W,part, with their errors), grasp_point (abstract RigidTransform X_part,G).

    Output ports: delta_x (6), pose_error (6), f_hnd (6), delta_f_fng (3), f_fng (3),
    q_act (6), v_arm_norm (1), qdot_act_norm (1), hand_pose, tool_pose (abstract
    RigidTransform X_WP, X_WT), tool_point (3: p_PT), tool_jacobian (36: the 6x6 arm
    Jacobian of the tool point, rows [v; ω] in world, row-major; for the twist converter),
    suction_sealed (6), camera_valid (1).

    Discrete state: the target tool pose latched at phase entry (updated every control period).
    The camera features are read only in vision phases and the suction pressure only in phases
    that check the vacuum (otherwise ``camera_valid`` / ``suction_sealed`` read 0).
    """

    def __init__(
        self,
        robot_model: RobotModel | None = None,
        config: ControllerConfig | None = None,
    ):
        super().__init__()
        self._config = config or ControllerConfig()
        self._model = robot_model or RobotModel()
        self._fingers = FingerKinematics()
        c = self._config
        self._k_p_mean = float(c.k_p) / hg.NUM_CUPS
        self._k_hnd = float(c.k_hnd)
        self._rho2 = float(c.rotation_radius) ** 2
        self._vacuum = float(c.vacuum_threshold_kpa)

        vin = self.DeclareVectorInputPort
        self._arm_q = vin("arm_position", 6)
        self._arm_v = vin("arm_velocity", 6)
        self._finger_q = vin("finger_position", _NJ)
        self._finger_v = vin("finger_velocity", _NJ)
        self._pads = vin("pad_readings", hg.NUM_CUPS * hg.READINGS_PER_CUP)
        self._pressure = vin("suction_pressure", hg.NUM_CUPS)
        self._camera = vin("camera_features", 4)
        self._q_cmd = vin("q_cmd", _NJ)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._pick = self.DeclareAbstractInputPort("pick_pose", Value(RigidTransform()))
        self._place = self.DeclareAbstractInputPort("place_pose", Value(RigidTransform()))
        self._grasp = self.DeclareAbstractInputPort("grasp_point", Value(RigidTransform()))

        self._s_target = self.DeclareDiscreteState(np.zeros(13))
        self._cache = self.DeclareCacheEntry(
            "abstract_data",
            ValueProducer(allocate=lambda: Value[object](_Data()), calc=self._compute),
            {self.all_input_ports_ticket(), self.xd_ticket()},
        )
        deps = {self._cache.ticket()}
        cache = self._cache

        def vector_output(name, size, attr):
            def calc(context, output):
                output.SetFromVector(getattr(cache.Eval(context), attr))

            self.DeclareVectorOutputPort(name, size, calc, deps)

        vector_output("delta_x", 6, "delta_x")
        vector_output("pose_error", 6, "pose_error")
        vector_output("f_hnd", 6, "f_hnd")
        vector_output("delta_f_fng", _NF, "delta_f_fng")
        vector_output("f_fng", _NF, "f_fng")
        self.DeclareVectorOutputPort(
            "q_act",
            _NJ,
            lambda context, output: output.SetFromVector(self._finger_q.Eval(context)),
            {self.input_port_ticket(self._finger_q.get_index())},
        )
        vector_output("v_arm_norm", 1, "v_arm_norm")
        vector_output("qdot_act_norm", 1, "qdot_act_norm")
        self.DeclareAbstractOutputPort(
            "hand_pose",
            lambda: Value(RigidTransform()),
            lambda context, output: output.set_value(cache.Eval(context).X_WP),
            deps,
        )
        self.DeclareAbstractOutputPort(
            "tool_pose",
            lambda: Value(RigidTransform()),
            lambda context, output: output.set_value(cache.Eval(context).tool_pose()),
            deps,
        )
        vector_output("tool_point", 3, "p_PT")
        vector_output("tool_jacobian", 36, "jacobian")
        vector_output("suction_sealed", hg.NUM_CUPS, "sealed")
        vector_output("camera_valid", 1, "camera_valid")

        self.DeclarePeriodicDiscreteUpdateEvent(
            self._config.control_period, 0.0, self._latch_target
        )

    @property
    def robot_model(self) -> RobotModel:
        return self._model

    def _latch_target(self, context, discrete_state) -> None:
        key = self._params.Eval(context).key
        if context.get_discrete_state(self._s_target).get_value()[0] != key:
            discrete_state.set_value(self._s_target, self._cache.Eval(context).target)

    def _compute(self, context, value) -> None:
        d = value.get_mutable_value()
        p = self._params.Eval(context)
        model, fk = self._model, self._fingers

        # Kinematics: the palm by FK, the fingers in closed form, the phase's tool point.
        model.set_arm_positions(self._arm_q.Eval(context))
        X_WP = model.palm_pose()
        d.X_WP = X_WP
        R_WP = X_WP.rotation().matrix()
        fk.update(self._finger_q.Eval(context))
        if p.tool_kind == TOOL_CUP:
            d.p_PT[:] = fk.cup_lip(p.tool_finger, p.tool_cup)
        elif p.tool_kind == TOOL_PINCH:
            d.p_PT[:] = fk.pinch_centre(p.pinch_weights_list)
        else:
            d.p_PT[:] = 0.0
        d.p_WT = X_WP.translation() + R_WP @ d.p_PT

        # Δx, eq. (5).
        self._pose_error(context, p, d, R_WP)
        if p.i_VFB:
            cam = self._camera.Eval(context).tolist()
            valid = cam[0] > 0.5
            d.camera_valid[0] = 1.0 if valid else 0.0
            dcam = np.zeros(6)
            if valid:
                dcam[0:3] = R_WP[:, 0] * cam[1] + R_WP[:, 1] * cam[2]  # R_WP [du, dv, 0]
                dcam[3:6] = R_WP[:, 2] * cam[3]  # R_WP [0, 0, dyaw]
                dcam = p.K_cam @ dcam
            d.delta_x = (1.0 - p.i_VFB) * d.pose_error + p.i_VFB * dcam
        else:
            d.camera_valid[0] = 0.0
            d.delta_x = d.pose_error

        # Pads: push-in per cup (cups per finger: large = tip side, small = root side).
        push = self._pads.Eval(context)[0 :: hg.READINGS_PER_CUP].tolist()
        tip_side, root_side = push[0::2], push[1::2]
        per_finger = [a + b for a, b in zip(tip_side, root_side, strict=True)]
        # f_hnd, eq. (6): n = -x_F (into the pad); both cups of a finger share it.
        f_P = np.array(fk.pad_force_direction(per_finger))
        d.f_hnd[0:3] = R_WP @ f_P
        d.f_hnd[0:3] *= self._k_p_mean
        # f_fng_i: finger i's pad push-in.
        d.f_fng[:] = per_finger
        # Δf_fng, eq. (7): k_hnd (h_i · Δx_hnd_i) |ave_i(Δp_i)|.
        gate = self._k_hnd * abs(sum(tip_side) - sum(root_side)) / _NF
        if gate > 0.0:
            hdx = fk.h_dot_tip_error(self._q_cmd.Eval(context))
            d.delta_f_fng[:] = [gate * v for v in hdx]
        else:
            d.delta_f_fng[:] = 0.0

        # |v_arm| from the arm Jacobian at the tool point; |q̇_act|.
        J = model.point_jacobian(d.p_PT)
        d.jacobian[:] = J.reshape(36)
        vx, vy, vz, wx, wy, wz = (J @ self._arm_v.Eval(context)).tolist()
        d.v_arm_norm[0] = math.sqrt(
            vx * vx + vy * vy + vz * vz + self._rho2 * (wx * wx + wy * wy + wz * wz)
        )
        d.qdot_act_norm[0] = np.abs(self._finger_v.Eval(context)).sum() / _NJ
        if p.use_vacuum:
            d.sealed = (self._pressure.Eval(context) >= self._vacuum).astype(float)
        else:
            d.sealed[:] = 0.0

    def _pose_error(self, context, p, d, R_WP) -> None:
        """ΔX of eq. (5) into d.pose_error; d.target gets the target (latched at phase entry)."""
        if p.reference == REF_NONE:
            d.pose_error[:] = 0.0
            d.target[0] = p.key
            return
        latched = context.get_discrete_state(self._s_target).get_value()
        if latched[0] == p.key:
            d.target[:] = latched
        else:  # phase entry: read the reference now
            if p.reference == REF_CURRENT:
                X_WR = d.tool_pose()
            else:
                given = self._pick if p.reference == REF_PICK else self._place
                X_WR = given.Eval(context) @ self._grasp.Eval(context)
            X_target = X_WR @ p.X_RT
            d.target[0] = p.key
            d.target[1:10] = X_target.rotation().matrix().reshape(9)
            d.target[10:13] = X_target.translation()
        e = d.pose_error
        e[0:3] = d.target[10:13] - d.p_WT
        e[3:6] = rotation_vector(d.target[1:10].reshape(3, 3) @ R_WP.T)
