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

from drake_kitting.controller.parameters import ControllerConfig
from drake_kitting.controller.robot_model import RobotModel
from drake_kitting.station import hand_geometry as hg


def damped_pseudo_inverse_apply(J, x, damping: float, threshold: float) -> np.ndarray:
    """q̇ = J^# x with singularity-robust damping (Nakamura & Hanafusa; Chiaverini 1997).

    J = U Σ Vᵀ; q̇ = Σ_k σ_k / (σ_k² + λ²) · v_k (u_kᵀ x), with λ² = λ_max² (1 − (σ_min/ε)²)
    when the smallest singular value σ_min < ε (``threshold``) and 0 otherwise: the exact
    inverse away from singularities, bounded joint rates (≤ |x| / (2 λ_max)) at them.
    """
    U, s, Vt = np.linalg.svd(J)
    s_min = s[-1]
    lam2 = damping * damping * (1.0 - (s_min / threshold) ** 2) if s_min < threshold else 0.0
    return Vt.T @ ((s / (s * s + lam2)) * (U.T @ x))


class TwistToJointRates(LeafSystem):
    """x_cmd → arm joint rates through the arm Jacobian at the tool point (eq. 3's J⁻¹).

    Input ports: x_cmd (6, ``[v; ω]`` world, m/s, rad/s), arm_position (6, rad),
    tool_point (3: the tool point in the palm frame, m).
    Output port: arm_joint_rate_command (6, rad/s), held between control ticks (state).

    Damped least squares on ``MultibodyPlant.CalcJacobianSpatialVelocity`` (see
    :func:`damped_pseudo_inverse_apply`), then, if any joint would exceed its speed limit, the
    whole vector is scaled down (the tool keeps its direction of motion). Drake's
    ``DoDifferentialInverseKinematics`` was measured on this machine at ~70-80 µs per call
    (it solves a QP), most of the 100 µs budget of the whole controller tick, so it is not
    used here.
    """

    def __init__(
        self,
        robot_model: RobotModel | None = None,
        config: ControllerConfig | None = None,
    ):
        super().__init__()
        c = config or ControllerConfig()
        self._model = robot_model or RobotModel()
        self._damping = float(c.dls_damping)
        self._threshold = float(c.dls_threshold)
        self._v_max = np.minimum(
            np.asarray(c.arm_velocity_limit, float), self._model.velocity_limit
        )
        self._x_cmd = self.DeclareVectorInputPort("x_cmd", 6)
        self._q = self.DeclareVectorInputPort("arm_position", 6)
        self._tool = self.DeclareVectorInputPort("tool_point", 3)
        self._s = self.DeclareDiscreteState(np.zeros(6))
        self.DeclareStateOutputPort("arm_joint_rate_command", self._s)
        self.DeclarePeriodicDiscreteUpdateEvent(c.control_period, 0.0, self._update)

    def joint_rates(self, q, p_PT, x_cmd) -> np.ndarray:
        """The conversion itself (also used by tests)."""
        model = self._model
        model.set_arm_positions(q)
        qdot = damped_pseudo_inverse_apply(
            model.point_jacobian(p_PT), x_cmd, self._damping, self._threshold
        )
        ratio = float(np.max(np.abs(qdot) / self._v_max))
        if ratio > 1.0:
            qdot /= ratio
        return qdot

    def _update(self, context, discrete_state) -> None:
        discrete_state.set_value(
            self._s,
            self.joint_rates(
                self._q.Eval(context), self._tool.Eval(context), self._x_cmd.Eval(context)
            ),
        )


class FingerTargets(LeafSystem):
    """q_cmd → finger_position_command (6, rad), clamped to the finger joint limits."""

    def __init__(self, config: ControllerConfig | None = None):
        super().__init__()
        c = config or ControllerConfig()
        self._lower = np.asarray(c.finger_lower, dtype=float)
        self._upper = np.asarray(c.finger_upper, dtype=float)
        self._q_cmd = self.DeclareVectorInputPort("q_cmd", 2 * hg.NUM_FINGERS)
        self.DeclareVectorOutputPort(
            "finger_position_command",
            2 * hg.NUM_FINGERS,
            self._calc,
            {self.input_port_ticket(self._q_cmd.get_index())},
        )

    def _calc(self, context, output) -> None:
        output.SetFromVector(np.clip(self._q_cmd.Eval(context), self._lower, self._upper))


class SuctionCommands(LeafSystem):
    """The phase's suction valves → suction_command (6, 1 = open, cups in ``cup_names()``)."""

    def __init__(self):
        super().__init__()
        self._params = self.DeclareAbstractInputPort("phase_parameters", Value[object](None))
        self.DeclareVectorOutputPort(
            "suction_command",
            hg.NUM_CUPS,
            lambda context, output: output.SetFromVector(self._params.Eval(context).suction),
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
            lambda context, output: output.SetFromVector(self._params.Eval(context).camera_enable),
            {self.input_port_ticket(self._params.get_index())},
        )
