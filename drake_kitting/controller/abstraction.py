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
  a force sensor built from pads; internal grip forces cancel in the sum. Our extension
  (``ControllerConfig.k_tilt``; 0 gives eq. (6) exactly): + k_t (tilt_y z_F + tilt_x y_F) per
  cup, the tangential force that tilts a lip-centred cup (a held part pushed against a guide's
  side does not push the cup in, it tilts it).
  In a phase with ``f_hnd_z_larger`` (and a tare), f_hnd z is the larger of the two tared
  readings' z, with and without the tilt term: a touch-down is an upward push, and a cup held
  tilted that turns on to its limit as the seat pushes the part up reads it, in the tilt term, as
  a push down (measured on generated 3-finger tubes: f_hnd z fell from 0.2 to -2 while the arm
  pressed on, the pads slipped and the part was shoved 7 mm; the push-in read the touch-down).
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
``tool_pose`` (X_WT), ``tool_point`` (p_PT, the tool point in the palm frame),
``tool_jacobian`` (the arm Jacobian of the tool point, computed here once per tick for |v_arm|
and reused by the twist converter), ``pose_error`` (ΔX alone, for logs), ``suction_sealed``
(vacuum ≥ threshold per cup), ``camera_valid``.
"""

import copy
import math

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.common.value import Value
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from drake_kitting.controller.hand_kinematics import FingerKinematics
from drake_kitting.controller.parameters import (
    ControllerConfig,
    RdFrame,
    Reference,
    ToolPoint,
)
from drake_kitting.robot import hand_geometry as hg
from drake_kitting.robot.arm_model import RobotModel

_NF = hg.NUM_FINGERS
_NJ = 2 * _NF
_CAMERA_IN_P = tuple(float(v) for v in hg.CAMERA_IN_P)
# For the tick: a global is read faster than an enum's member.
_NO_REFERENCE = Reference.NONE
_CUP, _PINCH_CENTRE, _CAMERA = ToolPoint.CUP, ToolPoint.PINCH_CENTRE, ToolPoint.CAMERA
#: The record latched at phase entry: [key, R_WT* (9), p_WT* (3), R_W,rd (9), f_hnd tare (3),
#: f_hnd's push-in-only tare (3; ``f_hnd_z_larger``), this phase is a vision phase (1), vision
#: correction C valid (1), C: R (9), p (3)].
ENTRY_SIZE = 42
_I_R, _I_P, _I_RD, _I_TARE, _I_VIS, _I_CV, _I_C = 1, 10, 13, 22, 28, 29, 30


def rotation_vector(R) -> list[float]:
    """θ·k of a rotation matrix (3x3, nested lists or array): the axis-angle vector, θ ≤ π."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    c = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    wx, wy, wz = r21 - r12, r02 - r20, r10 - r01
    theta = math.acos(c)
    if theta < 1e-7:
        return [0.5 * wx, 0.5 * wy, 0.5 * wz]
    if theta > math.pi - 1e-4:  # sin θ → 0: take the axis from Drake's robust conversion
        aa = RotationMatrix(np.array(R, dtype=float)).ToAngleAxis()
        return (aa.angle() * aa.axis()).tolist()
    k = theta / (2.0 * math.sin(theta))
    return [k * wx, k * wy, k * wz]


def level(X: RigidTransform) -> RigidTransform:
    """X turned about its origin by the least rotation that makes its z axis vertical (±z_W,
    whichever is nearer): roll and pitch dropped, heading kept (phase ``level``)."""
    z = X.rotation().matrix()[:, 2]
    down = np.array([0.0, 0.0, -1.0 if z[2] < 0.0 else 1.0])
    axis = np.cross(z, down)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return X
    angle = math.atan2(s, float(np.dot(z, down)))
    R = RotationMatrix(AngleAxis(angle, axis / s))
    return RigidTransform(R @ X.rotation(), X.translation())


def _mul(R, v):
    """R v for a 3x3 nested list R and a 3-sequence v (plain floats: cheaper than NumPy)."""
    x, y, z = v
    r0, r1, r2 = R
    return [
        r0[0] * x + r0[1] * y + r0[2] * z,
        r1[0] * x + r1[1] * y + r1[2] * z,
        r2[0] * x + r2[1] * y + r2[2] * z,
    ]


def _mul_t(A, B):
    """A Bᵀ for 3x3 nested lists."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = A
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = B
    return [
        [a00 * b00 + a01 * b01 + a02 * b02, a00 * b10 + a01 * b11 + a02 * b12,
         a00 * b20 + a01 * b21 + a02 * b22],
        [a10 * b00 + a11 * b01 + a12 * b02, a10 * b10 + a11 * b11 + a12 * b12,
         a10 * b20 + a11 * b21 + a12 * b22],
        [a20 * b00 + a21 * b01 + a22 * b02, a20 * b10 + a21 * b11 + a22 * b12,
         a20 * b20 + a21 * b21 + a22 * b22],
    ]  # fmt: skip


def _rotation_vector_of_difference(e, R) -> list[float]:
    """θ·k of R_t Rᵀ, with R_t row-major in ``e[1:10]`` (the entry record) and R nested lists.

    The same products and sums as ``rotation_vector(_mul_t(R_t, R))``, without the lists."""
    _, a00, a01, a02, a10, a11, a12, a20, a21, a22 = e[0:10]
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = R
    r00 = a00 * b00 + a01 * b01 + a02 * b02
    r11 = a10 * b10 + a11 * b11 + a12 * b12
    r22 = a20 * b20 + a21 * b21 + a22 * b22
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    c = c if c < 1.0 else 1.0  # max(-1, min(1, c)), NaN included
    c = c if c > -1.0 else -1.0
    wx = (a20 * b10 + a21 * b11 + a22 * b12) - (a10 * b20 + a11 * b21 + a12 * b22)
    wy = (a00 * b20 + a01 * b21 + a02 * b22) - (a20 * b00 + a21 * b01 + a22 * b02)
    wz = (a10 * b00 + a11 * b01 + a12 * b02) - (a00 * b10 + a01 * b11 + a02 * b12)
    theta = math.acos(c)
    if theta < 1e-7:
        return [0.5 * wx, 0.5 * wy, 0.5 * wz]
    if theta > math.pi - 1e-4:  # sin θ → 0: the general path (Drake's robust conversion)
        return rotation_vector(_mul_t([e[1:4], e[4:7], e[7:10]], R))
    k = theta / (2.0 * math.sin(theta))
    return [k * wx, k * wy, k * wz]


#: The bus's vectors, views into one buffer (written with one assignment per tick): name, size.
_BUS_LAYOUT = (
    ("delta_x", 6),
    ("pose_error", 6),
    ("f_hnd", 6),
    ("delta_f_fng", _NF),
    ("f_fng", _NF),
    ("v_arm_norm", 1),
    ("qdot_act_norm", 1),
    ("sealed", hg.NUM_CUPS),
    ("camera_valid", 1),
    ("p_WT", 3),
)
_BUS_SIZE = sum(n for _, n in _BUS_LAYOUT)
_BUS_NAMES = frozenset([name for name, _ in _BUS_LAYOUT] + ["_buf", "params"])
_ZERO3 = (0.0, 0.0, 0.0)
_ZERO6 = (0.0,) * 6
_ZERO_CUPS = (0.0,) * hg.NUM_CUPS


class AbstractData:
    """One tick's abstract data: the value of the ``abstract_data`` port (a bus).

    The other blocks read it through that one port (one evaluation instead of one per
    signal, which matters at a 100 µs tick budget); the same values are on the named ports.
    Arrays are reused between ticks: read them, never keep or modify them.
    Attributes: delta_x (6), pose_error (6), f_hnd (6), delta_f_fng (3), f_fng (3), q_act (6),
    v_arm_norm (1), qdot_act_norm (1), sealed (6), camera_valid (1), p_PT (3), p_WT (3),
    jacobian (6x6), X_WP_matrix (4x4), R_WP (3x3 array, a view of X_WP_matrix; R_WP_rows: the
    same as nested lists), entry (the record latched at phase entry, :data:`ENTRY_SIZE`: phase
    key, R_WT* row-major, p_WT*, the rotation of r_d's frame row-major, the f_hnd tare),
    entry_new (the record was made at this tick: phase entry, for the latch), R_rd (3x3 array:
    r_d's frame in world, this phase), fingers (a :class:`FingerKinematics` at q_act), params
    (the phase parameters these data were computed with: the abstraction's ``phase_parameters``
    input, which every block receives from the extractor; None in a bus built by hand).
    The vectors from delta_x to p_WT are views into one buffer (the abstraction writes them
    with one assignment per tick).
    """

    def __init__(self):
        self._buf = np.zeros(_BUS_SIZE)
        i = 0
        for name, n in _BUS_LAYOUT:
            setattr(self, name, self._buf[i : i + n])
            i += n
        self.q_act = np.zeros(_NJ)
        self.p_PT = np.zeros(3)
        self.jacobian = np.zeros((6, 6))
        self.X_WP_matrix = np.eye(4)
        self.R_WP_rows = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        self.entry = np.zeros(ENTRY_SIZE)
        self.entry_new = False  # entry was made at this tick (the state had another phase's)
        self.R_rd = np.eye(3)
        self.fingers = FingerKinematics()  # at q_act (this holder's own: one per context)
        self.params = None

    def __deepcopy__(self, memo):
        # Drake clones a context's abstract values with deepcopy: keep the views a buffer's.
        other = AbstractData()
        other._buf[:] = self._buf
        for name, _ in _BUS_LAYOUT:  # a vector replaced by a caller (tests): copied as it is
            mine = getattr(self, name)
            if mine.base is not self._buf:
                setattr(other, name, copy.deepcopy(mine, memo))
        for name, value in self.__dict__.items():
            if name not in _BUS_NAMES:
                setattr(other, name, copy.deepcopy(value, memo))
        other.params = self.params  # read-only, the extractor's
        return other

    def phase_parameters(self, eval_params, context):
        """The phase parameters these data were computed with: every block's own
        ``phase_parameters`` input carries the same (the extractor's output), so reading them
        here saves an evaluation per tick. A bus built by hand (tests) has none:
        ``eval_params(context)``'s then."""
        p = self.params
        return p if p is not None else eval_params(context).get_value()

    @property
    def R_WP(self) -> np.ndarray:
        return self.X_WP_matrix[0:3, 0:3]

    @R_WP.setter
    def R_WP(self, R) -> None:
        R = np.asarray(R, dtype=float)
        self.X_WP_matrix = self.X_WP_matrix.copy()
        self.X_WP_matrix[0:3, 0:3] = R
        self.R_WP_rows = R.tolist()

    @property
    def X_WP(self) -> RigidTransform:
        return RigidTransform(self.X_WP_matrix)

    def tool_pose(self) -> RigidTransform:
        return RigidTransform(RotationMatrix(self.R_WP), self.p_WT)


def _untwisted(R_WC: RotationMatrix, R_WE: RotationMatrix) -> RotationMatrix:
    """``R_WC`` without its twist about the optical axis z relative to ``R_WE``: the swing-twist
    split R_EC = swing · Rz(ψ), ψ = 2 atan2(q_z, q_w) of R_EC's quaternion; returns R_WE · swing."""
    R_EC = R_WE.inverse() @ R_WC
    q = R_EC.ToQuaternion()
    psi = 2.0 * math.atan2(q.z(), q.w())
    return R_WC @ RotationMatrix.MakeZRotation(-psi)


def _on_plane(X_WS: RigidTransform, given_S, given_M, plane) -> RigidTransform:
    """``X_WS`` (the seat as vision corrected it) moved vertically onto the measured plane
    ``[valid, m, e]`` (m·p = e, m up) at the height the given poses put it above the given
    mark's plane (``phases.py``, ``height_from_camera``); as it is without a plane."""
    if plane[0] < 0.5:
        return X_WS
    z_M = given_M.rotation().matrix()[:, 2]
    h = float(z_M @ (given_S.translation() - given_M.translation()))
    m, e = np.asarray(plane[1:4], dtype=float), float(plane[4])
    x, y, _ = X_WS.translation()
    z = (e + h - m[0] * x - m[1] * y) / m[2]
    return RigidTransform(X_WS.rotation(), [x, y, z])


class Abstraction(LeafSystem):
    """Raw-layer signals → Δx, f_hnd, Δf_fng, f_fng, q_act, |v_arm|, |q̇_act| (eqs. 5-7).

    Input ports: arm_position (6, rad), arm_velocity (6, rad/s), finger_position (6, rad),
    finger_velocity (6, rad/s), pad_readings (18), suction_pressure (6, kPa),
    camera_features (5: valid, du, dv, dyaw, yaw_valid), camera_plane (5: valid, n, d; the
    fixture's plane under the mark, camera frame; optional), q_cmd (6, the hand command in force),
    phase_parameters (abstract), pick_pose, place_pose (abstract RigidTransform: the given
    part poses X_W,part, with their errors), grasp_point (abstract RigidTransform X_part,G).

    Output ports: abstract_data (abstract :class:`AbstractData`: all of the below, as one bus
    for the other blocks), delta_x (6), pose_error (6), f_hnd (6), delta_f_fng (3), f_fng (3),
    q_act (6), v_arm_norm (1), qdot_act_norm (1), hand_pose, tool_pose (abstract
    RigidTransform X_WP, X_WT), tool_point (3: p_PT), tool_jacobian (36: the 6x6 arm
    Jacobian of the tool point, rows [v; ω] in world, row-major; for the twist converter),
    suction_sealed (6), camera_valid (1).

    Discrete state: the record latched at phase entry (target tool pose, r_d's frame, f_hnd
    tare), updated every control period when the phase has changed.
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
        c = self._config
        self._k_p_mean = float(c.k_p) / hg.NUM_CUPS
        self._k_t_mean = float(c.k_tilt) / hg.NUM_CUPS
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
        self._camera = vin("camera_features", 5)
        #: [valid, n, d]: the fixture's plane n·p = d under the mark, camera frame (optional).
        self._plane = vin("camera_plane", 5)
        self._q_cmd = vin("q_cmd", _NJ)
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self._pick = self.DeclareAbstractInputPort("pick_pose", Value(RigidTransform()))
        self._place = self.DeclareAbstractInputPort("place_pose", Value(RigidTransform()))
        self._grasp = self.DeclareAbstractInputPort("grasp_point", Value(RigidTransform()))
        self._mark = self.DeclareAbstractInputPort("mark_pose", Value(RigidTransform()))
        self._feature = self.DeclareAbstractInputPort("feature_point", Value(RigidTransform()))

        # The tick's evaluations, bound once (a bound pybind method per call costs ~0.1 µs).
        self._eval_arm_q, self._eval_arm_v = self._arm_q.Eval, self._arm_v.Eval
        self._eval_finger_q, self._eval_finger_v = self._finger_q.Eval, self._finger_v.Eval
        self._eval_pads, self._eval_pressure = self._pads.Eval, self._pressure.Eval
        self._eval_camera, self._eval_q_cmd = self._camera.Eval, self._q_cmd.Eval
        self._eval_params = self._params.EvalAbstract

        # (State group indices are kept as ints: pybind converts them faster than the index type.)
        self._s_entry = int(self.DeclareDiscreteState(np.zeros(ENTRY_SIZE)))
        #: The camera's remaining visual-feedback motion K_cam R_arm Δcam (world, 6) at the last
        #: tick of a vision phase with a valid feature, and whether that feature had a yaw (1/0):
        #: the by-view references add the motion to C, and keep C's turn only if it was seen.
        self._s_vfb = int(self.DeclareDiscreteState(np.zeros(7)))
        #: The camera's plane of the fixture at the last tick of a vision phase with a valid
        #: feature, in world: [valid, m (3, up), e] with m·p = e (for ``height_from_camera``).
        self._s_plane = int(self.DeclareDiscreteState(np.zeros(5)))
        # The bus: computed once per tick (a cached output), the named outputs read from it.
        self._data = self.DeclareAbstractOutputPort(
            "abstract_data",
            lambda: Value[object](AbstractData()),
            self._compute,
            {self.all_input_ports_ticket(), self.xd_ticket()},
        )
        deps = {self._data.cache_entry().ticket()}
        eval_data = self._eval_data = self._data.EvalAbstract

        def vector_output(name, size, attr):
            def calc(context, output):
                output.SetFromVector(getattr(eval_data(context).get_value(), attr))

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
            lambda context, output: output.set_value(eval_data(context).get_value().X_WP),
            deps,
        )
        self.DeclareAbstractOutputPort(
            "tool_pose",
            lambda: Value(RigidTransform()),
            lambda context, output: output.set_value(eval_data(context).get_value().tool_pose()),
            deps,
        )
        vector_output("tool_point", 3, "p_PT")
        self.DeclareVectorOutputPort(
            "tool_jacobian",
            36,
            lambda context, output: output.SetFromVector(
                eval_data(context).get_value().jacobian.ravel()
            ),
            deps,
        )
        vector_output("suction_sealed", hg.NUM_CUPS, "sealed")
        vector_output("camera_valid", 1, "camera_valid")

        self.DeclarePeriodicDiscreteUpdateEvent(self._config.control_period, 0.0, self._latch_entry)

    @property
    def robot_model(self) -> RobotModel:
        return self._model

    def _latch_entry(self, context, discrete_state) -> None:
        d = self._eval_data(context).get_value()
        if d.entry_new:  # this tick made the phase-entry record: keep it
            discrete_state.get_mutable_value(self._s_entry)[:] = d.entry
        if d.camera_valid[0] > 0.5:
            vfb = discrete_state.get_mutable_value(self._s_vfb)
            vfb[0:6] = d.delta_x
            vfb[6] = self._eval_camera(context)[4]
            if self._plane.HasValue(context):
                discrete_state.get_mutable_value(self._s_plane)[:] = self._plane_in_world(
                    self._plane.Eval(context), d.X_WP_matrix
                )

    @staticmethod
    def _plane_in_world(plane, X_WP_matrix) -> np.ndarray:
        """The camera's plane ``[valid, n_C, d]`` (n·p = d, n away from the camera) in world,
        turned to face up: ``[valid, m, e]``, m·p = e, m_z > 0; zeros if there is none."""
        if plane[0] < 0.5:
            return np.zeros(5)
        X_WC = RigidTransform(X_WP_matrix) @ RigidTransform(_CAMERA_IN_P)
        n_W = X_WC.rotation().matrix() @ np.asarray(plane[1:4], dtype=float)
        d_W = float(plane[4]) + float(n_W @ X_WC.translation())
        if n_W[2] < 0.0:
            n_W, d_W = -n_W, -d_W
        return np.array([1.0, *n_W, d_W])

    def _compute(self, context, value) -> None:
        """This tick's bus: the kinematics, f_hnd (eq. 6), the phase-entry record, Δx (eq. 5),
        Δf_fng (eq. 7), f_fng, |v_arm|, |q̇_act| and the cups' seal.

        Plain floats throughout (NumPy's per-call overhead dominates on 3-6 vectors); each
        input port is evaluated once; the bus's vectors are written at the end, at once."""
        d = value.get_mutable_value()
        p = self._eval_params(context).get_value()
        d.params = p
        # Kinematics: the palm by FK, the fingers in closed form, the phase's tool point.
        model, fk = self._model, d.fingers
        model.set_arm_positions(self._eval_arm_q(context))
        M = model.palm_pose_matrix()
        d.X_WP_matrix = M
        m0, m1, m2, _ = M.tolist()
        R = [m0[0:3], m1[0:3], m2[0:3]]
        d.R_WP_rows = R
        q_f = self._eval_finger_q(context)
        d.q_act = q_f  # this tick's own array (Eval returns a copy)
        fk.update(q_f.tolist())
        kind = p.tool_kind
        if kind == _CUP:
            p_PT = fk.cup_lip(p.tool_finger, p.tool_cup)
        elif kind == _PINCH_CENTRE:
            p_PT = fk.pinch_centre(p.pinch_weights_list)
        elif kind == _CAMERA:
            p_PT = _CAMERA_IN_P
        else:
            p_PT = _ZERO3
        px, py, pz = p_PT
        d.p_PT[:] = p_PT
        r0, r1, r2 = R
        p_WT = (
            m0[3] + (r0[0] * px + r0[1] * py + r0[2] * pz),
            m1[3] + (r1[0] * px + r1[1] * py + r1[2] * pz),
            m2[3] + (r2[0] * px + r2[1] * py + r2[2] * pz),
        )
        # Pads: readings per cup (cups per finger: large = tip side, small = root side).
        pads = self._eval_pads(context).tolist()
        push = pads[0::3]  # push-in: (tip side, root side) per finger
        t0, r0, t1, r1, t2, r2 = push
        f_fng = (t0 + r0, t1 + r1, t2 + r2)  # f_fng_i: finger i's pad push-in
        f_W = self._f_hnd_world(p, fk, R, f_fng, pads)
        if p.f_hnd_z_larger:  # and the push-in-only reading, for its z
            f_W = (*f_W, *self._f_hnd_world(p, fk, R, f_fng, pads, tilt=False))
        # The record of phase entry: latched in the state, or made now at the entry tick.
        entry = context.get_discrete_state(self._s_entry).value()
        e = entry.tolist()
        new = d.entry_new = e[0] != p.key
        if new:
            d.p_WT[:] = p_WT  # the record may refer to the tool pose now
            entry = self._entry_record(context, p, d, f_W)
            e = entry.tolist()
        if p.f_hnd_tare:
            t = e[_I_TARE : _I_TARE + 6]
            fz = f_W[2] - t[2]
            if p.f_hnd_z_larger:
                fz = max(fz, f_W[5] - t[5])
            f_hnd = (f_W[0] - t[0], f_W[1] - t[1], fz, 0.0, 0.0, 0.0)
        else:
            f_hnd = (f_W[0], f_W[1], f_W[2], 0.0, 0.0, 0.0)
        if p.r_d_frame:
            d.R_rd = entry[_I_RD : _I_RD + 9].reshape(3, 3)
        delta_x, pose_error, camera_valid = self._delta_x(context, p, e, R, p_WT)
        delta_f_fng = self._delta_f_fng(context, p, fk, push)
        # |v_arm| from the arm Jacobian at the tool point; |q̇_act|.
        J = model.point_jacobian(d.p_PT, out=d.jacobian)
        vx, vy, vz, wx, wy, wz = J.dot(self._eval_arm_v(context)).tolist()
        v_arm = math.sqrt(vx * vx + vy * vy + vz * vz + self._rho2 * (wx * wx + wy * wy + wz * wz))
        u0, u1, u2, u3, u4, u5 = self._eval_finger_v(context).tolist()
        qdot_norm = (abs(u0) + abs(u1) + abs(u2) + abs(u3) + abs(u4) + abs(u5)) * (1.0 / _NJ)
        if p.use_vacuum:
            vacuum = self._vacuum
            sealed = [1.0 if v >= vacuum else 0.0 for v in self._eval_pressure(context).tolist()]
        else:
            sealed = _ZERO_CUPS
        # The bus's vectors (layout: _BUS_LAYOUT).
        d._buf[:] = [
            *delta_x, *pose_error, *f_hnd, *delta_f_fng, *f_fng, v_arm, qdot_norm, *sealed,
            camera_valid, *p_WT,
        ]  # fmt: skip

    def _f_hnd_world(self, p, fk, R, f_fng, pads, tilt=True) -> tuple:
        """f_hnd, eq. (6), in world before the tare: ave over the pads of k_p n_i p_i, n = -x_F
        (into the pad); plus our tangential extension from the cups' tilts (k_tilt = 0: eq. (6)
        exactly; ``tilt`` false: without it). ``f_fng``: the push-in per finger; ``pads``: all
        the readings."""
        k = self._k_p_mean
        nx, ny, nz = fk.pad_force_direction(f_fng)
        kt = self._k_t_mean
        if kt and tilt and p.f_hnd_tilt:
            x0, x1, x2, x3, x4, x5 = pads[1::3]
            y0, y1, y2, y3, y4, y5 = pads[2::3]
            ax, ay, az = fk.pad_tangential_direction(
                (x0 + x1, x2 + x3, x4 + x5), (y0 + y1, y2 + y3, y4 + y5)
            )  # per finger: the sums of its cups' tilts
            fx, fy, fz = k * nx + kt * ax, k * ny + kt * ay, k * nz + kt * az
        else:
            fx, fy, fz = k * nx, k * ny, k * nz
        r0, r1, r2 = R
        return (
            r0[0] * fx + r0[1] * fy + r0[2] * fz,
            r1[0] * fx + r1[1] * fy + r1[2] * fz,
            r2[0] * fx + r2[1] * fy + r2[2] * fz,
        )

    def _delta_x(self, context, p, e, R, p_WT) -> tuple:
        """Δx, eq. (5): (Δx, ΔX, camera_valid), ΔX from the entry record ``e``'s target."""
        if p.reference == _NO_REFERENCE:
            pose_error = _ZERO6
        else:
            w = _rotation_vector_of_difference(e, R)
            pose_error = (e[10] - p_WT[0], e[11] - p_WT[1], e[12] - p_WT[2], w[0], w[1], w[2])
        camera_valid = 0.0
        if p.i_VFB:
            du_valid, du, dv, dyaw, _ = self._eval_camera(context).tolist()
            dcam = np.zeros(6)
            if du_valid > 0.5:
                camera_valid = 1.0
                # R_arm Δcam with Δcam = [du, dv, 0, 0, 0, dyaw] (camera axes = palm axes).
                dcam[0:3] = _mul(R, (du, dv, 0.0))
                dcam[3:6] = _mul(R, (0.0, 0.0, dyaw))
                dcam = p.K_cam @ dcam
            delta_x = ((1.0 - p.i_VFB) * np.array(pose_error) + p.i_VFB * dcam).tolist()
        else:
            delta_x = pose_error
        return delta_x, pose_error, camera_valid

    def _delta_f_fng(self, context, p, fk, push) -> tuple:
        """Δf_fng, eq. (7): k_hnd (h_i · Δx_hnd_i) |ave_i(Δp_i)|, in phases that use it.
        ``push``: the cups' push-in, (tip side, root side) per finger."""
        if not p.use_hand_integrals:
            return _ZERO3
        t0, r0, t1, r1, t2, r2 = push
        gate = self._k_hnd * abs((t0 + t1 + t2) - (r0 + r1 + r2)) / _NF
        if gate > 0.0:
            h0, h1, h2 = fk.h_dot_tip_error(self._eval_q_cmd(context).tolist())
            return (gate * h0, gate * h1, gate * h2)
        return _ZERO3

    def _entry_record(self, context, p, d, f_W) -> np.ndarray:
        """The phase-entry record (see :data:`ENTRY_SIZE`), read from the inputs now."""
        e = np.zeros(ENTRY_SIZE)
        e[0] = p.key
        old = context.get_discrete_state(self._s_entry).get_value()
        e[_I_VIS] = 1.0 if p.i_VFB else 0.0
        e[_I_CV : _I_C + 12] = old[_I_CV : _I_C + 12]  # the vision correction carries on
        if p.reference != Reference.NONE:
            if p.reference == Reference.CURRENT:
                X_target = d.tool_pose() @ p.X_RT
            elif p.reference == Reference.MARK:
                X_target = self._offset(self._mark_frame(context, p), p)
            elif p.reference == Reference.PICK_VIEW:
                X_ref = self._pick.Eval(context) @ self._feature.Eval(context)
                X_target = self._offset(X_ref, p)
            else:
                if p.reference in (Reference.PLACE_BY_MARK, Reference.PICK_BY_VIEW):
                    if p.reference == Reference.PLACE_BY_MARK:
                        # C = (camera now) (given mark ∘ mark_offset)⁻¹: what vision corrected.
                        given = self._place.Eval(context)
                        expected = self._mark_frame(context, p) @ p.X_mark_offset
                    else:
                        # C = (camera now) (given pick ∘ X_part,F ∘ view_offset)⁻¹.
                        given = self._pick.Eval(context)
                        expected = given @ self._feature.Eval(context) @ p.X_view_offset
                    vfb = context.get_discrete_state(self._s_vfb).get_value()
                    corrected = self._vision_correction(d, e, old, expected, vfb) @ given
                    if p.height_from_camera:
                        plane = context.get_discrete_state(self._s_plane).get_value()
                        corrected = _on_plane(corrected, given, self._mark.Eval(context), plane)
                    given = corrected
                else:
                    given_port = self._pick if p.reference == Reference.PICK else self._place
                    given = given_port.Eval(context)
                X_PG = self._grasp.Eval(context)
                if p.level_given:
                    # The given pose's roll and pitch dropped before the grasp point is placed
                    # on it: levelled after, a grasp point h above a pose tilted by θ would
                    # stay h sin θ aside (phases.py, ``level_given``).
                    given = level(given)
                if p.offset_in_part:
                    X_target = given @ p.X_RT @ X_PG
                else:
                    X_target = self._offset(given @ X_PG, p)
            if p.level:
                X_target = level(X_target)
            R_target = X_target.rotation().matrix()
            e[_I_R : _I_R + 9] = R_target.ravel()
            e[_I_P : _I_P + 3] = X_target.translation()
        if p.r_d_frame == RdFrame.TARGET:
            e[_I_RD : _I_RD + 9] = e[_I_R : _I_R + 9]
        elif p.r_d_frame in (RdFrame.PICK, RdFrame.PLACE):
            given = self._pick if p.r_d_frame == RdFrame.PICK else self._place
            e[_I_RD : _I_RD + 9] = given.Eval(context).rotation().matrix().ravel()
        if p.f_hnd_tare_carry:  # the phase before's tare (its entry reading) carries on
            e[_I_TARE : _I_TARE + 6] = old[_I_TARE : _I_TARE + 6]
        else:
            e[_I_TARE : _I_TARE + len(f_W)] = f_W
        d.entry[:] = e  # for the latch
        return e

    def _mark_frame(self, context, p) -> RigidTransform:
        """The given mark pose, turned about its z by the grasp yaw if ``mark_grasp_yaw``."""
        X_WM = self._mark.Eval(context)
        if not p.mark_grasp_yaw:
            return X_WM
        # X_part,G = [Rz(yaw) Rx(pi), p_G] (config.part.grasp_pose_in_part): Rz(yaw) = R_PG Rx(pi).
        R_yaw = self._grasp.Eval(context).rotation() @ RotationMatrix.MakeXRotation(math.pi)
        return X_WM @ RigidTransform(R_yaw)

    @staticmethod
    def _offset(X_ref: RigidTransform, p) -> RigidTransform:
        """T* = X_ref ∘ offset, or with ``offset_frame: world`` Trans_W(offset) ∘ X_ref ∘ Rot."""
        if p.offset_in_world:
            return RigidTransform(
                X_ref.rotation() @ p.X_RT.rotation(), X_ref.translation() + p.X_RT.translation()
            )
        return X_ref @ p.X_RT

    @staticmethod
    def _vision_correction(d, e, old, expected_camera: RigidTransform, vfb) -> RigidTransform:
        """C = X_W,camera* ∘ expected_camera⁻¹: where vision put the camera vs. the given poses.

        X_W,camera* is the camera now plus the motion the feedback still asked for at its last
        valid frame, ``vfb`` = K_cam R_arm Δcam (eq. 5; world): a feedback that came to rest
        within ε_arm stops ε_arm / K_xa short of centred, and that remainder is known.
        Measured at the entry of a by-view phase that directly follows a vision phase (the
        camera is where the feedback left it), and kept in the entry record: the later by-view
        phases (e.g. the descent after the approach) reuse it, so each of them holds the
        corrected target and an approach may end before it has fully converged.

        Where the feature had no yaw (``vfb[6]`` = 0: a disc, a near-square rectangle), the
        camera's turn about its optical axis is the arm's tracking residual of the view, not a
        measurement (a view ended within ε_arm = 0.05 left 3°): C keeps only the camera's
        position and tilt, the given yaw stands. Our fill of a gap: the paper's features all had
        a yaw.
        """
        if old[_I_VIS] > 0.5 or old[_I_CV] < 0.5:
            X_WC = RigidTransform(d.X_WP_matrix) @ RigidTransform(_CAMERA_IN_P)
            if old[_I_VIS] > 0.5:
                w = np.asarray(vfb[3:6], dtype=float)
                angle = float(np.linalg.norm(w))
                R = (
                    RotationMatrix(AngleAxis(angle, w / angle))
                    if angle > 1e-12
                    else RotationMatrix()
                )
                X_WC = RigidTransform(R @ X_WC.rotation(), X_WC.translation() + vfb[0:3])
                if vfb[6] < 0.5:
                    X_WC = RigidTransform(
                        _untwisted(X_WC.rotation(), expected_camera.rotation()),
                        X_WC.translation(),
                    )
            C = X_WC @ expected_camera.inverse()
            e[_I_CV] = 1.0
            e[_I_C : _I_C + 9] = C.rotation().matrix().ravel()
            e[_I_C + 9 : _I_C + 12] = C.translation()
            return C
        R = RotationMatrix(e[_I_C : _I_C + 9].reshape(3, 3))
        return RigidTransform(R, e[_I_C + 9 : _I_C + 12])
