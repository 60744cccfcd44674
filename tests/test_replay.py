"""The Meshcat replay opens on the work cell (issue 15, item 7): the camera pose that
``drake-kitting run`` sets is in the static HTML, and (where Chromium is installed) a screenshot
of that HTML shows the cell filling the view."""

from __future__ import annotations

import base64
import dataclasses
import re
import shutil
import subprocess

import msgpack
import numpy as np
import pytest

from drake_kitting.cli import main
from drake_kitting.config.scenario import load_scenario
from drake_kitting.kitting import trial as trial_module
from drake_kitting.kitting.replay import work_cell_view

_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')


def _commands(html: str) -> list[dict]:
    """The Meshcat commands a static HTML replays on load, in order."""
    return [
        msgpack.unpackb(base64.b64decode(m), strict_map_key=False) for m in _COMMAND.findall(html)
    ]


def _camera_in_html(html: str) -> tuple[np.ndarray, np.ndarray]:
    """The camera's position and target, in Drake's world (z up), that the HTML ends with.
    Meshcat stores them in three.js's frame (y up): (x, y, z) there is (x, -z, y) here."""
    position = target = None
    for c in _commands(html):
        if c["type"] == "set_target":
            target = c["value"]
        elif (
            c["type"] == "set_property"
            and c["path"] == "/Cameras/default/rotated/<object>"
            and c["property"] == "position"
        ):
            position = c["value"]
    assert position is not None and target is not None, "no camera pose in the HTML"
    to_world = lambda v: np.array([v[0], -v[2], v[1]])  # noqa: E731
    return to_world(position), to_world(target)


@pytest.fixture(scope="module")
def replay_html(tmp_path_factory):
    """``drake-kitting run --html`` of the case, cut to its first 0.3 s (the camera is set when
    the Meshcat is made, before anything is simulated)."""
    real_run_trial = trial_module.run_trial

    def short_run(spec, *args, **kwargs):
        return real_run_trial(dataclasses.replace(spec, time_limit=0.3), *args, **kwargs)

    path = tmp_path_factory.mktemp("replay") / "replay.html"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(trial_module, "run_trial", short_run)
        assert main(["run", "--part", "resin_case_10cm", "--html", str(path)]) == 1  # cut short
    return path


def test_the_view_looks_at_the_middle_of_the_arm_base_the_pick_area_and_the_fixture():
    s = load_scenario()
    camera, target = work_cell_view(s)
    centre = (np.zeros(3) + s.pick_surface_pose[0:3] + s.fixture_pose[0:3]) / 3.0
    assert np.allclose(target[0:2], centre[0:2]) and 0.0 < target[2] < 0.3
    # Close (about 1 m from the point looked at) and above the table, looking down on it.
    assert np.linalg.norm(camera - target) < 1.5 and camera[2] > target[2] + 0.2
    moved = dataclasses.replace(s, fixture_pose=[0.45, 0.50, 0.0, 0.0, 0.0, 0.0])
    assert work_cell_view(moved)[1][1] == pytest.approx(target[1] + 0.1)  # follows the cell


def test_run_html_opens_on_the_work_cell(replay_html):
    camera, target = _camera_in_html(replay_html.read_text())
    expected_camera, expected_target = work_cell_view(load_scenario())
    # The HTML stores float64s: the same numbers back, up to the frame change's sign flips.
    assert camera == pytest.approx(expected_camera, abs=1e-12)
    assert target == pytest.approx(expected_target, abs=1e-12)


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (Debian package chromium)")
def test_screenshot_of_the_replay_is_filled_by_the_work_cell(replay_html, tmp_path):
    """Headless Chromium renders the HTML (WebGL in software). Meshcat's sky and grid are grey:
    the coloured pixels are the table (tan), the conveyor (green) and the fixture's guide (blue).
    From Meshcat's default camera they cover 3 % of a 1280×800 page, in a box a quarter of its
    width (the conveyor: 0.3 %); from the work-cell view, 36 % in a box spanning the page (6 %)."""
    import cv2

    shot = tmp_path / "shot.png"
    subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--screenshot={shot}",
            "--window-size=1280,800",
            "--virtual-time-budget=15000",
            replay_html.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    image = cv2.imread(str(shot)).astype(int)
    assert image.shape[:2] == (800, 1280)
    blue, green, red = image[..., 0], image[..., 1], image[..., 2]
    coloured = image.max(axis=2) - image.min(axis=2) > 12
    conveyor = (green > red + 10) & (green > blue)
    ys, xs = np.nonzero(coloured)
    # Thresholds between the two views' figures (docstring), with room on both sides.
    assert coloured.mean() > 0.15, f"the cell covers {coloured.mean():.0%} of the page"
    assert conveyor.mean() > 0.02, f"the conveyor covers {conveyor.mean():.1%}"
    assert xs.max() - xs.min() > 0.6 * 1280 and ys.max() - ys.min() > 0.6 * 800
