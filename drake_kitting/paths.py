"""Where the project's data lives, and the package map for ``package://drake_kitting/...``."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = ROOT / "models"
PHASES_DIR = ROOT / "phases"
PARTS_DIR = MODELS_DIR / "parts"
SCENARIOS_DIR = ROOT / "scenarios"


def register_package(parser) -> None:
    """Make ``package://drake_kitting/`` resolve to ``models/`` for a Drake ``Parser``."""
    pm = parser.package_map()
    if not pm.Contains("drake_kitting"):
        pm.AddPackageXml(str(MODELS_DIR / "package.xml"))
