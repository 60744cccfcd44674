"""The controller's own robot model: forward kinematics and Jacobians, as a real controller has.

A kinematic ``MultibodyPlant`` of the arm (``package://drake_kitting/ur5e/ur5e.sdf``, model
``ur5e``, base welded to the world) with the hand (``package://drake_kitting/hand/
three_finger_hand.sdf``, model ``hand``, ``palm_mount`` welded to ``tool0``). It is built from the
same model files as the station but shares nothing with the station's plant: the controller only
ever feeds it encoder readings. Finger kinematics come from
:mod:`drake_kitting.controller.hand_kinematics` (closed form, checked against this plant).

Each block that needs kinematics owns a :class:`RobotModel` (its own scratch context, overwritten
before every use); several may share one plant.
"""

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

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

    @property
    def context(self):
        return self._context

    def set_arm_positions(self, q) -> None:
        self.plant.SetPositions(self._context, self.arm, q)

    def palm_pose(self) -> RigidTransform:
        """X_WP at the arm positions last set."""
        return self.plant.CalcRelativeTransform(self._context, self._world, self._palm)

    def palm_pose_matrix(self) -> np.ndarray:
        """X_WP as a 4x4 array (one call less than ``palm_pose`` + rotation + translation)."""
        return self.plant.CalcRelativeTransform(
            self._context, self._world, self._palm
        ).GetAsMatrix4()

    def point_jacobian(self, p_PT, out: np.ndarray | None = None) -> np.ndarray:
        """6x6 arm Jacobian of point T (fixed in the palm, at ``p_PT`` in P): rows
        ``[v_WT; ω_WP]`` in world, columns the arm joints; written into ``out`` if given."""
        J = self.plant.CalcJacobianSpatialVelocity(
            self._context, self._kV, self._palm, p_PT, self._world, self._world
        )
        out = np.empty((6, 6)) if out is None else out
        out[0:3] = J[3:6, self._cols]
        out[3:6] = J[0:3, self._cols]
        return out
