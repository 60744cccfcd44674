"""Palm camera feature extraction: raw RGBA image -> the camera error Δcam of eq. (5).

Abe et al. (OMRON) convert the palm camera image into three numbers in vision phases
(i_VFB = 1): the pixel error of a visual feature along the two image axes and its yaw error about
the optical axis, ``Δcam = (du, dv, dyaw)``. The controller turns them into a pose error with
``Δx = K_cam R_arm Δcam`` (eq. 5). This module is the raw data layer's half of that: it finds the
feature, measures it against a reference, and says explicitly when there is no feature.

Image conventions (Drake's camera frame C, which for the palm camera is the palm frame P):

* ``u`` is the column index (image x, ``+x_C`` = ``+x_P``), ``v`` the row index (image y,
  ``+y_C`` = ``+y_P``), both at pixel centres: pixel (0, 0) is at ``u = v = 0``.  With Drake's
  ``CameraInfo(width, height, fov_y)`` the optical axis is at ``((width-1)/2, (height-1)/2)``.
* ``yaw`` is the angle of the feature's major axis from ``+u`` towards ``+v``, which is a
  right-handed rotation about the optical axis ``+z_C`` (the approach axis, pointing at the work).
* ``du, dv, dyaw`` are *feature minus reference*.

Features
--------
``dark_blob``: pixels whose luma (``cv2.COLOR_RGBA2GRAY``, ITU-R BT.601) is ``<= tolerance``, e.g.
the black disc guide mark on a white patch of the place fixture.
``color_blob``: pixels whose every RGB channel is within ``tolerance`` of ``color_rgb``
(an L∞ colour distance, one ``cv2.inRange``), e.g. a part's top face against the conveyor.

Of the 8-connected components of that mask, those that touch the image border (cut by it: their
centroid would be biased) and those outside ``[min_area_px, max_area_px]`` are discarded; the
largest remaining one is the feature. Its centroid and orientation come from its pixel moments
(``cv2.moments`` on the component's own pixels), so sub-pixel accuracy is kept for any shape.

A square (or near-square) blob has no major axis: its second moments are isotropic. Its yaw is
then read from its 4-fold moment instead, known modulo 90° (``Features.yaw_period``), when it
is near square (:data:`MAX_SQUARE_ELONGATION`) and has one (:data:`MIN_SQUARE_ANISOTROPY`; a disc
has none and stays without a yaw). Our addition: the paper's parts all had an elongated feature;
a near-square part picked without its yaw kept the given pose's yaw error and its view's
unfinished turn (measured on generated small-suction parts: 2.0–2.9° off in the seat).
"""

import copy
import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

from drake_kitting.errors import InputError

FEATURE_KINDS = ("dark_blob", "color_blob")

#: Below this normalised second-moment anisotropy, sqrt((mu20-mu02)^2 + 4 mu11^2) / (mu20+mu02)
#: (0 for a disc or a square, 0.6 for a 2:1 rectangle, 1 for a line), the blob has no usable
#: major axis: ``Features.yaw_defined`` is False and ``dyaw`` is reported as 0. The yaw's noise
#: grows as 1 / anisotropy: the 70 x 60 mm PCB (0.15, its components' edges aliasing under
#: sub-pixel motion) jittered by ±1.5° and kept the visual feedback from ever coming to rest.
#: An 18 × 14 mm box (0.28) seen from 70 mm reads its turns within 0.2° (0.2-0.5° std).
MIN_YAW_ANISOTROPY = 0.2
#: A near-isotropic blob whose 4-fold moment |Σ (du + i dv)⁴| / Σ |du + i dv|⁴ reaches this is a
#: square: its yaw is known modulo 90° (:func:`_square_yaw`). A square gives 0.43 (0.39-0.43 when
#: pixelated, measured), a regular octagon or a disc 0.
MIN_SQUARE_ANISOTROPY = 0.3
#: Only a blob this close to isotropic (2-fold anisotropy; a 1.13:1 rectangle) is read as a
#: square. Nearer a rectangle the 4-fold moment weakens (0.27 at 1.36:1) and a part's step or
#: its sides in perspective bias it: a 16 × 12 mm stepped box read 8° off.
MAX_SQUARE_ELONGATION = 0.12

#: Layout of the ``camera_features`` output port and of the extractor's discrete state.
CAMERA_FEATURES_SIZE = 5  # [valid, du, dv, dyaw, yaw_valid]
#: Layout of the ``camera_plane`` output port: [valid, n_x, n_y, n_z, d], the plane n·p = d in
#: the camera frame (|n| = 1, pointing away from the camera; d > 0 its distance) [m].
CAMERA_PLANE_SIZE = 5
#: The plane is fitted to every PLANE_STEP-th pixel of each PLANE_STEP-th row.
PLANE_STEP = 2
#: A plane needs at least this many sampled pixels (after trimming) to be reported.
PLANE_MIN_PIXELS = 200
#: The fit's passes keep the pixels within these of the previous pass's plane [m]: the first
#: drops a wall's side seen edge-on, the last the patch and the bar under the mark (0.2 and
#: 0.5 mm proud of the fixture's top).
PLANE_TRIM_M = (1e-3, 1e-4)


@dataclass
class FeatureSpec:
    """What to look for in the palm camera image and where it should be when aligned.

    Loadable by ``pydrake.common.yaml.yaml_load_typed(schema=FeatureSpec, ...)``; check it with
    :func:`validate_feature_spec`.

    Attributes:
        kind: ``"dark_blob"`` or ``"color_blob"``.
        color_rgb: target colour (3 entries, 0..255); used by ``color_blob`` only.
        tolerance: ``dark_blob``: luma threshold (a pixel belongs to the feature iff its luma is
            ``<= tolerance``); ``color_blob``: largest allowed absolute difference per RGB channel.
        min_area_px: smallest accepted blob, in pixels (> 0).
        max_area_px: largest accepted blob, in pixels (>= min_area_px).
        reference_px: ``[u, v]`` where the feature's centroid appears when aligned; empty (the
            default) means the image centre ``((width-1)/2, (height-1)/2)``.
        reference_yaw: major-axis angle [rad] of the feature when aligned (see module docstring).
        reference_shift_px: ``[du, dv]`` added to ``reference_px`` when the feature appears at
            ``reference_size_px`` (the square root of its area; a dark blob's with its edge
            pixels weighed by coverage, :func:`_coverage_area`), and scaled by its size as
            seen: a reference that stays at the same distance from the feature, measured in the
            feature's own size, whatever the camera's focal length or depth (the mark seen beside
            a held part, ``kitting/mark_view.py``). Empty: no shift.
        reference_size_px: the feature's size [px] (square root of its area) at which
            ``reference_shift_px`` holds; > 0 where a shift is given.
        max_yaw_error: > 0: only a blob with a major axis within this of ``reference_yaw``
            [rad] is the feature (the largest such); 0 (the default): the largest blob. The
            guide mark, a bar, is told so from other dark blobs of its size in view: a hollow
            part's shadowed inside alternated with it frame by frame and the alignment timed
            out (docs/design_notes.md, session 15).
        plane_gate_m: > 0: with a depth image, also fit the plane the feature lies on
            (:func:`fit_plane`) to the pixels whose depth is within this [m] of the feature's
            median depth (the guide mark's fixture top, not the held part or the walls' tops,
            6 mm up); 0 (the default): no plane.
    """

    kind: str = "dark_blob"
    color_rgb: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    tolerance: float = 80.0
    min_area_px: float = 30.0
    max_area_px: float = 20000.0
    reference_px: list[float] = field(default_factory=list)
    reference_yaw: float = 0.0
    reference_shift_px: list[float] = field(default_factory=list)
    reference_size_px: float = 0.0
    max_yaw_error: float = 0.0
    plane_gate_m: float = 0.0


def _finite(x) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def validate_feature_spec(spec: FeatureSpec, file, field: str) -> None:
    """Raise ``InputError(file, f"{field}.<attribute>", ...)`` if ``spec`` is not usable."""

    def bad(attr: str, message: str):
        raise InputError(file, f"{field}.{attr}", message)

    if spec.kind not in FEATURE_KINDS:
        bad("kind", f"must be one of {', '.join(FEATURE_KINDS)}; got {spec.kind!r}")
    if spec.kind == "color_blob":
        rgb = list(spec.color_rgb)
        if len(rgb) != 3:
            bad("color_rgb", f"must have 3 entries (R, G, B); got {len(rgb)}")
        if not all(_finite(c) and 0.0 <= float(c) <= 255.0 for c in rgb):
            bad("color_rgb", f"entries must be finite and within 0..255; got {rgb}")
    if not (_finite(spec.tolerance) and 0.0 <= float(spec.tolerance) <= 255.0):
        bad("tolerance", f"must be finite and within 0..255; got {spec.tolerance}")
    if not (_finite(spec.min_area_px) and float(spec.min_area_px) > 0.0):
        bad("min_area_px", f"must be finite and > 0; got {spec.min_area_px}")
    if not _finite(spec.max_area_px):
        bad("max_area_px", f"must be finite; got {spec.max_area_px}")
    if float(spec.max_area_px) < float(spec.min_area_px):
        bad(
            "max_area_px",
            f"must be >= min_area_px ({spec.min_area_px}); got {spec.max_area_px}",
        )
    ref = list(spec.reference_px)
    if len(ref) not in (0, 2):
        bad("reference_px", f"must have 2 entries [u, v] (or none for the centre); got {len(ref)}")
    if not all(_finite(c) for c in ref):
        bad("reference_px", f"entries must be finite; got {ref}")
    if not _finite(spec.reference_yaw):
        bad("reference_yaw", f"must be finite; got {spec.reference_yaw}")
    if not (_finite(spec.max_yaw_error) and float(spec.max_yaw_error) >= 0.0):
        bad("max_yaw_error", f"must be finite and >= 0; got {spec.max_yaw_error}")
    if not (_finite(spec.plane_gate_m) and float(spec.plane_gate_m) >= 0.0):
        bad("plane_gate_m", f"must be finite and >= 0; got {spec.plane_gate_m}")
    shift = list(spec.reference_shift_px)
    if len(shift) not in (0, 2) or not all(_finite(c) for c in shift):
        bad("reference_shift_px", f"must be 2 finite entries [du, dv] (or none); got {shift}")
    if shift and not (_finite(spec.reference_size_px) and float(spec.reference_size_px) > 0.0):
        bad(
            "reference_size_px",
            f"must be finite and > 0 with a shift; got {spec.reference_size_px}",
        )


@dataclass
class Features:
    """One frame's Δcam (eq. 5) and the blob it came from.

    Attributes:
        valid: a feature was found. When False, ``du = dv = dyaw = area_px = 0`` and
            ``centroid_px = (nan, nan)``: there is nothing to servo on (blackout, feature out of
            view or cut by the border, too small or too large).
        du, dv: centroid minus ``reference_px`` [pixels] along image x (u) and image y (v).
        dyaw: major-axis angle minus ``reference_yaw`` [rad], wrapped to (-pi/2, pi/2]. A major
            axis has no head or tail, so yaw is only known modulo pi; for a shape with 2-fold
            symmetry (rectangle, ellipse, bar) this is the exact error. For a square (no major
            axis; its 4-fold moment instead) it is known modulo pi/2 and wrapped to
            (-pi/4, pi/4]. 0 when ``yaw_defined`` is False (discs, other isotropic blobs).
        area_px: the blob's pixel count.
        centroid_px: ``(u, v)`` of the blob's centroid [pixels].
        yaw_defined: the blob is elongated enough (:data:`MIN_YAW_ANISOTROPY`) or square
            (:data:`MIN_SQUARE_ANISOTROPY`) for ``dyaw``.
        yaw_period: what the yaw is known modulo [rad]: pi (a major axis), pi/2 (a square).
    """

    valid: bool
    du: float = 0.0
    dv: float = 0.0
    dyaw: float = 0.0
    area_px: float = 0.0
    centroid_px: tuple[float, float] = (math.nan, math.nan)
    yaw_defined: bool = False
    yaw_period: float = math.pi
    #: The blob's pixels: ``(x, y, mask)``, its bounding box's corner and a 0/1 mask over it.
    blob: tuple | None = field(default=None, repr=False, compare=False)

    @classmethod
    def none(cls) -> "Features":
        """The explicit "no feature" result."""
        return cls(valid=False)

    def as_vector(self) -> np.ndarray:
        """``[valid, du, dv, dyaw, yaw_valid]``, the layout of the ``camera_features`` port
        (``yaw_valid``: 1 where ``dyaw`` was measured, :attr:`yaw_defined`)."""
        if not self.valid:
            return np.zeros(CAMERA_FEATURES_SIZE)
        return np.array([1.0, self.du, self.dv, self.dyaw, 1.0 if self.yaw_defined else 0.0])


def wrap_half_pi(angle: float) -> float:
    """Wrap an axis angle to (-pi/2, pi/2]."""
    return wrap_period(angle, math.pi)


def wrap_period(angle: float, period: float) -> float:
    """Wrap an angle known modulo ``period`` to (-period/2, period/2]."""
    a = math.fmod(angle, period)  # (-period, period)
    if a > period / 2:
        a -= period
    elif a <= -period / 2:
        a += period
    return a


def _square_yaw(roi: np.ndarray, u0: float, v0: float) -> float | None:
    """The yaw [rad] of a near-isotropic blob by its 4-fold moment, modulo pi/2, if it has one
    (:data:`MIN_SQUARE_ANISOTROPY`); else None. ``roi``: the blob's 0/1 mask, ``(u0, v0)`` its
    centroid in the mask's pixels.

    M4 = Σ (du + i dv)⁴ over the blob's pixels is negative real for a square along the pixel
    axes and turns by e^{4iφ} when the square turns by φ, so φ = (arg M4 − π) / 4. Written by
    hand: OpenCV's ``minAreaRect`` follows the outline's pixel corners and read a 16 px square
    turned 10° as 11.3° and one turned 30° as 0° (no yaw); the moment uses every pixel."""
    vs, us = np.nonzero(roi)
    z = (us - u0) + 1j * (vs - v0)
    z2 = z * z
    m4 = np.sum(z2 * z2)
    r4 = float(np.sum((z2 * np.conj(z2)).real))
    if r4 <= 0.0 or abs(m4) < MIN_SQUARE_ANISOTROPY * r4:
        return None
    return wrap_period((math.atan2(m4.imag, m4.real) - math.pi) / 4.0, math.pi / 2)


#: A colour blob's mask is closed (dilated, then eroded) with this kernel: an edge inside one
#: part (a step of its own colour) renders as a 1-2 px line outside the colour's tolerance and
#: split the blob in some frames only (docs/design_notes.md, session 16).
CLOSE_KERNEL = np.ones((3, 3), np.uint8)


def feature_mask(rgba: np.ndarray, spec: FeatureSpec) -> np.ndarray:
    """The uint8 (0/255) mask of pixels that match ``spec``; ``rgba`` is H×W×4 (or ×3) uint8.
    A colour blob's mask is closed by :data:`CLOSE_KERNEL`."""
    channels = rgba.shape[2]
    if spec.kind == "dark_blob":
        code = cv2.COLOR_RGBA2GRAY if channels == 4 else cv2.COLOR_RGB2GRAY
        gray = cv2.cvtColor(rgba, code)
        return cv2.threshold(gray, float(spec.tolerance), 255, cv2.THRESH_BINARY_INV)[1]
    c = np.asarray(spec.color_rgb, dtype=float)
    tol = float(spec.tolerance)
    lo = tuple(np.clip(c - tol, 0.0, 255.0))
    hi = tuple(np.clip(c + tol, 0.0, 255.0))
    if channels == 4:  # alpha is ignored
        lo, hi = lo + (0.0,), hi + (255.0,)
    return cv2.morphologyEx(cv2.inRange(rgba, lo, hi), cv2.MORPH_CLOSE, CLOSE_KERNEL)


def _coverage_area(rgba: np.ndarray, labels: np.ndarray, label: int, box) -> float | None:
    """A dark blob's area [px] with its edge pixels counted by how much of them it covers.

    The renderer blends the edge pixels (a black bar on white renders its edges at luma 66–80
    and 174–189), so the thresholded pixel count misses about a quarter of a pixel per edge: on
    the 7 px wide guide mark seen from 130 mm it read the size (the square root of the area)
    3.3 % small, and the mark's shifted view (``reference_shift_px``, 63 mm) placed the part
    2.1 mm short. Each pixel of the blob and of the ring one pixel around it counts
    (L_bg − L) / (L_bg − L_fg), clipped to [0, 1], with L_fg the blob's median luma and L_bg
    that of the ring two to three pixels out. None where the two do not differ (no edge to
    weigh)."""
    height, width = labels.shape
    x, y, w, h = box
    x0, y0 = max(x - 4, 0), max(y - 4, 0)
    x1, y1 = min(x + w + 4, width), min(y + h + 4, height)
    code = cv2.COLOR_RGBA2GRAY if rgba.shape[2] == 4 else cv2.COLOR_RGB2GRAY
    gray = cv2.cvtColor(np.ascontiguousarray(rgba[y0:y1, x0:x1]), code).astype(float)
    blob = (labels[y0:y1, x0:x1] == label).view(np.uint8)
    kernel = np.ones((3, 3), np.uint8)
    near = cv2.dilate(blob, kernel)
    outer = cv2.dilate(blob, kernel, iterations=3) & ~cv2.dilate(blob, kernel, iterations=2) & 1
    if not outer.any():
        return None
    fg = float(np.median(gray[blob > 0]))
    bg = float(np.median(gray[outer > 0]))
    if bg - fg < 1.0:
        return None
    cover = np.clip((bg - gray[near > 0]) / (bg - fg), 0.0, 1.0)
    return float(np.sum(cover))


def extract_features(rgba: np.ndarray, spec: FeatureSpec) -> Features:
    """Find the feature of ``spec`` in an H×W×4 (RGBA) or H×W×3 (RGB) uint8 image: Δcam of eq. (5).

    ``spec`` is assumed valid (:func:`validate_feature_spec`). Cost: one colour conversion or
    ``inRange``, one ``connectedComponentsWithStats`` (its cost does not grow with the number of
    noise specks, unlike a Python loop over contours), and pixel moments over the chosen blob's
    bounding box only — see ``python -m drake_kitting.bench.vision``.
    """
    if rgba.ndim != 3 or rgba.shape[2] not in (3, 4) or rgba.dtype != np.uint8:
        raise ValueError(f"expected an H×W×4 or H×W×3 uint8 image; got {rgba.dtype} {rgba.shape}")
    height, width = rgba.shape[:2]
    if height < 3 or width < 3:
        return Features.none()
    mask = feature_mask(rgba, spec)
    min_area = float(spec.min_area_px)
    max_area = float(spec.max_area_px)

    # 8-connected components with their bounding boxes and pixel counts, filtered in numpy.
    # 16-bit labels are markedly faster; an H×W image has at most ceil(H/2)·ceil(W/2) components.
    ltype = cv2.CV_16U if ((height + 1) // 2) * ((width + 1) // 2) < 65535 else cv2.CV_32S
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8, ltype=ltype)
    if count <= 1:  # label 0 is the background
        return Features.none()
    xs, ys, ws, hs, areas = (stats[1:, j] for j in range(5))
    candidates = (
        (xs > 0)  # not cut by the border: its visible part would bias the centroid
        & (ys > 0)
        & (xs + ws < width)
        & (ys + hs < height)
        & (areas >= min_area)
        & (areas <= max_area)
    )
    if not candidates.any():
        return Features.none()
    # The largest candidate, or with max_yaw_error the largest whose major axis is in range.
    order = np.flatnonzero(candidates)
    order = order[np.argsort(-areas[order], kind="stable")]
    limit = float(spec.max_yaw_error)
    for index in order:
        label = index + 1
        x, y, w, h = int(xs[index]), int(ys[index]), int(ws[index]), int(hs[index])
        # Pixel moments of the component only, over its bounding box.
        roi = (labels[y : y + h, x : x + w] == label).view(np.uint8)
        m = cv2.moments(roi, binaryImage=True)
        area = m["m00"]
        mu20, mu02, mu11 = m["mu20"], m["mu02"], m["mu11"]
        spread = mu20 + mu02
        anisotropy = math.hypot(mu20 - mu02, 2.0 * mu11) / spread if spread > 0.0 else 0.0
        if limit <= 0.0:
            break
        if anisotropy >= MIN_YAW_ANISOTROPY:
            axis = 0.5 * math.atan2(2.0 * mu11, mu20 - mu02)
            if abs(wrap_period(axis - float(spec.reference_yaw), math.pi)) <= limit:
                break
    else:
        return Features.none()
    u = x + m["m10"] / area
    v = y + m["m01"] / area
    period = math.pi
    if anisotropy >= MIN_YAW_ANISOTROPY:
        yaw = 0.5 * math.atan2(2.0 * mu11, mu20 - mu02)
    elif anisotropy > MAX_SQUARE_ELONGATION:
        yaw = None
    else:
        yaw = _square_yaw(roi, m["m10"] / area, m["m01"] / area)
        period = math.pi / 2
    yaw_defined = yaw is not None
    dyaw = wrap_period(yaw - float(spec.reference_yaw), period) if yaw_defined else 0.0
    if len(spec.reference_px) == 2:
        u_ref, v_ref = float(spec.reference_px[0]), float(spec.reference_px[1])
    else:
        u_ref, v_ref = (width - 1) / 2.0, (height - 1) / 2.0
    if len(spec.reference_shift_px) == 2:
        size_area = area
        if spec.kind == "dark_blob":
            size_area = _coverage_area(rgba, labels, label, (x, y, w, h)) or area
        scale = math.sqrt(size_area) / float(spec.reference_size_px)
        u_ref += scale * float(spec.reference_shift_px[0])
        v_ref += scale * float(spec.reference_shift_px[1])
    return Features(
        valid=True,
        du=u - u_ref,
        dv=v - v_ref,
        dyaw=dyaw,
        area_px=float(area),
        centroid_px=(u, v),
        yaw_defined=yaw_defined,
        yaw_period=period,
        blob=(x, y, roi),
    )


def fit_plane(
    depth: np.ndarray, features: Features, gate_m: float, focal_px: float, centre_px
) -> np.ndarray:
    """The plane the feature lies on, from a depth image: ``[valid, n_x, n_y, n_z, d]``
    (:data:`CAMERA_PLANE_SIZE`; all 0 when there is none).

    ``depth``: H×W (or H×W×1) float depths along the optical axis [m] (Drake's
    ``ImageDepth32F``; non-finite or ≤ 0 where nothing was seen). The pixels within ``gate_m``
    of the feature blob's median depth are back-projected with the pinhole ``focal_px`` and
    ``centre_px`` (u, v): a point is D (x_n, y_n, 1), x_n = (u - c_u) / f, so on a plane n·p = d,
    1/D = (n_x x_n + n_y y_n + n_z) / d — linear in (x_n, y_n), fitted by least squares, with
    the passes of :data:`PLANE_TRIM_M`. A focal length off by a factor scales x_n and y_n and so
    the plane's tilt, not its distance along the optical axis. Our addition: the paper's Δcam
    has no depth (see ``controller/abstraction.py``, ``height_from_camera``).
    """
    out = np.zeros(CAMERA_PLANE_SIZE)
    if not features.valid or features.blob is None:
        return out
    D = np.asarray(depth, dtype=float)
    if D.ndim == 3:
        D = D[:, :, 0]
    x0, y0, roi = features.blob
    h, w = roi.shape
    on_blob = D[y0 : y0 + h, x0 : x0 + w][roi.astype(bool)]
    on_blob = on_blob[np.isfinite(on_blob) & (on_blob > 0.0)]
    if on_blob.size == 0:
        return out
    D_mark = float(np.median(on_blob))
    sample = D[::PLANE_STEP, ::PLANE_STEP]
    v, u = np.mgrid[0 : D.shape[0] : PLANE_STEP, 0 : D.shape[1] : PLANE_STEP]
    keep = np.isfinite(sample) & (sample > 0.0) & (np.abs(sample - D_mark) <= gate_m)
    d_px = sample[keep]
    A = np.column_stack([(u[keep] - centre_px[0]) / focal_px, (v[keep] - centre_px[1]) / focal_px])
    A = np.column_stack([A, np.ones(len(d_px))])
    inverse = 1.0 / d_px if d_px.size else d_px
    coef = None
    for trim in (None, *PLANE_TRIM_M):
        if trim is not None:
            near = np.abs(d_px - 1.0 / (A @ coef)) <= trim
            A, d_px, inverse = A[near], d_px[near], inverse[near]
        if d_px.size < PLANE_MIN_PIXELS:
            return out
        coef = np.linalg.lstsq(A, inverse, rcond=None)[0]
        if not coef[2] > 0.0:
            return out
    norm = float(np.linalg.norm(coef))
    out[0] = 1.0
    out[1:4] = coef / norm
    out[4] = 1.0 / norm
    return out


def pixels_per_meter(camera_info, depth_m: float) -> np.ndarray:
    """``[focal_x, focal_y] / depth_m``: image pixels per metre of motion in a plane at that depth.

    ``camera_info`` is a ``pydrake.systems.sensors.CameraInfo`` (anything with ``focal_x()`` and
    ``focal_y()`` in pixels). The controller's K_cam (eq. 5) uses the inverse, metres per pixel.
    """
    depth = float(depth_m)
    if not (math.isfinite(depth) and depth > 0.0):
        raise ValueError(f"depth_m must be finite and > 0; got {depth_m}")
    return np.array([camera_info.focal_x(), camera_info.focal_y()], dtype=float) / depth


class CameraFeatureExtractor(LeafSystem):
    """Sampled camera feature extraction: the camera error Δcam of eq. (5), Abe et al.

    Input ports:
        color_image: ``ImageRgba8U`` (e.g. ``RgbdSensor.color_image_output_port()``).
        enable: size 1; ``> 0.5`` means a vision phase (i_VFB = 1), and its rounded value k
            selects which feature to look for: ``specs[k - 1]`` (1: the first, e.g. the guide
            mark; 2: the second, e.g. the part's own feature at the pick).
        depth_image: ``ImageDepth32F`` (e.g. ``RgbdSensor.depth_image_32F_output_port()``),
            optional: read only for a feature with ``plane_gate_m`` > 0, at the instant its
            colour frame was taken (the shutter's, at the same rate and phase).
    Output ports:
        camera_features: ``[valid, du, dv, dyaw, yaw_valid]`` (pixels, pixels, rad, 0/1; see
            :meth:`Features.as_vector`).
        camera_plane: ``[valid, n_x, n_y, n_z, d]``, the plane under the feature in the camera
            frame (:func:`fit_plane`), for a feature with ``plane_gate_m`` > 0 and a connected
            ``depth_image``; else zeros. ``focal_px`` and ``centre_px`` are the pinhole's
            (the nominal camera's, as the phases' K_cam).

    A periodic discrete update at ``rate_hz`` stores the latest of these; the
    first update after ``enable`` turns on or changes feature only arms it (a frame held by a
    camera shutter from before the switch must not be read as the new feature's). The
    image port is evaluated only in that update and only while ``enable`` is on, so the upstream
    ``RgbdSensor`` renders only in vision phases. While ``enable`` is off the update stores zeros
    and the output reads ``valid = 0`` at once (it depends on ``enable`` directly, never on the
    image); after ``enable`` turns on it reads ``valid = 0`` until the first update has seen a
    frame, so no stale features from an earlier vision phase are ever reported.
    """

    def __init__(
        self,
        spec,
        rate_hz: float = 60.0,
        offset_sec: float = 0.0,
        focal_px: float = 0.0,
        centre_px=(0.0, 0.0),
    ):
        super().__init__()
        specs = [spec] if isinstance(spec, FeatureSpec) else list(spec)
        if not specs:
            raise InputError("<CameraFeatureExtractor>", "spec", "needs at least one feature")
        for i, one in enumerate(specs):
            validate_feature_spec(one, "<CameraFeatureExtractor>", f"spec[{i}]")
        if not (_finite(rate_hz) and rate_hz > 0.0):
            raise InputError("<CameraFeatureExtractor>", "rate_hz", f"must be > 0; got {rate_hz}")
        self._specs = copy.deepcopy(specs)
        self._spec = self._specs[0]
        self.rate_hz = float(rate_hz)
        self._image_port = self.DeclareAbstractInputPort(
            "color_image", AbstractValue.Make(ImageRgba8U())
        )
        self._enable_port = self.DeclareVectorInputPort("enable", 1)
        self._depth_port = self.DeclareAbstractInputPort(
            "depth_image", AbstractValue.Make(ImageDepth32F())
        )
        self._focal_px = float(focal_px)
        self._centre_px = (float(centre_px[0]), float(centre_px[1]))
        self._state_index = self.DeclareDiscreteState(CAMERA_FEATURES_SIZE)
        self._plane_index = self.DeclareDiscreteState(CAMERA_PLANE_SIZE)
        #: The selector the stored features were found with (none are reported under another).
        self._selector_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / self.rate_hz, offset_sec, self._update)
        self.DeclareVectorOutputPort(
            "camera_features",
            CAMERA_FEATURES_SIZE,
            lambda context, output: self._calc_held(context, output, self._state_index),
            prerequisites_of_calc={
                self.discrete_state_ticket(self._state_index),
                self.discrete_state_ticket(self._selector_index),
                self.input_port_ticket(self._enable_port.get_index()),
            },
        )
        self.DeclareVectorOutputPort(
            "camera_plane",
            CAMERA_PLANE_SIZE,
            lambda context, output: self._calc_held(context, output, self._plane_index),
            prerequisites_of_calc={
                self.discrete_state_ticket(self._plane_index),
                self.discrete_state_ticket(self._selector_index),
                self.input_port_ticket(self._enable_port.get_index()),
            },
        )

    @property
    def spec(self) -> FeatureSpec:
        """The first feature (selected by ``enable`` = 1)."""
        return self._spec

    @property
    def specs(self) -> list[FeatureSpec]:
        return self._specs

    def _selector(self, context) -> int:
        """0 when off, else the 1-based index of the feature asked for."""
        selector = float(self._enable_port.Eval(context)[0])
        if selector <= 0.5:
            return 0
        return min(max(int(round(selector)), 1), len(self._specs))

    def _update(self, context, discrete_state):
        k = self._selector(context)
        stored = context.get_discrete_state(self._selector_index).value()[0]
        if k and stored not in (k, -k):
            # The first update after switching on (or to another feature) may see a frame held
            # from before (a shutter samples at the same instants): skip it (selector -k).
            discrete_state.set_value(int(self._state_index), np.zeros(CAMERA_FEATURES_SIZE))
            discrete_state.set_value(int(self._plane_index), np.zeros(CAMERA_PLANE_SIZE))
            discrete_state.set_value(int(self._selector_index), np.array([-float(k)]))
            return EventStatus.Succeeded()
        plane = np.zeros(CAMERA_PLANE_SIZE)
        if k:
            image = self._image_port.Eval(context)
            spec = self._specs[k - 1]
            found = extract_features(image.data, spec)
            value = found.as_vector()
            gate = float(spec.plane_gate_m)
            if found.valid and gate > 0.0 and self._focal_px > 0.0:
                if self._depth_port.HasValue(context):
                    depth = self._depth_port.Eval(context).data
                    plane = fit_plane(depth, found, gate, self._focal_px, self._centre_px)
        else:
            value = np.zeros(CAMERA_FEATURES_SIZE)
        discrete_state.set_value(int(self._state_index), value)
        discrete_state.set_value(int(self._plane_index), plane)
        discrete_state.set_value(int(self._selector_index), np.array([float(k)]))
        return EventStatus.Succeeded()

    def _calc_held(self, context, output, index):
        """The stored vector ``index`` (features or plane) while the feature it was found for is
        still the one asked for; zeros otherwise."""
        k = self._selector(context)
        if k and context.get_discrete_state(self._selector_index).value()[0] == k:
            output.SetFromVector(context.get_discrete_state(index).value())
        else:
            output.SetFromVector(np.zeros(output.size()))
