"""Where the project's data lives, and the package map for ``package://drake_kitting/...``."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = ROOT / "models"
PHASES_DIR = ROOT / "phases"
PARTS_DIR = MODELS_DIR / "parts"
SCENARIOS_DIR = ROOT / "scenarios"
TASKS_DIR = PHASES_DIR / "tasks"


def task_file(name: str) -> Path:
    """The shipped task file ``phases/tasks/<name>.yaml``."""
    return TASKS_DIR / f"{name}.yaml"


#: The robot's models (shared by the station's plant and the controller's kinematic model).
ARM_URL = "package://drake_kitting/ur5e/ur5e.sdf"
HAND_URL = "package://drake_kitting/hand/three_finger_hand.sdf"
#: The arm's joints in the order of the ``arm_*`` ports.
ARM_JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def register_package(parser) -> None:
    """Make ``package://drake_kitting/`` resolve to ``models/`` for a Drake ``Parser``."""
    pm = parser.package_map()
    if not pm.Contains("drake_kitting"):
        pm.AddPackageXml(str(MODELS_DIR / "package.xml"))
