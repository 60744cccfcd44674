"""The controller's own robot model: forward kinematics and Jacobians, as a real controller has.

A kinematic ``MultibodyPlant`` of the arm (``package://drake_kitting/ur5e/ur5e.sdf``, model
``ur5e``, base welded to the world) with the hand (``package://drake_kitting/hand/
three_finger_hand.sdf``, model ``hand``, ``palm_mount`` welded to ``tool0``). It is built from the
same model files as the station but shares nothing with the station's plant: the controller only
ever feeds it encoder readings. Finger kinematics come from
:mod:`drake_kitting.controller.hand_kinematics` (closed form, checked against this plant).

Each block that needs kinematics owns a :class:`RobotModel` (its own scratch context, overwritten
before every use); several may share one plant.

The per-tick FK and Jacobian run on a second, arm-only plant (the UR5e from the same URL, its base
welded where the given plant's is, the palm as a frame fixed to ``tool0`` at the given plant's
X_tool0,palm): the hand's 24 finger and cup joints do not move the palm, but a full-plant
evaluation computes their kinematics too (~3x the cost). At construction the two are checked to
agree on X_WP and the arm Jacobian; if they do not (a plant built otherwise), the given plant is
used as is.
"""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, JacobianWrtVariable

from drake_kitting.paths import ARM_JOINT_NAMES, ARM_URL, HAND_URL, register_package


def make_controller_plant() -> MultibodyPlant:
    """The controller's kinematic model: arm + hand, finalized (no SceneGraph, no contact)."""
    plant = MultibodyPlant(time_step=0.0)
    parser = Parser(plant)
    register_package(parser)
    (arm,) = parser.AddModels(url=ARM_URL)
    (hand,) = parser.AddModels(url=HAND_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link", arm))
    plant.WeldFrames(plant.GetFrameByName("tool0", arm), plant.GetFrameByName("palm_mount", hand))
    plant.Finalize()
    return plant


def _make_arm_plant(plant: MultibodyPlant, arm, palm):
    """The arm-only kinematic twin of ``plant`` (see the module docstring), or None."""
    context = plant.CreateDefaultContext()
    if not (plant.HasFrameNamed("base_link", arm) and plant.HasFrameNamed("tool0", arm)):
        return None
    base = plant.GetFrameByName("base_link", arm)
    tool0 = plant.GetFrameByName("tool0", arm)
    X_WB = plant.CalcRelativeTransform(context, plant.world_frame(), base)
    X_tool0_P = plant.CalcRelativeTransform(context, tool0, palm)
    twin = MultibodyPlant(time_step=0.0)
    parser = Parser(twin)
    register_package(parser)
    (twin_arm,) = parser.AddModels(url=ARM_URL)
    twin.WeldFrames(twin.world_frame(), twin.GetFrameByName("base_link", twin_arm), X_WB)
    twin_palm = twin.AddFrame(
        FixedOffsetFrame("palm", twin.GetFrameByName("tool0", twin_arm), X_tool0_P)
    )
    twin.Finalize()
    if twin.num_positions() != 6 or twin.num_velocities() != 6:
        return None
    return twin, twin_palm


class RobotModel:
    """FK of the palm and the arm Jacobian of a hand point, from arm joint angles.

    Twists and Jacobians here use the abstract layer's ordering ``[linear; angular]`` (world
    frame), unlike Drake's ``SpatialVelocity`` ``[angular; linear]``.
    """

    def __init__(self, plant: MultibodyPlant | None = None):
        self.plant = plant if plant is not None else make_controller_plant()
        plant = self.plant
        self.arm = plant.GetModelInstanceByName("ur5e")
        self.hand = plant.GetModelInstanceByName("hand")
        self._context = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self._palm = plant.GetFrameByName("palm", self.hand)
        joints = [plant.GetJointByName(n, self.arm) for n in ARM_JOINT_NAMES]
        cols = [j.velocity_start() for j in joints]
        contiguous = cols == list(range(cols[0], cols[0] + 6))
        self._cols = slice(cols[0], cols[0] + 6) if contiguous else np.array(cols)
        self.position_lower = np.array([j.position_lower_limits()[0] for j in joints])
        self.position_upper = np.array([j.position_upper_limits()[0] for j in joints])
        self.velocity_limit = np.array([j.velocity_upper_limits()[0] for j in joints])
        self._kV = JacobianWrtVariable.kV
        self._synced = True  # ``context`` has the arm positions last set
        # The per-tick kinematics: the arm-only twin if it agrees with the plant, else the plant.
        self._kin_plant, self._kin_context = plant, self._context
        self._kin_palm, self._kin_world = self._palm, self._world
        self._kin_cols = self._cols
        self._uses_twin = False
        self._bind()
        twin = _make_arm_plant(plant, self.arm, self._palm)
        if twin is not None:
            twin_plant, twin_palm = twin
            twin_joints = [twin_plant.GetJointByName(n) for n in ARM_JOINT_NAMES]
            twin_q = [j.position_start() for j in twin_joints]
            twin_v = [j.velocity_start() for j in twin_joints]
            if twin_q == list(range(6)) and twin_v == list(range(6)):
                self._kin_plant, self._kin_palm = twin_plant, twin_palm
                self._kin_context = twin_plant.CreateDefaultContext()
                self._kin_world = twin_plant.world_frame()
                self._kin_cols = slice(0, 6)
                self._bind()
                self._uses_twin = self._twin_agrees()
                if not self._uses_twin:
                    self._kin_plant, self._kin_context = plant, self._context
                    self._kin_palm, self._kin_world = self._palm, self._world
                    self._kin_cols = self._cols
        self._bind()

    def _bind(self) -> None:
        """Bind the per-tick calls of the kinematics plant once (~0.1 µs per call saved)."""
        kin = self._kin_plant
        self._set_kin_positions = kin.SetPositions
        self._calc_relative_transform = kin.CalcRelativeTransform
        self._calc_jacobian = kin.CalcJacobianSpatialVelocity

    def _set_twin(self, q) -> None:
        self._kin_plant.SetPositions(self._kin_context, q)

    def _twin_agrees(self) -> bool:
        """The twin's X_WP and point Jacobian equal the plant's at a few arm configurations."""
        rng = np.random.default_rng(0)
        p_PT = np.array([0.03, -0.02, 0.08])
        for _ in range(4):
            q = rng.uniform(-3.0, 3.0, 6)
            self.plant.SetPositions(self._context, self.arm, q)
            X_full = self.plant.CalcRelativeTransform(
                self._context, self._world, self._palm
            ).GetAsMatrix4()
            J_full = self.plant.CalcJacobianSpatialVelocity(
                self._context, self._kV, self._palm, p_PT, self._world, self._world
            )[:, self._cols]
            self._set_twin(q)
            X_twin = self.palm_pose_matrix()
            J_twin = self._kin_plant.CalcJacobianSpatialVelocity(
                self._kin_context, self._kV, self._kin_palm, p_PT, self._kin_world, self._kin_world
            )
            if not (
                np.allclose(X_full, X_twin, rtol=0.0, atol=1e-12)
                and np.allclose(J_full, J_twin, rtol=0.0, atol=1e-12)
            ):
                return False
        self.plant.SetPositions(self._context, self.arm, np.zeros(6))
        self._set_twin(np.zeros(6))
        return True

    @property
    def context(self):
        """The plant's context, with the arm positions last set (the fingers as left)."""
        if not self._synced:
            q = self._kin_plant.GetPositions(self._kin_context)
            self.plant.SetPositions(self._context, self.arm, q)
            self._synced = True
        return self._context

    def set_arm_positions(self, q) -> None:
        if self._uses_twin:
            self._set_kin_positions(self._kin_context, q)
            self._synced = False
        else:
            self.plant.SetPositions(self._context, self.arm, q)

    def palm_pose(self) -> RigidTransform:
        """X_WP at the arm positions last set."""
        return self._calc_relative_transform(self._kin_context, self._kin_world, self._kin_palm)

    def palm_pose_matrix(self) -> np.ndarray:
        """X_WP as a 4x4 array (one call less than ``palm_pose`` + rotation + translation)."""
        return self._calc_relative_transform(
            self._kin_context, self._kin_world, self._kin_palm
        ).GetAsMatrix4()

    def point_jacobian(self, p_PT, out: np.ndarray | None = None) -> np.ndarray:
        """6x6 arm Jacobian of point T (fixed in the palm, at ``p_PT`` in P): rows
        ``[v_WT; ω_WP]`` in world, columns the arm joints; written into ``out`` if given."""
        world = self._kin_world
        J = self._calc_jacobian(self._kin_context, self._kV, self._kin_palm, p_PT, world, world)
        out = np.empty((6, 6)) if out is None else out
        if self._uses_twin:  # the twin's columns are the arm's
            out[0:3] = J[3:6]
            out[3:6] = J[0:3]
        else:
            cols = self._kin_cols
            out[0:3] = J[3:6, cols]
            out[3:6] = J[0:3, cols]
        return out
