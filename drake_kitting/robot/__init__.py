"""The robot's description, shared by both layers: the hand's frames, dimensions and kinematics
(``hand_geometry``), and the arm's kinematic model (``arm_model``). It imports neither layer."""
