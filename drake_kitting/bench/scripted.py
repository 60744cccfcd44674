"""Scripted motions of the station, for its tests and benchmarks (not the paper's controller).

``ScriptedMotion`` makes a hand frame follow a ``PiecewisePose`` by resolved-rate control —
feed-forward twist plus a proportional pose correction, mapped to joint rates with the damped
pseudo-inverse of the frame's Jacobian — and plays timed schedules of suction valves, finger
targets and camera enable. It reads only the arm encoders. ``hand_pose_ik`` solves a hand pose
with Drake's IK constraints to start a script at rest.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import OrientationConstraint, PositionConstraint
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import MathematicalProgram, Solve
from pydrake.systems.framework import LeafSystem
from pydrake.trajectories import PiecewisePolynomial, PiecewisePose, PiecewiseQuaternionSlerp


def hand_pose_ik(plant, frame, X_WF: RigidTransform, q_guess, tol=1e-5) -> np.ndarray:
    """Arm joint angles putting ``frame`` at ``X_WF`` (hand joints held at the guess' values)."""
    arm = plant.GetModelInstanceByName("ur5e")
    # A program of our own, not InverseKinematics: that adds every constraint of the plant, and
    # the sealed lips' hold links (station/seal_hold.py) tie cups to parts only while sealed.
    context = plant.CreateDefaultContext()
    prog = MathematicalProgram()
    q = prog.NewContinuousVariables(plant.num_positions(), "q")
    prog.AddBoundingBoxConstraint(plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits(), q)
    lo, hi = X_WF.translation() - tol, X_WF.translation() + tol
    prog.AddConstraint(
        PositionConstraint(plant, plant.world_frame(), lo, hi, frame, np.zeros(3), context), q
    )
    prog.AddConstraint(
        OrientationConstraint(
            plant, frame, RotationMatrix(), plant.world_frame(), X_WF.rotation(), 1e-4, context
        ),
        q,
    )
    q_full = plant.GetPositions(context)
    plant.SetPositionsInArray(arm, np.asarray(q_guess, dtype=float), q_full)
    arm_idx = [plant.GetJointByName(j.name(), arm).position_start() for j in _arm_joints(plant)]
    others = [i for i in range(plant.num_positions()) if i not in arm_idx]
    for i in others:
        prog.AddBoundingBoxConstraint(q_full[i], q_full[i], q[i])
    prog.AddQuadraticErrorCost(np.eye(len(arm_idx)), q_full[arm_idx], q[arm_idx])
    prog.SetInitialGuess(q, q_full)
    result = Solve(prog)
    if not result.is_success():
        raise RuntimeError(f"IK failed for {X_WF}")
    return result.GetSolution(q)[arm_idx]


def _arm_joints(plant):
    arm = plant.GetModelInstanceByName("ur5e")
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(arm)]
    return [j for j in joints if j.num_velocities() > 0]


class ScriptedMotion(LeafSystem):
    """Input ``arm_position``; outputs ``arm_joint_rate_command``, ``suction_command``,
    ``finger_position_command``, ``camera_enable`` following the given schedules.

    ``schedule_*``: lists of ``(t, value)``, each value holding from its time on.
    """

    def __init__(
        self,
        plant,
        frame,
        trajectory: PiecewisePose,
        suction=((0.0, (0.0,) * 6),),
        fingers=((0.0, (0.0,) * 6),),
        camera=((0.0, (0.0,)),),
        gain: float = 20.0,
        damping: float = 1e-3,
        period: float = 0.001,
    ):
        super().__init__()
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._arm = plant.GetModelInstanceByName("ur5e")
        self._frame = frame
        self._traj = trajectory
        self._gain = gain
        self._damping = damping
        self._arm_v = np.array([j.velocity_start() for j in _arm_joints(plant)])
        self._damping_eye = damping * np.eye(6)
        self._p0 = np.zeros(3)
        self._schedules = {"suction": suction, "fingers": fingers, "camera": camera}
        self._q_in = self.DeclareVectorInputPort("arm_position", 6)
        self._rates = self.DeclareDiscreteState(6)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("arm_joint_rate_command", self._rates)
        self.DeclareVectorOutputPort(
            "suction_command", 6, lambda c, o: o.SetFromVector(self._at("suction", c.get_time()))
        )
        self.DeclareVectorOutputPort(
            "finger_position_command",
            6,
            lambda c, o: o.SetFromVector(self._at("fingers", c.get_time())),
        )
        self.DeclareVectorOutputPort(
            "camera_enable", 1, lambda c, o: o.SetFromVector(self._at("camera", c.get_time()))
        )

    def _at(self, name, t):
        value = self._schedules[name][0][1]
        for t_k, v_k in self._schedules[name]:
            if t >= t_k:
                value = v_k
        return np.asarray(value, dtype=float)

    def _update(self, context, discrete_state):
        t = context.get_time()
        q = self._q_in.Eval(context)
        self._plant.SetPositions(self._context, self._arm, q)
        X_WF = self._plant.CalcRelativeTransform(
            self._context, self._plant.world_frame(), self._frame
        )
        X_des = self._traj.GetPose(t)
        V_ff = np.asarray(self._traj.GetVelocity(t)).ravel()  # [w; v]
        R_err = X_des.rotation() @ X_WF.rotation().inverse()
        aa = R_err.ToAngleAxis()
        w = V_ff[:3] + self._gain * aa.angle() * aa.axis()
        v = V_ff[3:] + self._gain * (X_des.translation() - X_WF.translation())
        J = self._plant.CalcJacobianSpatialVelocity(
            self._context,
            JacobianWrtVariable.kV,
            self._frame,
            self._p0,
            self._plant.world_frame(),
            self._plant.world_frame(),
        )[:, self._arm_v]
        JJt = J @ J.T + self._damping_eye
        discrete_state.get_mutable_vector().SetFromVector(
            J.T @ np.linalg.solve(JJt, np.concatenate([w, v]))
        )


def rest_to_rest_path(times, poses) -> PiecewisePose:
    """Pose path through ``poses`` at ``times``, at rest at every knot.

    Positions are cubic Hermite segments with zero end speeds (peak acceleration ``6 d / T²``
    over a segment of length d and duration T); orientations are slerped.
    """
    times = np.asarray(times, dtype=float)
    positions = np.column_stack([X.translation() for X in poses])
    position = PiecewisePolynomial.CubicHermite(times, positions, np.zeros_like(positions))
    orientation = PiecewiseQuaternionSlerp(list(times), [X.rotation() for X in poses])
    return PiecewisePose(position, orientation)
