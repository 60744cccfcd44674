"""Part files and the part loader (drake_kitting.config.part)."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Box,
    Capsule,
    Cylinder,
    HydroelasticContactRepresentation,
    Mesh,
    ProximityProperties,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
from pydrake.systems.framework import DiagramBuilder

from drake_kitting import paths
from drake_kitting.config.part import (
    GRASP_METHODS,
    GRASP_WIDTH_RANGE,
    PINCH_METHODS,
    bounding_box,
    grasp_pose_in_part,
    half_extents,
    inertia_matrix,
    list_parts,
    load_part,
)
from drake_kitting.config.part_sdf import part_sdf
from drake_kitting.errors import InputError
from drake_kitting.kitting.trial import part_task_path

SHIPPED = [
    "brass_block",
    "pcb",
    "plastic_peg",
    "resin_case_10cm",
    "resin_part_1cm",
    "steel_bracket",
    "thin_steel_plate",
]


def _build(spec, ground=False):
    """A plant + scene graph with the part (and optionally a compliant slab under it)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    if ground:
        props = ProximityProperties()
        AddCompliantHydroelasticProperties(0.01, 1e6, props)
        AddContactMaterial(friction=CoulombFriction(1.0, 1.0), properties=props)
        # Top face at z = +0.5 mm: it overlaps the bottom of every part resting at z = 0.
        plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform([0, 0, -0.0095]), Box(0.3, 0.3, 0.02), "slab", props
        )
    (instance,) = Parser(plant).AddModelsFromString(part_sdf(spec), "sdf")
    plant.Finalize()
    diagram = builder.Build()
    return diagram, plant, scene_graph, plant.GetBodyByName(spec.name, instance)


def _lowest_z(shape, X_BG: RigidTransform) -> float:
    """Support point of a Drake shape in -z, in the body frame (independent of part.py)."""
    R = X_BG.rotation().matrix()
    z = X_BG.translation()[2]
    if isinstance(shape, Box):
        return z - float(np.abs(R[2, :]) @ (np.array(shape.size()) / 2))
    if isinstance(shape, Sphere):
        return z - shape.radius()
    if isinstance(shape, Cylinder):
        c = abs(R[2, 2])
        return z - c * shape.length() / 2 - shape.radius() * math.sqrt(max(0.0, 1 - c * c))
    if isinstance(shape, Capsule):
        return z - abs(R[2, 2]) * shape.length() / 2 - shape.radius()
    assert isinstance(shape, Mesh)
    hull = shape.GetConvexHull()
    v = np.array([hull.vertex(i) for i in range(hull.num_vertices())])
    return float((v @ R.T)[:, 2].min() + z)


# --- the shipped parts ------------------------------------------------------------------------


def test_list_parts():
    assert list_parts() == SHIPPED
    methods = {load_part(n).grasp_method for n in SHIPPED}
    assert methods == set(GRASP_METHODS)


@pytest.mark.parametrize("name", SHIPPED)
def test_part_sdf_matches_the_file(name):
    spec = load_part(name)
    raw = yaml.safe_load((paths.PARTS_DIR / f"{name}.yaml").read_text())
    diagram, plant, scene_graph, body = _build(spec)

    # Mass properties in the plant == those in the spec (and the file's, where it gives them).
    M = body.default_spatial_inertia()
    assert M.get_mass() == pytest.approx(raw["mass"], rel=1e-12)
    com = np.asarray(M.get_com())
    np.testing.assert_allclose(com, spec.com, rtol=0, atol=1e-12)
    if "com" in raw:
        np.testing.assert_allclose(com, raw["com"], rtol=0, atol=1e-12)
    I_cm = M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
    scale = np.abs(I_cm).max()
    np.testing.assert_allclose(I_cm, inertia_matrix(spec.inertia), rtol=0, atol=1e-9 * scale)
    if "inertia" in raw:
        np.testing.assert_allclose(I_cm, inertia_matrix(raw["inertia"]), atol=1e-9 * scale)
    assert M.IsPhysicallyValid()

    # One collision and/or visual per primitive, all on the part's one body.
    inspector = scene_graph.model_inspector()
    collisions = plant.GetCollisionGeometriesForBody(body)
    assert len(collisions) == sum(g.collision for g in spec.geometry)
    frame = plant.GetBodyFrameIdOrThrow(body.index())
    visuals = inspector.GetGeometries(frame, Role.kIllustration)
    assert len(visuals) == sum(g.visual for g in spec.geometry)
    assert plant.num_bodies() == 2  # world + the part

    # Rigid hydroelastic by default, with a resolution hint where Drake needs one.
    for gid in collisions:
        props = inspector.GetProximityProperties(gid)
        assert props.HasProperty("hydroelastic", "compliance_type")
        assert not props.HasProperty("hydroelastic", "hydroelastic_modulus")
        friction = props.GetProperty("material", "coulomb_friction")
        assert friction.static_friction() == spec.contact.mu_static
        assert friction.dynamic_friction() == spec.contact.mu_dynamic
        if isinstance(inspector.GetShape(gid), Sphere | Cylinder | Capsule):
            assert props.HasProperty("hydroelastic", "resolution_hint")

    # The part frame: the lowest point of the parsed collision geometry is at z = 0 (0.5 mm).
    lowest = min(_lowest_z(inspector.GetShape(g), inspector.GetPoseInFrame(g)) for g in collisions)
    assert abs(lowest) <= 0.5e-3

    # The grasp point lies on or inside the bounding box.
    lo, hi = bounding_box(spec)
    p = np.asarray(spec.grasp_point)
    assert np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9)
    ext = half_extents(spec)
    assert abs(p[0]) <= ext[0] + 1e-9 and abs(p[1]) <= ext[1] + 1e-9 and 0 <= p[2] <= ext[2]

    # Pinch parts: the width is within the hand's opening.
    if spec.grasp_method in PINCH_METHODS:
        assert GRASP_WIDTH_RANGE[0] <= spec.grasp_width <= GRASP_WIDTH_RANGE[1]
    else:
        # Suction: the spot is on the top face of the highest collision box above it.
        assert spec.grasp_width is None
        tops = []
        for g in collisions:
            shape, X = inspector.GetShape(g), inspector.GetPoseInFrame(g)
            assert isinstance(shape, Box) and np.allclose(X.rotation().matrix(), np.eye(3))
            half, c = np.array(shape.size()) / 2, X.translation()
            if np.all(np.abs(p[:2] - c[:2]) <= half[:2]):
                tops.append(c[2] + half[2])
        assert p[2] == pytest.approx(max(tops), abs=1e-12)


@pytest.mark.parametrize("name", SHIPPED)
def test_part_makes_hydroelastic_contact_with_a_compliant_body(name):
    diagram, plant, scene_graph, body = _build(load_part(name), ground=True)
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    surfaces = query.ComputeContactSurfaces(HydroelasticContactRepresentation.kPolygon)
    assert len(surfaces) >= 1
    assert sum(s.total_area() for s in surfaces) > 0


def test_paper_part_properties():
    """The numbers the issue asks for: sizes, masses, COM offsets, grasp widths."""
    case = load_part("resin_case_10cm")
    np.testing.assert_allclose(half_extents(case), [0.05, 0.03, 0.03])
    assert case.grasp_method == "large_suction" and 0.08 <= case.mass <= 0.12
    np.testing.assert_allclose(case.grasp_point, [0, 0, 0.03])

    small = load_part("resin_part_1cm")
    assert small.grasp_method == "small_suction" and 0.003 <= small.mass <= 0.007
    assert 2 * half_extents(small)[1] == pytest.approx(0.010)
    assert 0.008 <= abs(small.grasp_point[0] - small.com[0]) <= 0.012

    pcb = load_part("pcb")
    assert pcb.grasp_method == "pinch_3" and 0.02 <= pcb.mass <= 0.03
    assert pcb.grasp_width == pytest.approx(2 * half_extents(pcb)[0])
    assert pcb.grasp_point[2] == pytest.approx(0.0188)

    bracket = load_part("steel_bracket")
    heaviest = max(SHIPPED, key=lambda n: load_part(n).mass)
    assert heaviest == "steel_bracket"
    assert math.hypot(*bracket.com[:2]) > 0.005  # clearly off the footprint centre

    brass = load_part("brass_block")
    densest = max(SHIPPED, key=lambda n: load_part(n).mass / _solid_volume(load_part(n)))
    assert brass.mass / _solid_volume(brass) == pytest.approx(8500, rel=0.01)
    assert densest == "brass_block"
    assert brass.mass >= 0.2  # and heavy

    plate = load_part("thin_steel_plate")  # thin sheet, uneven: no face for a cup
    assert plate.mass / _solid_volume(plate) == pytest.approx(7850, rel=0.02)
    assert plate.geometry[0].size[2] == pytest.approx(0.004)  # a 4 mm plate, bent

    peg = load_part("plastic_peg")
    assert peg.grasp_method == "pinch_2" and 0.02 <= peg.mass <= 0.06


def _solid_volume(spec) -> float:
    """The volume of a part's box and cylinder primitives (they do not overlap) [m³]."""
    v = 0.0
    for g in spec.geometry:
        if g.shape == "box":
            v += float(np.prod(g.size))
        elif g.shape == "cylinder":
            v += math.pi * g.size[0] ** 2 * g.size[1]
    return v


def test_half_extents_of_a_box_part():
    np.testing.assert_allclose(half_extents(load_part("brass_block")), [0.035, 0.015, 0.026])


def test_computed_inertia_is_the_uniform_solid(tmp_path):
    brass = load_part("brass_block")  # a hollow box: four walls, 5 mm thick
    m, a, b, c, t = brass.mass, 0.070, 0.030, 0.026, 0.005
    np.testing.assert_allclose(brass.com, [0, 0, c / 2], atol=1e-15)
    # Solid box minus the void (70 x 20 x 16 mm through along x), at the same density.
    rho = m / (a * b * c - a * (b - 2 * t) * (c - 2 * t))
    m_o, m_i = rho * a * b * c, rho * a * (b - 2 * t) * (c - 2 * t)

    def box(mass, x, y, z):
        return np.array([y * y + z * z, x * x + z * z, x * x + y * y]) * mass / 12

    expected = box(m_o, a, b, c) - box(m_i, a, b - 2 * t, c - 2 * t)
    np.testing.assert_allclose(brass.inertia[:3], expected, rtol=1e-12)
    np.testing.assert_allclose(brass.inertia[3:], 0, atol=1e-18)
    data = _base("test_peg")  # a Ø14 x 40 mm POM peg: a cylinder lying along x
    data.update(
        mass=0.0087,
        geometry=[{"shape": "cylinder", "size": [0.007, 0.04], "pose": [0, 0, 0.007, 0, 90, 0]}],
        grasp_point=[0.0, 0.0, 0.007],
        grasp_width=0.04,
        grasp_yaw_deg=0.0,
    )
    peg = load_part(_write(tmp_path, data, "test_peg"))
    r, L, m = 0.007, 0.040, peg.mass
    np.testing.assert_allclose(peg.inertia[0], m * r * r / 2, rtol=1e-12)
    np.testing.assert_allclose(peg.inertia[1], m * (3 * r * r + L * L) / 12, rtol=1e-12)


def test_grasp_pose_in_part():
    bracket = load_part("steel_bracket")  # yaw 90°: the fingers close along the part's y
    X = grasp_pose_in_part(bracket)
    np.testing.assert_allclose(X.translation(), bracket.grasp_point)
    R = X.rotation().matrix()
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-15)  # approach: down into the part
    np.testing.assert_allclose(R[:, 0], [0, 1, 0], atol=1e-15)  # closing axis x_G
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    R0 = grasp_pose_in_part(load_part("pcb")).rotation().matrix()
    np.testing.assert_allclose(R0[:, 0], [1, 0, 0], atol=1e-15)


# --- a mesh part, and a compliant variant -----------------------------------------------------

CUBE_OBJ = """\
v -0.01 -0.01 0
v 0.01 -0.01 0
v 0.01 0.01 0
v -0.01 0.01 0
v -0.01 -0.01 0.02
v 0.01 -0.01 0.02
v 0.01 0.01 0.02
v -0.01 0.01 0.02
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
"""


def _base(name="test_part"):
    return {
        "name": name,
        "grasp_method": "pinch_3",
        "mass": 0.153,
        "geometry": [{"shape": "box", "size": [0.03, 0.03, 0.02], "pose": [0, 0, 0.01, 0, 0, 0]}],
        "grasp_point": [0.0, 0.0, 0.01],
        "grasp_width": 0.03,
    }


def _write(tmp_path: Path, data, name="test_part") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def test_mesh_part(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "cube.obj").write_text(CUBE_OBJ)
    data = _base()
    data["geometry"] = [{"shape": "mesh", "file": "meshes/cube.obj", "size": [1.5]}]
    data["grasp_point"] = [0, 0, 0.015]
    data["mass"] = 0.03
    spec = load_part(_write(tmp_path, data))
    assert Path(spec.geometry[0].file).is_absolute()
    np.testing.assert_allclose(half_extents(spec), [0.015, 0.015, 0.03])
    np.testing.assert_allclose(spec.com, [0, 0, 0.015], atol=1e-12)
    sdf = part_sdf(spec)
    assert (tmp_path / "meshes" / "cube.obj").resolve().as_uri() in sdf
    _, plant, _, body = _build(spec)
    a = 0.03
    I_cm = body.default_spatial_inertia().Shift(spec.com).CalcRotationalInertia()
    np.testing.assert_allclose(np.diag(I_cm.CopyToFullMatrix3()), [0.03 * a * a / 6] * 3)
    # Compliant: the .obj is declared convex, and the model still parses.
    data["contact"] = {"hydroelastic_modulus": 1e6}
    spec = load_part(_write(tmp_path, data))
    assert "<drake:declare_convex/>" in part_sdf(spec)
    _build(spec, ground=True)


def test_bad_mesh(tmp_path):
    inside_out = "\n".join(
        "f " + " ".join(reversed(line.split()[1:])) if line.startswith("f") else line
        for line in CUBE_OBJ.splitlines()
    )
    (tmp_path / "inside_out.obj").write_text(inside_out + "\n")
    (tmp_path / "garbage.obj").write_text("not a mesh\n")
    data = _base()
    data["geometry"] = [{"shape": "mesh", "file": "inside_out.obj"}]
    _expect(_write(tmp_path, data), "geometry", "volume")
    data["geometry"] = [{"shape": "mesh", "file": "garbage.obj"}]
    _expect(_write(tmp_path, data), "geometry[0].file", "cannot read the mesh")
    data["geometry"] = [{"shape": "mesh", "file": "cube.stl"}]
    _expect(_write(tmp_path, data), "geometry[0].file", ".obj")


def test_compliant_part(tmp_path):
    data = _base()
    data["geometry"].append(
        {"shape": "sphere", "size": [0.005], "pose": [0, 0, 0.02, 0, 0, 0], "visual": False}
    )
    data["contact"] = {"hydroelastic_modulus": 5e6, "relaxation_time": 0.05}
    spec = load_part(_write(tmp_path, data))
    diagram, plant, scene_graph, body = _build(spec)
    inspector = scene_graph.model_inspector()
    for gid in plant.GetCollisionGeometriesForBody(body):
        props = inspector.GetProximityProperties(gid)
        assert props.GetProperty("hydroelastic", "hydroelastic_modulus") == 5e6
        assert props.GetProperty("material", "relaxation_time") == 0.05
    assert len(inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()))) == 3


# --- bad input: one line, naming the file and the field, and always an InputError -------------


def _expect(path, field: str, fragment: str = "", name_or_path=None):
    with pytest.raises(InputError) as info:
        load_part(path if name_or_path is None else name_or_path)
    err = info.value
    assert type(err) is InputError
    message = str(err)
    assert "\n" not in message
    assert message.startswith(f"{path}: {field}: "), message
    assert fragment in message, message
    return message


def _bad(tmp_path, field, fragment="", **changes):
    data = _base()
    for key, value in changes.items():
        if value is _DELETE:
            del data[key]
        else:
            data[key] = value
    return _expect(_write(tmp_path, data), field, fragment)


_DELETE = object()


def test_malformed_yaml(tmp_path):
    path = _write(tmp_path, "name: test_part\nmass: [0.1\ngeometry: {\n")
    _expect(path, "<root>", "malformed YAML")


def test_unknown_key(tmp_path):
    _bad(tmp_path, "colour", "unknown key", colour="red")
    data = _base()
    data["geometry"][0]["radius"] = 0.01
    _expect(_write(tmp_path, data), "geometry[0].radius", "unknown key")


def test_grip_scale_is_for_pinch_parts_and_in_range(tmp_path):
    assert load_part(_write(tmp_path, {**_base(), "grip_scale": 2.5})).grip_scale == 2.5
    _bad(tmp_path, "grip_scale", "must be > 0", grip_scale=0.0)
    _bad(tmp_path, "grip_scale", "4", grip_scale=4.5)
    suction = {
        "grasp_method": "large_suction",
        "grasp_point": [0.0, 0.0, 0.02],
        "grasp_width": _DELETE,
        "grip_scale": 2.0,
    }
    _bad(tmp_path, "grip_scale", "only for pinch methods", **suction)


def test_task_names_a_shipped_task_file(tmp_path):
    part = load_part(_write(tmp_path, {**_base(), "task": "pinch_3_wall_by_wall"}))
    assert part_task_path(part).name == "pinch_3_wall_by_wall.yaml"
    assert part_task_path(load_part(_write(tmp_path, _base()))).name == "pinch_3.yaml"
    _bad(tmp_path, "task", "no task file phases/tasks/pinch_9.yaml", task="pinch_9")


def test_place_residual_has_two_entries_within_5_mm(tmp_path):
    part = load_part(_write(tmp_path, {**_base(), "place_residual": [0.001, -0.002]}))
    assert part.place_residual == [0.001, -0.002] and part.place_residual_yaw_deg == 0.0
    _bad(tmp_path, "place_residual", "expected shape 2", place_residual=[0.001])
    _bad(tmp_path, "place_residual", "must be <= 0.005", place_residual=[0.006, 0.0])
    _bad(tmp_path, "place_residual[0]", "finite", place_residual=[float("nan"), 0.0])
    _bad(tmp_path, "place_residual_yaw_deg", "must be >= -5", place_residual_yaw_deg=-7.0)


def test_missing_required_field(tmp_path):
    _bad(tmp_path, "mass", "missing required field", mass=_DELETE)
    _bad(tmp_path, "grasp_point", "missing required field", grasp_point=_DELETE)


def test_wrong_shape(tmp_path):
    _bad(tmp_path, "com", "shape 3", com=[0.0, 0.0])
    _bad(tmp_path, "inertia", "shape 6", inertia=[1e-5, 1e-5, 1e-5])
    data = _base()
    data["geometry"][0]["size"] = [0.03, 0.03]
    _expect(_write(tmp_path, data), "geometry[0].size", "box needs size")


def test_wrong_type(tmp_path):
    _bad(tmp_path, "mass", "expected a number", mass="heavy")
    _bad(tmp_path, "geometry", "expected a list", geometry={"shape": "box"})


@pytest.mark.parametrize("bad", [".nan", ".inf", "-.inf"])
def test_non_finite(tmp_path, bad):
    text = yaml.safe_dump(_base()).replace("mass: 0.153", f"mass: {bad}")
    _expect(_write(tmp_path, text), "mass", "finite")
    text = yaml.safe_dump(_base()) + f"com: [0.0, {bad}, 0.01]\n"
    _expect(_write(tmp_path, text), "com[1]", "finite")


@pytest.mark.parametrize("mass", [0.0, -0.1])
def test_mass_not_positive(tmp_path, mass):
    _bad(tmp_path, "mass", "must be > 0", mass=mass)


def test_mass_in_wrong_units(tmp_path):
    _bad(tmp_path, "mass", "density", mass=153.0)  # grams, not kg


@pytest.mark.parametrize(
    "inertia, fragment",
    [
        ([1e-5, 1e-5, 5e-5, 0, 0, 0], "triangle inequality"),
        ([1e-5, 1e-5, 1e-5, 2e-5, 0, 0], "not positive definite"),
        ([-1e-5, 1e-5, 1e-5, 0, 0, 0], "not positive definite"),
    ],
)
def test_non_physical_inertia(tmp_path, inertia, fragment):
    _bad(tmp_path, "inertia", fragment, inertia=inertia)


def test_unknown_grasp_method(tmp_path):
    _bad(tmp_path, "grasp_method", "must be one of", grasp_method="vacuum")


def test_missing_mesh_file(tmp_path):
    data = _base()
    data["geometry"].append({"shape": "mesh", "file": "meshes/missing.obj", "collision": False})
    message = _expect(_write(tmp_path, data), "geometry[1].file", "not found")
    assert "missing.obj" in message


def test_unknown_part_name():
    with pytest.raises(InputError) as info:
        load_part("no_such_part")
    message = str(info.value)
    assert type(info.value) is InputError and "\n" not in message
    assert message.startswith("<input>: part: unknown part 'no_such_part'")
    assert all(n in message for n in SHIPPED)
    with pytest.raises(InputError, match="cannot read file"):
        load_part("/nonexistent/dir/part.yaml")


def test_semantic_checks(tmp_path):
    # The part frame: bottom at z = 0, footprint centred, +x along the long side.
    geometry = [{"shape": "box", "size": [0.03, 0.03, 0.02], "pose": [0, 0, 0.012, 0, 0, 0]}]
    _bad(tmp_path, "geometry", "lowest point", geometry=geometry, grasp_point=[0, 0, 0.012])
    geometry = [{"shape": "box", "size": [0.03, 0.03, 0.02], "pose": [0.002, 0, 0.01, 0, 0, 0]}]
    _bad(tmp_path, "geometry", "centre of the footprint", geometry=geometry)
    geometry = [{"shape": "box", "size": [0.02, 0.03, 0.02], "pose": [0, 0, 0.01, 0, 0, 0]}]
    _bad(tmp_path, "geometry", "long side", geometry=geometry)
    # Grasp data.
    _bad(tmp_path, "grasp_width", "required for pinch_3", grasp_width=_DELETE)
    _bad(tmp_path, "grasp_width", "0.02..0.09", grasp_width=0.1)
    _bad(tmp_path, "grasp_width", "surface", grasp_width=0.025)
    _bad(tmp_path, "grasp_width", "only for pinch", grasp_method="large_suction")
    _bad(
        tmp_path,
        "grasp_point",
        "upward face",
        grasp_method="large_suction",
        grasp_width=_DELETE,
        grasp_point=[0, 0, 0.01],
    )
    _bad(tmp_path, "grasp_point", "outside the bounding box", grasp_point=[0, 0, 0.03])
    _bad(tmp_path, "com", "outside the bounding box", com=[0.02, 0, 0.01])
    _bad(tmp_path, "contact.mu_dynamic", "mu_static", contact={"mu_static": 0.3})
    _bad(tmp_path, "name", "file name", name="other_name")
    data = _base()
    data["geometry"][0]["file"] = "x.obj"
    _expect(_write(tmp_path, data), "geometry[0].file", "only a mesh")
    _bad(tmp_path, "visual_feature.kind", "must be one of", visual_feature={"kind": "edge"})
    feature = {"min_area_px": 500, "max_area_px": 100}
    _bad(tmp_path, "visual_feature.max_area_px", "min_area_px", visual_feature=feature)
    geometry = [{**_base()["geometry"][0], "color": [1, 1, 1, 2]}]
    _bad(tmp_path, "geometry[0].color", "<= 1.0", geometry=geometry)
