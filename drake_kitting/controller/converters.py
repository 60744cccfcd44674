"""Raw-layer command converters: abstract commands → the drives' interfaces (Abe et al. §2.3.2:
"the command vectors are converted to the units of the motor drives actually used").

* :class:`TwistToJointRates`: x_cmd (the tool point's twist) → arm joint rates, eq. (3)'s
  J⁻¹(θ), as a damped least-squares inverse of the controller model's arm Jacobian.
* :class:`FingerTargets`: q_cmd → finger joint targets within the joint limits.
* :class:`SuctionCommands`: the phase's valve per cup → the 6-vector of the suction drive.
* :class:`CameraEnable`: the phase's i_VFB → the camera's enable (render only in vision phases).

Twists are ``[v; ω]`` (linear first), world frame, as everywhere in the abstract layer.
"""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import Saturation

from drake_kitting.controller.parameters import ControllerConfig
from drake_kitting.robot import hand_geometry as hg

try:  # NumPy's LAPACK gufuncs without the np.linalg wrappers: ~1.5 µs instead of ~10 µs.
    from numpy.linalg import _umath_linalg

    _det, _solve = _umath_linalg.det, _umath_linalg.solve1
    _det(np.eye(2)), _solve(np.eye(2), np.ones(2))
except Exception:  # pragma: no cover - another NumPy layout: the public API
    _det, _solve = np.linalg.det, np.linalg.solve

_DIAG = np.diag_indices(6)


def dls_joint_rates(J: np.ndarray, x: np.ndarray, damping: float, w0: float) -> np.ndarray:
    """q̇ ≈ J⁻¹ x, singularity-robust (Nakamura & Hanafusa 1986 damped least squares).

    w = |det J| (the manipulability of a square J). For w ≥ w0: q̇ = J⁻¹ x exactly. Below:
    q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ x with λ² = damping² (1 − w/w0)², continuous at w0 and bounded at a
    singularity (|q̇| ≤ |x| / (2 damping) along the lost direction).
    """
    w = abs(float(_det(J)))
    if w >= w0:
        return _solve(J, x)
    lam = damping * (1.0 - w / w0)
    A = J @ J.T
    A[_DIAG] += lam * lam
    return J.T @ _solve(A, x)


class TwistToJointRates(LeafSystem):
    """x_cmd → arm joint rates through the arm Jacobian at the tool point (eq. 3's J⁻¹).

    Input ports: x_cmd (6, ``[v; ω]`` world, m/s, rad/s), abstract_data (the abstraction's bus;
    its ``jacobian`` is read: the 6x6 arm Jacobian of the tool point, rows ``[v; ω]`` in world,
    computed once per tick from the controller's robot model at this tick's arm encoders — a
    second model evaluation here would cost ~10 µs of the 100 µs tick).
    Output port: arm_joint_rate_command (6, rad/s), held between control ticks (state).

    Damped least squares (:func:`dls_joint_rates`) on the Jacobian of
    ``MultibodyPlant.CalcJacobianSpatialVelocity`` (in ``robot/arm_model.py``), then, if
    any joint would exceed its speed limit, the whole vector is scaled down (the tool keeps its
    direction of motion). Drake's ``DoDifferentialInverseKinematics`` was measured on this
    machine at ~70-80 µs per call (it solves a QP): most of the 100 µs budget of the whole
    controller tick, so it is not used here.
    """

    def __init__(self, config: ControllerConfig | None = None, velocity_limit=None):
        super().__init__()
        c = config or ControllerConfig()
        self._damping = float(c.dls_damping)
        self._w0 = float(c.dls_manipulability)
        limit = np.asarray(c.arm_velocity_limit, dtype=float)
        if velocity_limit is not None:
            limit = np.minimum(limit, np.asarray(velocity_limit, dtype=float))
        self._inv_v_max_list = (1.0 / limit).tolist()
        self._x_cmd = self.DeclareVectorInputPort("x_cmd", 6)
        self._data = self.DeclareAbstractInputPort("abstract_data", Value[object](None))
        index = self.DeclareDiscreteState(np.zeros(6))
        self.DeclareStateOutputPort("arm_joint_rate_command", index)
        self._s = int(index)  # an int: pybind converts it faster than the index type
        self._eval_x_cmd, self._eval_data = self._x_cmd.Eval, self._data.EvalAbstract
        self.DeclarePeriodicDiscreteUpdateEvent(c.control_period, 0.0, self._update)

    def joint_rates(self, J: np.ndarray, x_cmd: np.ndarray) -> np.ndarray:
        """The conversion itself: DLS, then uniform scaling into the joint speed limits."""
        qdot = dls_joint_rates(J, x_cmd, self._damping, self._w0)
        # ratio = max_j |q̇_j| / q̇_max_j, unrolled (the builtins cost ~10x more on six floats).
        q0, q1, q2, q3, q4, q5 = qdot.tolist()
        i0, i1, i2, i3, i4, i5 = self._inv_v_max_list
        ratio = abs(q0) * i0
        for r in (abs(q1) * i1, abs(q2) * i2, abs(q3) * i3, abs(q4) * i4, abs(q5) * i5):
            if r > ratio:  # max(): the first of equal values, NaN as max() treats it
                ratio = r
        if ratio > 1.0:
            qdot /= ratio
        return qdot

    def _update(self, context, discrete_state) -> None:
        J = self._eval_data(context).get_value().jacobian
        discrete_state.set_value(self._s, self.joint_rates(J, self._eval_x_cmd(context)))


class FingerTargets(Saturation):
    """q_cmd → finger joint targets (6, rad), clamped to the finger joint limits.

    A Drake ``Saturation`` (C++: no Python on the per-step path); its ports are Saturation's
    ``u0`` (q_cmd) and ``y0`` (the targets); the controller exports ``y0`` as
    ``finger_position_command``."""

    def __init__(self, config: ControllerConfig | None = None):
        c = config or ControllerConfig()
        super().__init__(
            np.asarray(c.finger_lower, dtype=float), np.asarray(c.finger_upper, dtype=float)
        )


class SuctionCommands(LeafSystem):
    """The phase's suction valves → suction_command (6, 1 = open, cups in ``cup_names()``)."""

    def __init__(self):
        super().__init__()
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self.DeclareVectorOutputPort(
            "suction_command",
            hg.NUM_CUPS,
            lambda context, output: output.SetFromVector(
                self._params.EvalAbstract(context).get_value().suction
            ),
            {self.input_port_ticket(self._params.get_index())},
        )


class CameraEnable(LeafSystem):
    """The phase's i_VFB → camera_enable (1): the camera renders only in vision phases."""

    def __init__(self):
        super().__init__()
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self.DeclareVectorOutputPort(
            "camera_enable",
            1,
            lambda context, output: output.SetFromVector(
                self._params.EvalAbstract(context).get_value().camera_enable
            ),
            {self.input_port_ticket(self._params.get_index())},
        )
