"""Part files: one YAML file per part, no code per part (a new part is data, not code).

A part file ``models/parts/<name>.yaml`` describes a rigid part: its shape (a list of primitives),
mass properties, how it is grasped, what the palm camera looks for on it, and its contact
material. :func:`load_part` reads and validates it; ``config/part_sdf.py`` turns it into an
SDFormat model for ``Parser.AddModelsFromString(sdf, "sdf")``.

Part frame ``P`` (the body frame of the one link the SDFormat model has)
-----------------------------------------------------------------------
* origin at the centre of the part's footprint on its resting bottom face, ``+z_P`` up,
  ``+x_P`` along its long side. Checked on load, within :data:`FRAME_TOLERANCE` (0.5 mm): the
  collision geometry's lowest point is at ``z = 0``; its axis-aligned bounding box is centred on
  the origin in ``x`` and ``y`` (so that ``±half_extents`` are the part's sides, which is what
  seating against a guide needs); and it is no longer along ``y`` than along ``x``.

Schema (SI units; angles in degrees)
------------------------------------
``name`` (required; ``[A-Za-z][A-Za-z0-9_]*``, equal to the file's stem), ``description``.

``grasp_method`` (required): ``large_suction``, ``small_suction``, ``pinch_2`` or ``pinch_3``.

``mass`` (required, kg, > 0). ``com`` (3, m, in P): the centre of mass; if omitted, the centroid
of the collision geometry. ``inertia`` (6: ``ixx iyy izz ixy ixz iyz``, kg·m², about the COM, in
P's axes; the products are the entries of the inertia *matrix*, as in SDFormat, i.e.
``ixy = -∫ x y dm``); it must be positive definite and satisfy the triangle inequality
(each principal moment ≤ the sum of the other two). If omitted, it is computed from the
collision primitives as one uniform solid of the given mass (primitives are assumed not to
overlap), taken about that solid's own centroid and applied at ``com``. As a guard against unit
slips, the mean density ``mass / volume(collision primitives)`` must lie in
:data:`DENSITY_RANGE` (10 to 25 000 kg/m³; hollow parts modelled as solid boxes are fine).

``geometry`` (required, non-empty): primitives ``{shape, size, file, pose, color, collision,
visual}``:

* ``shape``: ``box`` (size ``[x, y, z]``), ``cylinder`` (``[radius, length]``, axis ``z``),
  ``sphere`` (``[radius]``), ``capsule`` (``[radius, length]``, axis ``z``, length of the
  cylindrical part) or ``mesh`` (``file``: a Wavefront ``.obj`` path relative to the part file,
  which must exist; ``size``: optional scale, ``[]``, ``[s]`` or ``[sx, sy, sz]``).
* ``pose``: ``[x, y, z, roll, pitch, yaw]`` of the primitive's frame in P (m, degrees; the
  SDFormat/Drake roll-pitch-yaw convention ``R = Rz(yaw) Ry(pitch) Rx(roll)``).
* ``color``: ``[r, g, b, a]``, 0..1 (the visual's diffuse colour; the palm camera sees it).
* ``collision`` / ``visual`` (default true): which roles the primitive gets. At least one
  primitive must collide. Bounding box, frame checks, computed inertia and the grasp checks use
  the collision primitives only.

``grasp_point`` (required, 3, m, in P): for suction, the suction spot on an upward face (checked:
on the surface, nothing within 1 mm above it); for pinch, the point between the fingers
(checked: inside the bounding box; it may lie in a hollow part's void, its two contact points
must be on the surface, see ``grasp_width``). ``grasp_yaw_deg``: rotation of the hand about the
vertical at the grasp.
``grasp_width`` (m): pinch methods only, required there: the distance between the opposing
contact faces along the closing axis ``x_G`` (see :func:`grasp_pose_in_part`). It must lie in
:data:`GRASP_WIDTH_RANGE` (0.02..0.09 m, the widths the hand's fingers can pinch: they
open up to 90 mm; the project brief sets the 20 mm lower bound), and the two contact
points ``grasp_point ± grasp_width/2 · x_G`` must lie on the part's surface (within 0.5 mm).
The surface checks are skipped when a collision primitive is a mesh. ``grip_scale`` (pinch only,
0 < s ≤ 4, optional): a user's override of the squeeze rule (``controller/handling.py``, from
the part's mass and friction), the multiple of the phases' squeeze (``f_fng_ref``)
(:meth:`~drake_kitting.config.phases.Task.with_grip_scale`).
``place_residual`` ([x, y] m, each within ±5 mm, default 0) and ``place_residual_yaw_deg``
(±5°, default 0): the place teach, where an error-free cycle leaves the part in its seat frame
(measured by ``python -m drake_kitting.kitting.teach_place PART``); the upper system touches
the place pose up by the opposite (``kitting/trial.py``).

``visual_feature``: ``{kind, color_rgb, tolerance, min_area_px, max_area_px}`` with the names
and meanings of ``drake_kitting.station.vision.FeatureSpec``: ``dark_blob`` = pixels with luma
``<= tolerance``; ``color_blob`` = pixels whose every RGB channel is within ``tolerance`` of
``color_rgb`` (0..255); blobs outside ``[min_area_px, max_area_px]`` are ignored.

``contact``: ``mu_static`` (0.5), ``mu_dynamic`` (0.4, must be ≤ ``mu_static``; defaults are for
a moulded resin), ``hydroelastic_modulus`` (Pa; if given the part is *compliant* hydroelastic,
otherwise *rigid* hydroelastic, ``drake:rigid_hydroelastic``, so that the compliant suction pads
make hydroelastic contact with it; part–part and part–fixture contacts, rigid–rigid, fall back to
point contact under ``hydroelastic_with_fallback``), ``dissipation`` (Hunt–Crossley, s/m, used by
the TAMSI/Similar/Lagged approximations), ``relaxation_time`` (s, used by SAP; omitted: the
plant's default), ``mesh_resolution_hint`` (m; omitted: ``2π r / 24`` per round primitive, i.e.
24 edges around its circle; Drake requires a hint for hydroelastic spheres, cylinders and
capsules and ignores it for boxes). Compliant ``.obj`` meshes are declared convex
(``drake:declare_convex``): Drake uses the convex hull of an ``.obj`` for compliant contact.

Every violation raises :class:`~drake_kitting.errors.InputError` with one line
``<file>: <field>: <message>``.
"""

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Capsule, Cylinder, Mesh, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.tree import CalcSpatialInertia, RotationalInertia, SpatialInertia

from drake_kitting import paths
from drake_kitting.config.loading import load_yaml_dataclass, num, required, vec
from drake_kitting.config.pose import pose6
from drake_kitting.errors import InputError

GRASP_METHODS = ("large_suction", "small_suction", "pinch_2", "pinch_3")
SUCTION_METHODS = ("large_suction", "small_suction")
PINCH_METHODS = ("pinch_2", "pinch_3")
SHAPES = ("box", "cylinder", "sphere", "capsule", "mesh")
#: Number of ``size`` entries per primitive shape (a mesh's size is an optional scale).
SIZE_ENTRIES = {"box": (3,), "cylinder": (2,), "sphere": (1,), "capsule": (2,), "mesh": (0, 1, 3)}
SIZE_MEANING = {
    "box": "[x, y, z]",
    "cylinder": "[radius, length]",
    "sphere": "[radius]",
    "capsule": "[radius, length]",
    "mesh": "[] or [scale] or [sx, sy, sz]",
}
MESH_SUFFIXES = (".obj",)
FEATURE_KINDS = ("dark_blob", "color_blob")
#: Pinch parts: the allowed distance between the opposing contact faces [m].
GRASP_WIDTH_RANGE = (0.02, 0.09)
#: Tolerance of the part-frame and grasp-point checks [m].
FRAME_TOLERANCE = 0.5e-3
#: Allowed mean density [kg/m³] of mass over the collision geometry's volume.
DENSITY_RANGE = (10.0, 25000.0)
#: Segments around a round primitive's circle for the default mesh resolution hint.
HINT_SEGMENTS = 24
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


@dataclass
class Primitive:
    """One geometric primitive of a part (see the module docstring)."""

    shape: str = required("box", choices=SHAPES)
    size: list[float] = field(default_factory=list, metadata={"positive": True})
    #: Mesh file (mesh only); relative to the part file. :func:`load_part` makes it absolute.
    file: str = ""
    pose: list[float] = vec(6)
    color: list[float] = vec(4, [0.6, 0.6, 0.6, 1.0], min=0.0, max=1.0)
    collision: bool = True
    visual: bool = True


@dataclass
class VisualFeature:
    """What the palm camera looks for on the part; field names as ``vision.FeatureSpec``."""

    kind: str = field(default="dark_blob", metadata={"choices": FEATURE_KINDS})
    #: Target colour, 0..255 (``color_blob`` only).
    color_rgb: list[float] = vec(3, min=0.0, max=255.0)
    #: ``dark_blob``: luma threshold; ``color_blob``: largest per-channel difference (0..255).
    tolerance: float = num(80.0, min=0.0, max=255.0)
    min_area_px: float = num(30.0, positive=True)
    max_area_px: float = num(20000.0, positive=True)


@dataclass
class ContactSpec:
    """Contact material of the part's collision geometry."""

    mu_static: float = num(0.5, nonnegative=True)
    mu_dynamic: float = num(0.4, nonnegative=True)
    #: Pa. Given: compliant hydroelastic; omitted: rigid hydroelastic.
    hydroelastic_modulus: float | None = field(default=None, metadata={"positive": True})
    #: Hunt–Crossley dissipation [s/m] (TAMSI / Similar / Lagged).
    dissipation: float = num(10.0, nonnegative=True)
    #: Kelvin–Voigt relaxation time [s] (SAP); omitted: the plant's default.
    relaxation_time: float | None = field(default=None, metadata={"positive": True})
    #: Hydroelastic tessellation [m]; omitted: 2πr/24 per round primitive.
    mesh_resolution_hint: float | None = field(default=None, metadata={"positive": True})


@dataclass
class PartSpec:
    """A part, as read from ``models/parts/<name>.yaml`` (see the module docstring)."""

    name: str = required("")
    description: str = ""
    grasp_method: str = required("", choices=GRASP_METHODS)
    mass: float = required(0.0, positive=True)
    #: Centre of mass in P [m]; None: the collision geometry's centroid (set by load_part).
    com: list[float] | None = field(default=None, metadata={"shape": (3,)})
    #: ixx iyy izz ixy ixz iyz about the COM [kg m²]; None: computed (set by load_part).
    inertia: list[float] | None = field(default=None, metadata={"shape": (6,)})
    geometry: list[Primitive] = required([])
    grasp_point: list[float] = required([0.0, 0.0, 0.0], shape=(3,))
    grasp_yaw_deg: float = 0.0
    #: Pinch only: distance between the opposing contact faces [m].
    grasp_width: float | None = field(default=None, metadata={"positive": True})
    visual_feature: VisualFeature = field(default_factory=VisualFeature)
    contact: ContactSpec = field(default_factory=ContactSpec)
    #: The intended seat's clearance from each of the guide's two side walls [m]: 0 for a part
    #: placed by guide contact (pushed into the corner); a part placed by the camera on the
    #: guide's mark is seated clear of the walls, which it must not touch on the way down.
    seat_clearance: float = num(0.0, nonnegative=True, max=0.01)
    #: Pinch only, an optional user override: the multiple of the phase library's squeeze
    #: (eq. 4's set-point ``f_fng_ref``). Omitted (None): the squeeze rule of
    #: ``controller/handling.py`` sets it from the part's mass and friction.
    grip_scale: float | None = field(default=None, metadata={"positive": True, "max": 4.0})
    #: The place teach (``kitting/teach_place.py``): where a cycle without pose or sensor
    #: errors leaves the part in its seat, [x, y] in the seat frame [m], and its yaw there
    #: [deg]. The upper system gives the place pose shifted by the opposite (``trial.py``), as a
    #: cell's place position is touched up once per part type. For parts placed by the camera
    #: on the guide's mark; a part pushed into the guide's corner is placed by the walls.
    place_residual: list[float] = vec(2, min=-0.005, max=0.005)
    place_residual_yaw_deg: float = num(0.0, min=-5.0, max=5.0)
    #: The task that kits this part: a file ``phases/tasks/<task>.yaml``; empty, the grasp
    #: method's own (``phases/tasks/<grasp_method>.yaml``). Part data: e.g. the PCB is placed
    #: by guide contact one wall at a time (``pinch_3_wall_by_wall``), the Experiment-1 parts
    #: by the shared ``pinch_3``.
    task: str = ""


# --- finding and loading ----------------------------------------------------------------------


def list_parts() -> list[str]:
    """The names of the shipped parts (``models/parts/*.yaml``), sorted."""
    return sorted(p.stem for p in Path(paths.PARTS_DIR).glob("*.yaml"))


def part_path(name_or_path: str | Path) -> Path:
    """The file of a part: a bare name is looked up in ``PARTS_DIR``, anything else is a path.

    A name is "bare" unless it is a ``Path``, contains a path separator or ends in ``.yaml`` /
    ``.yml``. An unknown bare name raises ``InputError(None, "part", ...)`` listing the known
    parts (callers that know which file and field named the part re-attribute it).
    """
    if isinstance(name_or_path, Path):
        return name_or_path
    text = str(name_or_path)
    if "/" in text or "\\" in text or text.endswith((".yaml", ".yml")):
        return Path(text)
    path = Path(paths.PARTS_DIR) / f"{text}.yaml"
    if not _NAME_RE.match(text) or not path.is_file():
        known = ", ".join(list_parts()) or "none"
        raise InputError(None, "part", f"unknown part {text!r} (known parts: {known})")
    return path


def load_part(name_or_path: str | Path) -> PartSpec:
    """Load and validate a part file; see the module docstring for the schema and checks.

    The returned spec has absolute mesh paths and ``com`` and ``inertia`` always set (computed
    from the geometry where the file omits them).
    """
    path = part_path(name_or_path)
    spec = load_yaml_dataclass(path, PartSpec)
    return validate_part(spec, path)


def validate_part(spec: PartSpec, file: str | Path | None = None) -> PartSpec:
    """The semantic checks of the schema; returns ``spec`` with mesh paths and mass properties
    resolved. ``file``: the part file (mesh paths are relative to it; its stem must be the name).
    """
    base = Path(file).resolve().parent if file is not None else Path.cwd()
    if not _NAME_RE.match(spec.name):
        raise InputError(file, "name", f"must match [A-Za-z][A-Za-z0-9_]*, got {spec.name!r}")
    if file is not None and Path(file).stem != spec.name:
        raise InputError(
            file, "name", f"must equal the file name {Path(file).stem!r}, got {spec.name!r}"
        )
    _validate_primitives(spec, file, base)
    lo, hi = _collision_aabb(spec)
    _validate_frame(lo, hi, file)
    _validate_contact(spec.contact, file)
    feature = spec.visual_feature
    if feature.max_area_px < feature.min_area_px:
        raise InputError(
            file,
            "visual_feature.max_area_px",
            f"must be >= min_area_px ({feature.min_area_px!r}), got {feature.max_area_px!r}",
        )
    try:
        volume, com, inertia = _geometry_mass_properties(spec)
    except (RuntimeError, ValueError) as e:  # a mesh Drake cannot integrate over
        raise InputError(file, "geometry", f"cannot compute the volume: {e}") from None
    if not volume > 0:
        raise InputError(
            file,
            "geometry",
            f"the collision volume is {volume!r} m³ (is a mesh open or wound inside out?)",
        )
    density = spec.mass / volume
    if not DENSITY_RANGE[0] <= density <= DENSITY_RANGE[1]:
        raise InputError(
            file,
            "mass",
            f"{spec.mass!r} kg over the collision volume of {volume * 1e6:.4g} cm³ is a mean "
            f"density of {density:.4g} kg/m³, outside {DENSITY_RANGE[0]:g}..{DENSITY_RANGE[1]:g} "
            "(are the mass in kg and the sizes in m?)",
        )
    if spec.com is None:
        spec.com = [float(x) for x in com]
    elif not _inside(np.asarray(spec.com), lo, hi, FRAME_TOLERANCE):
        raise InputError(
            file, "com", f"{_mm(spec.com)} mm lies outside the bounding box {_box_mm(lo, hi)}"
        )
    if spec.inertia is None:
        spec.inertia = _inertia6(inertia * spec.mass / volume)
    else:
        _validate_inertia(spec.inertia, file)
    _validate_grasp(spec, lo, hi, file)
    return spec


# --- geometry ---------------------------------------------------------------------------------


def _pose(prim: Primitive) -> RigidTransform:
    """The primitive's pose in the part frame."""
    return pose6(prim.pose)


def _mesh_scale(prim: Primitive) -> np.ndarray:
    """A mesh's size as a 3-vector scale: [] → 1, [s] → s, [sx, sy, sz] as is."""
    s = [float(x) for x in prim.size]
    if len(s) == 3:
        return np.asarray(s)
    return np.full(3, s[0] if s else 1.0)


def _shape(prim: Primitive):
    s = prim.size
    if prim.shape == "box":
        return Box(*s)
    if prim.shape == "cylinder":
        return Cylinder(s[0], s[1])
    if prim.shape == "sphere":
        return Sphere(s[0])
    if prim.shape == "capsule":
        return Capsule(s[0], s[1])
    return Mesh(prim.file, _mesh_scale(prim))


def _collision_primitives(spec: PartSpec) -> list[Primitive]:
    return [g for g in spec.geometry if g.collision]


def _validate_primitives(spec: PartSpec, file, base: Path) -> None:
    if not spec.geometry:
        raise InputError(file, "geometry", "needs at least one primitive")
    for k, g in enumerate(spec.geometry):
        where = f"geometry[{k}]"
        if len(g.size) not in SIZE_ENTRIES[g.shape]:
            raise InputError(
                file,
                f"{where}.size",
                f"a {g.shape} needs size {SIZE_MEANING[g.shape]}, got {len(g.size)} entries",
            )
        if not (g.collision or g.visual):
            raise InputError(file, where, "neither collision nor visual: the primitive is unused")
        if g.shape != "mesh":
            if g.file:
                raise InputError(file, f"{where}.file", f"only a mesh has a file, not a {g.shape}")
            continue
        if not g.file:
            raise InputError(file, f"{where}.file", "a mesh needs a file")
        mesh_path = Path(g.file)
        mesh_path = mesh_path if mesh_path.is_absolute() else base / mesh_path
        if mesh_path.suffix.lower() not in MESH_SUFFIXES:
            raise InputError(
                file, f"{where}.file", f"must be a Wavefront .obj file, got {g.file!r}"
            )
        if not mesh_path.is_file():
            raise InputError(file, f"{where}.file", f"mesh file not found: {mesh_path}")
        g.file = str(mesh_path.resolve())
        try:
            _mesh_vertices(g)
        except (RuntimeError, ValueError) as e:
            raise InputError(file, f"{where}.file", f"cannot read the mesh: {e}") from None
    if not _collision_primitives(spec):
        raise InputError(file, "geometry", "at least one primitive must have collision: true")


def _mesh_vertices(prim: Primitive) -> np.ndarray:
    hull = Mesh(prim.file, _mesh_scale(prim)).GetConvexHull()
    return np.array([hull.vertex(i) for i in range(hull.num_vertices())])


def _primitive_aabb(prim: Primitive) -> tuple[np.ndarray, np.ndarray]:
    X = _pose(prim)
    R = X.rotation().matrix()
    p = X.translation()
    s = prim.size
    if prim.shape == "mesh":
        v = _mesh_vertices(prim) @ R.T + p
        return v.min(axis=0), v.max(axis=0)
    if prim.shape == "box":
        half = np.abs(R) @ (np.asarray(s) / 2)
    elif prim.shape == "sphere":
        half = np.full(3, s[0])
    else:  # cylinder, capsule: axis z of the primitive
        axis = np.abs(R[:, 2])
        radial = np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0)) if prim.shape == "cylinder" else 1.0
        half = axis * s[1] / 2 + s[0] * radial
    return p - half, p + half


def _aabb(prims: list[Primitive]) -> tuple[np.ndarray, np.ndarray]:
    boxes = [_primitive_aabb(g) for g in prims]
    return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)


def _collision_aabb(spec: PartSpec) -> tuple[np.ndarray, np.ndarray]:
    return _aabb(_collision_primitives(spec))


def bounding_box(spec: PartSpec) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) corners of the collision geometry's axis-aligned bounding box in P [m]."""
    return _collision_aabb(spec)


def half_extents(spec: PartSpec) -> np.ndarray:
    """``[half size in x, half size in y, height]`` of the collision geometry's bounding box [m].

    The part frame convention puts the box's centre at x = y = 0 and its bottom at z = 0, so the
    part's sides are at ``x = ±hx``, ``y = ±hy`` and its top at ``z = height``.
    """
    lo, hi = _collision_aabb(spec)
    return np.array([(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, hi[2]])


def _validate_frame(lo: np.ndarray, hi: np.ndarray, file) -> None:
    if abs(lo[2]) > FRAME_TOLERANCE:
        raise InputError(
            file,
            "geometry",
            f"the lowest point is at z = {lo[2] * 1e3:.3f} mm; the part frame's origin must be "
            "on the resting bottom face (z = 0 within 0.5 mm)",
        )
    centre = (lo + hi) / 2
    if np.any(np.abs(centre[:2]) > FRAME_TOLERANCE):
        raise InputError(
            file,
            "geometry",
            f"the bounding box is centred at x, y = {_mm(centre[:2])} mm; the part frame's origin "
            "must be at the centre of the footprint (within 0.5 mm)",
        )
    if (hi[1] - lo[1]) > (hi[0] - lo[0]) + FRAME_TOLERANCE:
        raise InputError(
            file,
            "geometry",
            f"the part is longer in y ({(hi[1] - lo[1]) * 1e3:.2f} mm) than in x "
            f"({(hi[0] - lo[0]) * 1e3:.2f} mm); +x must run along its long side",
        )


def _signed_distance(prim: Primitive, p_P: np.ndarray) -> float:
    """Signed distance [m] from a point in P to a non-mesh primitive (negative inside)."""
    q = _pose(prim).inverse().multiply(p_P)
    s = prim.size
    if prim.shape == "box":
        d = np.abs(q) - np.asarray(s) / 2
        return float(np.linalg.norm(np.maximum(d, 0.0)) + min(d.max(), 0.0))
    if prim.shape == "sphere":
        return float(np.linalg.norm(q) - s[0])
    if prim.shape == "capsule":
        z = np.clip(q[2], -s[1] / 2, s[1] / 2)
        return float(np.linalg.norm(q - [0.0, 0.0, z]) - s[0])
    dr = math.hypot(q[0], q[1]) - s[0]
    dz = abs(q[2]) - s[1] / 2
    return float(min(max(dr, dz), 0.0) + math.hypot(max(dr, 0.0), max(dz, 0.0)))


def signed_distance(spec: PartSpec, p_P) -> float | None:
    """Signed distance [m] from a point in P to the collision geometry (min over primitives:
    exact outside, an upper bound inside); None if a collision primitive is a mesh."""
    prims = _collision_primitives(spec)
    if any(g.shape == "mesh" for g in prims):
        return None
    p = np.asarray(p_P, dtype=float)
    return min(_signed_distance(g, p) for g in prims)


def pinched_face_bottom(spec: PartSpec, step: float = 0.0005) -> float | None:
    """The height above the part's bottom [m] where its pinched faces begin: the lowest height at
    which the part fills at least half the length of both faces (just inside them, at ±
    ``grasp_width`` / 2 along the grasp's closing axis x_G). Standoffs and feet, which fill a few
    millimetres of a face's length, do not count. None without a pinch or with mesh geometry."""
    if spec.grasp_method not in ("pinch_2", "pinch_3") or not spec.grasp_width:
        return None
    prims = _collision_primitives(spec)
    if any(g.shape == "mesh" for g in prims):
        return None
    lo, hi = _collision_aabb(spec)
    yaw = math.radians(spec.grasp_yaw_deg)
    axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    along = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    # The faces' length: the part's extent along them, through the grasp point.
    extent = abs(along[0]) * (hi[0] - lo[0]) + abs(along[1]) * (hi[1] - lo[1])
    centre = np.array([spec.grasp_point[0], spec.grasp_point[1], 0.0])
    inset = spec.grasp_width / 2 - 0.0005
    ts = np.linspace(-0.45, 0.45, 19) * extent
    for z in np.arange(lo[2] + step / 2, hi[2], step):
        filled = [
            np.mean(
                [
                    min(
                        _signed_distance(g, centre + side * inset * axis + t * along + [0, 0, z])
                        for g in prims
                    )
                    < 0.0
                    for t in ts
                ]
            )
            for side in (-1.0, 1.0)
        ]
        if min(filled) >= 0.5:
            return float(z - step / 2 - lo[2])
    return None


# --- mass properties --------------------------------------------------------------------------


def _geometry_mass_properties(spec: PartSpec) -> tuple[float, np.ndarray, np.ndarray]:
    """(volume, centroid, 3×3 inertia about the centroid at unit density) of the collision
    primitives, assumed disjoint."""
    total = SpatialInertia.Zero()
    for g in _collision_primitives(spec):
        X_PS = _pose(g)
        M_SSo_S = CalcSpatialInertia(_shape(g), 1.0)
        total += M_SSo_S.ReExpress(X_PS.rotation()).Shift(-X_PS.translation())
    volume = total.get_mass()
    com = total.get_com()
    inertia = total.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
    return volume, np.asarray(com), inertia


def _inertia6(m: np.ndarray) -> list[float]:
    return [float(m[0, 0]), float(m[1, 1]), float(m[2, 2])] + [
        float(m[0, 1]),
        float(m[0, 2]),
        float(m[1, 2]),
    ]


def inertia_matrix(inertia6) -> np.ndarray:
    """``[ixx, iyy, izz, ixy, ixz, iyz]`` → the symmetric 3×3 inertia matrix."""
    ixx, iyy, izz, ixy, ixz, iyz = (float(x) for x in inertia6)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _validate_inertia(inertia6, file) -> None:
    m = inertia_matrix(inertia6)
    eig = np.linalg.eigvalsh(m)
    if eig[0] <= 0.0:
        raise InputError(
            file,
            "inertia",
            f"not positive definite (principal moments {_fmt_list(eig)} kg m²)",
        )
    tol = 1e-9 * eig.sum()
    if eig[2] > eig[0] + eig[1] + tol:
        raise InputError(
            file,
            "inertia",
            f"principal moments {_fmt_list(eig)} kg m² violate the triangle inequality "
            "(the largest exceeds the sum of the other two)",
        )


def spatial_inertia(spec: PartSpec) -> SpatialInertia:
    """``M_PPo_P``: the part's spatial inertia about the part frame's origin, in P."""
    com, inertia6 = spec.com, spec.inertia
    if com is None or inertia6 is None:
        volume, c, i_unit = _geometry_mass_properties(spec)
        com = c if com is None else com
        inertia6 = _inertia6(i_unit * spec.mass / volume) if inertia6 is None else inertia6
    ixx, iyy, izz, ixy, ixz, iyz = (float(x) for x in inertia6)
    i_cm = RotationalInertia(ixx, iyy, izz, ixy, ixz, iyz)
    return SpatialInertia.MakeFromCentralInertia(spec.mass, np.asarray(com, float), i_cm)


# --- contact ----------------------------------------------------------------------------------


def _validate_contact(c: ContactSpec, file) -> None:
    if c.mu_dynamic > c.mu_static:
        raise InputError(
            file,
            "contact.mu_dynamic",
            f"must be <= mu_static ({c.mu_static!r}), got {c.mu_dynamic!r}",
        )


def _resolution_hint(spec: PartSpec, prim: Primitive) -> float | None:
    if spec.contact.mesh_resolution_hint is not None:
        return spec.contact.mesh_resolution_hint
    if prim.shape in ("sphere", "cylinder", "capsule"):
        return 2 * math.pi * prim.size[0] / HINT_SEGMENTS
    return None


# --- grasp ------------------------------------------------------------------------------------


def grasp_pose_in_part(spec: PartSpec) -> RigidTransform:
    """``X_PG``: the grasp frame G in the part frame P.

    G's origin is ``grasp_point``. Its axes follow the palm frame's convention
    (``hand_geometry``: ``+z`` along the approach, towards the work): ``z_G = -z_P`` points down
    into the part; ``x_G`` is ``x_P`` turned by ``grasp_yaw_deg`` about the vertical ``z_P`` and
    is the fingers' closing axis for pinch grasps (``grasp_width`` is measured along it);
    ``y_G = z_G × x_G``. So ``X_PG = [Rz(yaw) Rx(180°), grasp_point]``, and the palm's target
    pose at the grasp is ``X_WP_part @ X_PG`` (then offset along ``z_G`` as the task needs).
    """
    R = RotationMatrix.MakeZRotation(math.radians(spec.grasp_yaw_deg)).multiply(
        RotationMatrix.MakeXRotation(math.pi)
    )
    return RigidTransform(R, np.asarray(spec.grasp_point, dtype=float))


def _validate_grasp(spec: PartSpec, lo: np.ndarray, hi: np.ndarray, file) -> None:
    p = np.asarray(spec.grasp_point, dtype=float)
    pinch = spec.grasp_method in PINCH_METHODS
    if pinch:
        if spec.grasp_width is None:
            raise InputError(file, "grasp_width", f"required for {spec.grasp_method}")
        w_lo, w_hi = GRASP_WIDTH_RANGE
        if not w_lo <= spec.grasp_width <= w_hi:
            raise InputError(
                file,
                "grasp_width",
                f"must be within {w_lo}..{w_hi} m (the hand's finger opening), "
                f"got {spec.grasp_width!r}",
            )
    elif spec.grasp_width is not None:
        raise InputError(file, "grasp_width", f"only for pinch methods, not {spec.grasp_method}")
    if spec.grip_scale is not None and not pinch:
        raise InputError(file, "grip_scale", f"only for pinch methods, not {spec.grasp_method}")
    if spec.task and not paths.task_file(spec.task).is_file():
        raise InputError(
            file, "task", f"no task file phases/tasks/{spec.task}.yaml for {spec.task!r}"
        )
    if not _inside(p, lo, hi, FRAME_TOLERANCE):
        raise InputError(
            file, "grasp_point", f"{_mm(p)} mm lies outside the bounding box {_box_mm(lo, hi)}"
        )
    if signed_distance(spec, p) is None:
        return  # a mesh: no exact distance; the bounding-box check above must do
    d = signed_distance(spec, p)
    if not pinch:
        above = signed_distance(spec, p + [0.0, 0.0, 1e-3])
        if abs(d) > FRAME_TOLERANCE or above < FRAME_TOLERANCE:
            raise InputError(
                file,
                "grasp_point",
                f"a suction spot must be on an upward face: {_mm(p)} mm is "
                f"{d * 1e3:.2f} mm from the surface and {above * 1e3:.2f} mm from it 1 mm above",
            )
        return
    # Pinch: the point between the fingers may be in a hollow part's void (a tube, a channel);
    # the bounding box above and the contact points below are what the grasp needs.
    R_PG = grasp_pose_in_part(spec).rotation()
    x_G = np.array(R_PG.matrix()[:, 0])
    for sign in (+1.0, -1.0):
        c = p + sign * spec.grasp_width / 2 * x_G
        dc = signed_distance(spec, c)
        if abs(dc) > FRAME_TOLERANCE:
            raise InputError(
                file,
                "grasp_width",
                f"the contact point {_mm(c)} mm (grasp_point {'+-'[sign < 0]} grasp_width/2 "
                f"along the closing axis, yaw {spec.grasp_yaw_deg:g}°) is {dc * 1e3:.2f} mm from "
                "the part's surface",
            )


# --- SDFormat ---------------------------------------------------------------------------------


def _inside(p: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> bool:
    return bool(np.all(p >= lo - tol) and np.all(p <= hi + tol))


def _mm(v) -> str:
    return "(" + ", ".join(f"{x * 1e3:.2f}" for x in v) + ")"


def _box_mm(lo, hi) -> str:
    return f"{_mm(lo)}..{_mm(hi)} mm"


def _fmt_list(v) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]"


__all__ = [
    "GRASP_METHODS",
    "GRASP_WIDTH_RANGE",
    "ContactSpec",
    "PartSpec",
    "Primitive",
    "VisualFeature",
    "bounding_box",
    "grasp_pose_in_part",
    "half_extents",
    "inertia_matrix",
    "list_parts",
    "load_part",
    "part_path",
    "signed_distance",
    "spatial_inertia",
    "validate_part",
]
