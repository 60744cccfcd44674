"""The Meshcat view of a trial (issue 15, item 7): the camera on the work cell.

Meshcat's default camera looks from far off at the world origin, where the arm's base is, and
shows the arm small in the middle of the page. :func:`aim_at_work_cell` points it at the work
cell instead: the arm's base (the world origin), the conveyor's pick area and the place fixture,
seen from in front and above, close enough that they fill the view. The pose is part of the
Meshcat's scene, so a browser that connects later and the static HTML of a recorded replay
(``Meshcat.StaticHtml()``, ``drake-kitting run --html``) open on it.
"""

from __future__ import annotations

import numpy as np

from drake_kitting.config.scenario import Scenario, load_scenario

#: Where the camera looks from, relative to the point looked at [m] (world frame: x from the
#: arm's base towards the cell, z up): beyond the cell, on the pick area's side, and above it,
#: so that the arm stands behind the conveyor and the fixture rather than in front of them.
#: Chosen by screenshots of the replay at 1280x800 (``tests/test_replay.py``).
CAMERA_OFFSET = np.array([0.75, -0.55, 0.50])
#: The height of the point looked at above the work surface [m]: about the arm's shoulder and
#: the hand's height over the parts during a cycle.
TARGET_HEIGHT = 0.15


def work_cell_view(scenario: Scenario | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The camera's position and the point it looks at, in world [m]: the target is the centre
    of the arm's base, the pick surface and the fixture (their poses from ``scenario``, default
    ``scenarios/default.yaml``), raised by :data:`TARGET_HEIGHT`; the camera at
    :data:`CAMERA_OFFSET` from it."""
    s = scenario or load_scenario()
    points = np.array([[0.0, 0.0, 0.0], s.pick_surface_pose[0:3], s.fixture_pose[0:3]])
    target = points.mean(axis=0) + [0.0, 0.0, TARGET_HEIGHT]
    return target + CAMERA_OFFSET, target


def aim_at_work_cell(meshcat, scenario: Scenario | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Points ``meshcat``'s camera at the work cell (:func:`work_cell_view`); returns the
    camera's position and its target, in world [m]."""
    camera, target = work_cell_view(scenario)
    meshcat.SetCameraPose(camera, target)
    return camera, target
