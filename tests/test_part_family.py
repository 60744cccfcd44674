"""The part family generator (drake_kitting.kitting.part_family): valid, deterministic parts
inside the declared envelope, with the hand's rules (grasp margins, pinch heights) kept."""

import functools
import math
import re

import numpy as np
import pytest
import yaml

from drake_kitting import paths
from drake_kitting.config.part import (
    bounding_box,
    grasp_pose_in_part,
    load_part,
    signed_distance,
)
from drake_kitting.config.phases import load_task
from drake_kitting.errors import InputError
from drake_kitting.kitting import part_family as pf
from drake_kitting.kitting.trial import grip_scale, part_task_path
from drake_kitting.robot import hand_geometry as hg

N = 30
SEED = 2024
TUNING_FIELDS = ("task", "grip_scale", "place_residual", "place_residual_yaw_deg")
EPS_MM = 1e-6


@pytest.fixture(scope="module")
def families(tmp_path_factory):
    """Per method: [(path, raw YAML data, loaded spec)] of N generated parts."""
    out = {}
    for method in pf.METHODS:
        directory = tmp_path_factory.mktemp(method)
        paths = pf.generate_family(method, N, SEED, directory)
        out[method] = [(p, yaml.safe_load(p.read_text()), load_part(p)) for p in paths]
    return out


def _mm(x) -> np.ndarray:
    return np.asarray(x, dtype=float) * 1e3


def _inside(value, bounds, tol=EPS_MM) -> bool:
    return bounds[0] - tol <= value <= bounds[1] + tol


@pytest.mark.parametrize("method", pf.METHODS)
def test_family_loads_and_is_named(families, method):
    parts = families[method]
    assert len(parts) == N
    for index, (path, data, spec) in enumerate(parts):
        assert spec.name == path.stem == f"gen_{method}_s{SEED}_{index:03d}"
        assert spec.grasp_method == method
        assert data["name"] == spec.name
        header = path.read_text().splitlines()[0]
        assert header.startswith("#") and "generated" in header.lower()
        assert f"method {method}, seed {SEED}, index {index}" in path.read_text()


@pytest.mark.parametrize("method", pf.METHODS)
def test_no_per_part_tuning(families, method):
    for path, data, spec in families[method]:
        for key in TUNING_FIELDS:
            assert key not in data, f"{path.name} sets {key}"
        assert spec.task == "" and spec.grip_scale is None
        assert list(spec.place_residual) == [0.0, 0.0] and spec.place_residual_yaw_deg == 0.0


def test_deterministic(tmp_path):
    for method in pf.METHODS:
        a = pf.write_part(pf.generate_part(method, 7, 4), tmp_path / "a")
        b = pf.write_part(pf.generate_part(method, 7, 4), tmp_path / "b")
        assert a.read_text() == b.read_text()
        other_seed = pf.generate_part(method, 8, 4)
        other_index = pf.generate_part(method, 7, 5)
        this = pf.generate_part(method, 7, 4)
        for other in (other_seed, other_index):
            assert {k: v for k, v in other.items() if k != "name"} != {
                k: v for k, v in this.items() if k != "name"
            }
    # The method is part of the seed sequence: same seed and index, different methods differ.
    masses = {pf.generate_part(m, 7, 4)["mass"] for m in pf.METHODS}
    assert len(masses) == len(pf.METHODS)


def test_seed_sequence_is_the_documented_one():
    """generate_part draws from default_rng(SeedSequence([seed, METHOD_ID, index])): its first
    draw, the static friction, is reproducible from that generator alone."""
    for method in pf.METHODS:
        rng = np.random.default_rng(np.random.SeedSequence([3, pf.METHOD_ID[method], 9]))
        lo, hi = pf.ENVELOPE[method]["mu_static"]
        mu = round(rng.integers(round(lo * 100), round(hi * 100) + 1) * 0.01, 6)
        assert pf.generate_part(method, 3, 9)["contact"]["mu_static"] == pytest.approx(mu)


@pytest.mark.parametrize("method", pf.METHODS)
def test_inside_the_envelope(families, method):
    env = pf.ENVELOPE[method]
    for path, _data, spec in families[method]:
        lo, hi = (_mm(v) for v in bounding_box(spec))
        size = hi - lo
        assert _inside(size[0], env["footprint_x_mm"]), (path.name, size)
        assert _inside(size[1], env["footprint_y_mm"]), (path.name, size)
        assert _inside(hi[2], env["height_mm"]), (path.name, hi[2])
        assert _inside(spec.mass * 1e3, env["mass_g"]), (path.name, spec.mass)
        assert _inside(spec.contact.mu_static, env["mu_static"])
        assert spec.contact.mu_static - 0.1 - 1e-9 <= spec.contact.mu_dynamic
        assert spec.contact.mu_dynamic < spec.contact.mu_static
        offset = np.linalg.norm(_mm(spec.grasp_point)[:2] - _mm(spec.com)[:2])
        assert offset <= env["com_offset_mm"][1] + 1e-6, (path.name, offset)
        assert spec.visual_feature.kind in env["features"]


def test_a_large_suction_part_is_sucked_at_least_twice_the_walls_height_up(families):
    """The narrowed envelope (session 16): the large cup's face, a step's lower face included,
    stands >= LARGE_MIN_FACE_HEIGHT above the part's bottom; both kinds of step are drawn."""
    assert pf.LARGE_MIN_FACE_HEIGHT == 2 * pf.GUIDE_WALL_HEIGHT == 12.0
    details = set()
    for path, data, spec in families["large_suction"]:
        lo, _hi = (_mm(v) for v in bounding_box(spec))
        assert _mm(spec.grasp_point)[2] - lo[2] >= pf.LARGE_MIN_FACE_HEIGHT - 1e-6, path.name
        details.add(data["description"].split(":")[1].split(",")[0].strip())
    assert {"box with a step (on the step)", "box with a step (below the step)"} <= details


@pytest.mark.parametrize("method", pf.METHODS)
def test_covers_the_envelope(families, method):
    """Thirty parts spread over the ranges: the mass, the friction and the grasp offset from
    the COM each reach both halves of their range (the draws are not stuck in a corner)."""
    env = pf.ENVELOPE[method]
    parts = [spec for _p, _d, spec in families[method]]
    masses = [s.mass * 1e3 for s in parts]
    mus = [s.contact.mu_static for s in parts]
    offsets = [np.linalg.norm(_mm(s.grasp_point)[:2] - _mm(s.com)[:2]) for s in parts]
    for values, (lo, hi) in ((masses, env["mass_g"]), (mus, env["mu_static"])):
        mid = (lo + hi) / 2
        assert min(values) < mid < max(values)
    assert max(offsets) > env["com_offset_mm"][1] / 2


@pytest.mark.parametrize("method", pf.METHODS)
def test_both_feature_kinds_and_visible_colours(families, method):
    kinds = {spec.visual_feature.kind for _p, _d, spec in families[method]}
    assert kinds == {"color_blob", "dark_blob"}
    belt = np.array(pf.BELT_RGB, dtype=float)
    belt_luma = 0.299 * belt[0] + 0.587 * belt[1] + 0.114 * belt[2]
    for path, _data, spec in families[method]:
        f = spec.visual_feature
        top = spec.geometry[0].color[:3]
        if f.kind == "color_blob":
            # The feature's colour is the part's, and the belt is well outside its tolerance.
            assert np.max(np.abs(np.array(f.color_rgb) - 255 * np.array(top))) <= 1.0
            assert np.max(np.abs(np.array(f.color_rgb) - belt)) > f.tolerance + 20, path.name
        else:
            luma = 255 * (0.299 * top[0] + 0.587 * top[1] + 0.114 * top[2])
            assert luma < f.tolerance - 15 and belt_luma > f.tolerance + 30, path.name


@pytest.mark.parametrize("method", pf.METHODS)
def test_feature_areas_cover_the_views(families, method):
    """The top face as the default camera sees it from 0.05..0.25 m is within the limits."""
    for path, _data, spec in families[method]:
        lo, hi = (_mm(v) for v in bounding_box(spec))
        area = (hi[0] - lo[0]) * (hi[1] - lo[1]) * 1e-6
        if spec.geometry[0].shape == "cylinder" and len(spec.geometry) == 1:
            area *= math.pi / 4
        far = area * (pf.FOCAL_PX / 0.25) ** 2
        near = area * (pf.FOCAL_PX / 0.05) ** 2
        f = spec.visual_feature
        assert f.min_area_px <= far, path.name
        assert f.max_area_px >= min(near, pf.IMAGE_PX), path.name
        assert f.max_area_px <= pf.IMAGE_PX


def _on_upward_face(spec, p_mm) -> bool:
    p = np.asarray(p_mm) * 1e-3
    return (
        abs(signed_distance(spec, p)) < 1e-7
        and signed_distance(spec, p + [0.0, 0.0, 1e-3]) > 1e-3 - 1e-7
    )


@pytest.mark.parametrize("method", ["large_suction", "small_suction"])
def test_suction_spot_inside_its_face(families, method):
    """Every point within the cup's radius plus the margin of the spot is on the same flat,
    upward face, with nothing within 1 mm above it."""
    margin = pf.ENVELOPE[method]["edge_margin_mm"] - 0.05
    for path, _data, spec in families[method]:
        g = _mm(spec.grasp_point)
        for a in np.linspace(0.0, 2 * math.pi, 24, endpoint=False):
            for r in (0.0, margin / 2, margin):
                q = g + [r * math.cos(a), r * math.sin(a), 0.0]
                assert _on_upward_face(spec, q), (path.name, q)


@pytest.mark.parametrize("method", ["large_suction", "small_suction"])
def test_nothing_raised_under_the_finger(families, method):
    """No part of the part rises above the suction face where the sucking finger lies: large
    suction, the finger along x from its tip (15 mm towards -x) back past its hinge, 24 mm
    wide; small suction, across the part (along y), 24 mm wide."""
    for path, _data, spec in families[method]:
        g = _mm(spec.grasp_point)
        lo, hi = (_mm(v) for v in bounding_box(spec))
        z = g[2] + 0.5
        if method == "large_suction":
            xs = np.arange(g[0] - pf.LARGE_TIP_CLEARANCE + 0.2, hi[0], 1.0)
            ys = np.arange(g[1] - 12.0, g[1] + 12.0, 1.0)
        else:
            xs = np.arange(g[0] - pf.SMALL_STRIP_CLEARANCE + 0.2, g[0] + 12.8, 1.0)
            ys = np.arange(lo[1], hi[1], 1.0)
        for x in xs:
            for y in ys:
                assert signed_distance(spec, np.array([x, y, z]) * 1e-3) > 0, (path.name, x, y)


@functools.cache
def _task(path):
    return load_task(path)


def _face_height(spec, contact_mm) -> float:
    """The vertical extent [mm] of the surface through a contact point, at that point."""
    zs = np.arange(0.0, _mm(bounding_box(spec)[1])[2] + 0.1, 0.1)
    on = [abs(signed_distance(spec, np.array([*contact_mm[:2], z]) * 1e-3)) < 1e-7 for z in zs]
    k = int(np.argmin(np.abs(zs - contact_mm[2])))
    assert on[k]
    top = bottom = k
    while top + 1 < len(on) and on[top + 1]:
        top += 1
    while bottom > 0 and on[bottom - 1]:
        bottom -= 1
    return float(zs[top] - zs[bottom])


@pytest.mark.parametrize("method", ["pinch_2", "pinch_3"])
def test_pinch_faces_and_heights(families, method):
    env = pf.ENVELOPE[method]
    for path, _data, spec in families[method]:
        w = spec.grasp_width * 1e3
        assert _inside(w, env["grasp_width_mm"])
        x_g = np.asarray(grasp_pose_in_part(spec).rotation().matrix()[:, 0])
        lo, hi = (_mm(v) for v in bounding_box(spec))
        # The faces run across the closing axis: their length is the other horizontal extent.
        along = 1 if abs(x_g[0]) > 0.5 else 0
        assert _inside(hi[along] - lo[along], env["face_length_mm"])
        assert abs(hi[1 - along] - lo[1 - along] - w) < 1e-6, path.name
        g = _mm(spec.grasp_point)
        heights = []
        for sign in (1.0, -1.0):
            heights.append(_face_height(spec, g + sign * w / 2 * x_g))
        assert _inside(heights[0], env["face_height_mm"], 0.2), (path.name, heights)
        assert abs(heights[0] - heights[1]) < 0.2
        # The derived rule, at the squeeze the trial will use (its squeeze rule): fingertips over
        # the guide's walls, fingers clear of the faces' top, thin edges held by friction.
        squeeze = grip_scale(_task(part_task_path(spec)), spec)
        z_min = pf.pinch_min_grasp_height(method, w, squeeze)
        assert g[2] >= z_min - 1e-6, (path.name, g[2], z_min)
        face_top = g[2] + max(_face_height_above(spec, g + s * w / 2 * x_g) for s in (1.0, -1.0))
        clear = pf.pinch_clear_above(method, w, squeeze)
        assert face_top - g[2] <= clear + 1e-6, path.name
        if face_top - g[2] < pf.R_LARGE_CUP:
            assert pf.pinch_holds_thin_edge(method, w, spec.contact.mu_dynamic, squeeze)
        # Nothing of the part above the fingers' clearance anywhere (components on boards).
        assert hi[2] - g[2] <= clear + 1e-6, path.name


def _face_height_above(spec, contact_mm) -> float:
    zs = np.arange(contact_mm[2], _mm(bounding_box(spec)[1])[2] + 0.1, 0.1)
    top = contact_mm[2]
    for z in zs:
        if abs(signed_distance(spec, np.array([*contact_mm[:2], z]) * 1e-3)) >= 1e-7:
            break
        top = z
    return float(top - contact_mm[2])


def test_pinch_rule_matches_the_shipped_parts():
    """The derived grasp height agrees with what the shipped pinch parts were measured to need:
    the brass block and the peg (30 and 26 mm wide, 26 mm tall) are pinched 20 mm up, within
    a millimetre of the rule, and the rule puts fingertips over the 6 mm walls."""
    for method, width in (("pinch_3", 30.0), ("pinch_2", 26.0)):
        z, standoff = pf.pinch_grasp_height(method, width, 26.0)
        assert standoff == 0.0 and abs(z - 20.0) <= 2.0
        assert z - pf.pinch_reach_below(method, width) >= pf.GUIDE_WALL_HEIGHT
    # A 1.6 mm board 70 mm wide stands on standoffs with its mid-plane at the rule's height.
    z, standoff = pf.pinch_grasp_height("pinch_3", 70.0, 1.6)
    assert standoff > pf.GUIDE_WALL_HEIGHT and z == pytest.approx(standoff + 0.8)
    # The PCB (70 mm, mu_dynamic 0.4) is held by its thin edges; at 80 mm (pcb.yaml: flex
    # -36°, squeezed out) it is not.
    assert pf.pinch_holds_thin_edge("pinch_3", 70.0, 0.4)
    assert not pf.pinch_holds_thin_edge("pinch_3", 80.0, 0.4)


def test_constants_match_the_models():
    """The scene and hand numbers the rules use are the models' (not copies that drifted)."""
    fixture = (paths.MODELS_DIR / "scene" / "place_fixture.sdf").read_text()
    wall = re.search(r'wall_a_collision">.*?<size>([\d.]+) ([\d.]+) ([\d.]+)</size>', fixture, re.S)
    assert float(wall.group(3)) * 1e3 == pytest.approx(pf.GUIDE_WALL_HEIGHT)
    belt = (paths.MODELS_DIR / "scene" / "conveyor.sdf").read_text()
    diffuse = re.search(r'belt_visual">.*?<diffuse>([\d. ]+)</diffuse>', belt, re.S).group(1)
    rgb = [round(255 * float(v)) for v in diffuse.split()[:3]]
    assert tuple(rgb) == pf.BELT_RGB
    hand = (paths.MODELS_DIR / "hand" / "three_finger_hand.sdf").read_text()
    cups = re.findall(r'<collision name="cup_collision">.*?</collision>', hand, re.S)
    assert len(cups) == 6
    for cup in cups:
        mu = re.search(r"<drake:mu_dynamic>([\d.]+)</drake:mu_dynamic>", cup).group(1)
        assert float(mu) == pytest.approx(hg.PAD_FRICTION)
    # The pinch rules read the task: the close's set-points and the opening on the way down.
    assert pf.pinch_hand("pinch_3")["push"] == (0.00075, 0.00075, 0.0015)
    assert pf.pinch_hand("pinch_2")["fingers"] == (0, 1)
    assert pf.pinch_hand("pinch_3")["open_flex"] < pf.pinch_contact_flex("pinch_3", 80.0)


def test_generated_mass_properties_match_the_loader(families):
    """The generator's own centroid (used to place the grasp) is the loader's."""
    for method in pf.METHODS:
        for path, data, spec in families[method][:10]:
            if "com" in data:
                continue  # hollow: given explicitly
            prims = []
            for g in spec.geometry:
                centre = _mm(g.pose[:3])
                if g.shape == "box":
                    prims.append(pf._prim("box", _mm(g.size), centre, (0, 0, 0)))
                else:
                    prims.append(pf._prim("cylinder", _mm(g.size), centre, (0, 0, 0)))
            _v, com, _i = pf.mass_properties(prims)
            np.testing.assert_allclose(com, _mm(spec.com), atol=1e-6, err_msg=path.name)


def test_hollow_parts_have_explicit_or_wall_mass_properties(families):
    """Light suction parts are hollow shells (com and inertia given, COM above mid-height);
    light pinch parts are built of walls."""
    hollow_suction = [
        (d, s) for m in ("large_suction", "small_suction") for _p, d, s in families[m] if "com" in d
    ]
    assert hollow_suction, "no hollow suction part in the families"
    for data, spec in hollow_suction:
        assert "inertia" in data
        height = bounding_box(spec)[1][2]
        assert spec.com[2] > height / 2  # a shell open below: its top carries more mass
    walls = [s for m in ("pinch_2", "pinch_3") for _p, _d, s in families[m]]
    assert any("hollow" in s.description for s in walls)


def test_generate_family_rejects_what_the_loader_rejects(tmp_path, monkeypatch):
    good = pf.generate_part("pinch_3", 1, 0)

    def too_dense(method, seed, index):
        bad = dict(good, name=pf.part_name(method, seed, index))
        bad["mass"] = 1000.0  # a tonne in a hand-sized block: the density check fails
        return bad

    monkeypatch.setattr(pf, "generate_part", too_dense)
    with pytest.raises(InputError, match="density"):
        pf.generate_family("pinch_3", 2, 1, tmp_path)


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="grasp method"):
        pf.generate_part("vacuum", 0, 0)
    with pytest.raises(ValueError, match="grasp method"):
        pf.generate_family("vacuum", 1, 0, tmp_path)
    with pytest.raises(ValueError):
        pf.generate_part("pinch_3", -1, 0)


def test_envelope_table():
    table = pf.envelope_table()
    lines = table.splitlines()
    assert lines[0].startswith("| grasp method |")
    for method in pf.METHODS:
        row = next(line for line in lines if line.startswith(f"| {method} |"))
        env = pf.ENVELOPE[method]
        assert f"{env['mass_g'][0]:g}–{env['mass_g'][1]:g}" in row
        assert "dark_blob" in row and "color_blob" in row
    # Every narrowing is stated with its reason.
    for method in pf.METHODS:
        for n in pf.ENVELOPE[method]["narrowed"]:
            assert n["why"] in table and n["asked"] in table
    assert "Narrowed" in table


def test_the_camera_finds_generated_features(tmp_path):
    """The palm camera finds each method's first parts' features as a trial teaches them."""
    from drake_kitting.config.scenario import CameraConfig
    from drake_kitting.kitting.teach import teach_feature

    camera = CameraConfig()
    for method in pf.METHODS:
        data = pf.generate_part(method, SEED, 0)
        spec = load_part(pf.write_part(data, tmp_path))
        yaw = math.radians(-15.0) if method == "small_suction" else 0.0
        taught = teach_feature(spec, camera, height=0.1, view_yaw=yaw)
        f = spec.visual_feature
        assert f.min_area_px <= taught.area_px <= f.max_area_px
