"""Control phases and tasks as data (Abe et al. §2.3.1, §2.3.4): typed YAML, checked before use.

A **phase library** (``phases/library.yaml``) names every control phase once; a **task**
(``phases/tasks/*.yaml``) is an ordered list of phase names from it. Nothing else about a motion
lives in code: the controller's five blocks are the same for every phase and every part.

Library file::

    defaults:            # optional: merged under every phase (a phase's own keys win)
      eps_arm: 0.003
    phases:
      descend_to_part:   # a phase: the fields of :class:`Phase`
        reference: pick
        r_d: [0, 0, -0.05, 0, 0, 0]
        ...

Task file::

    library: ../library.yaml   # optional, relative to the task file (default phases/library.yaml)
    phases: [approach_pick, descend_to_part, suck, lift, ...]

Conventions of every 6-vector and 6x6 gain here (and in the whole abstract data layer):
``[linear; angular]`` = ``[x, y, z, rx, ry, rz]`` in the world frame, in m, m/s, rad, rad/s —
the ordering of the paper's eq. (6), whose pad normals are 6-vectors with entries 4-6 zero.
A 6x6 gain (K_fh, K_xa, K_cam) may be written as a scalar (times the identity), a list of 6 (the
diagonal) or a full 6x6 matrix (list of 6 rows). Per-joint gains (k_fd, k_ff) may be a scalar or
6 entries in the ``finger_position`` order (per finger: spread, flex).

Errors are :class:`~drake_kitting.errors.InputError` with the field path including the phase,
e.g. ``phases/library.yaml: phases.descend_to_part.eps_arm: must be > 0, got 0.0``.
"""

# No ``from __future__ import annotations`` here: Drake's yaml_load_typed needs real types.
import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from drake_kitting.config.loading import from_data, num, read_yaml, vec
from drake_kitting.errors import InputError
from drake_kitting.paths import PHASES_DIR
from drake_kitting.robot import hand_geometry as hg

DEFAULT_LIBRARY = PHASES_DIR / "library.yaml"

REFERENCES = (
    "none",
    "pick",
    "place",
    "current",
    "mark",
    "place_by_mark",
    "pick_view",
    "pick_by_view",
)
#: The features a vision phase can look for (the camera feature extractor's specs, in order).
CAMERA_FEATURES = ("mark", "part")
OFFSET_FRAMES = ("reference", "part", "world")
R_D_FRAMES = ("world", "target", "pick", "place")
FINISH_RULES = ("both", "arm", "hand", "either")
#: A held phase's speed ramp must reach this multiple of its ε_arm before the phase may end
#: (``Task.with_hold_acceleration``): the measured |v_arm| lags the ramp.
RAMP_REST_MARGIN = 2.0
TOOL_POINTS = ("palm", "camera", "pinch_centre", *hg.cup_names())

#: Fields holding a 6x6 gain (scalar / diagonal / full matrix accepted).
GAIN6_FIELDS = ("K_fh", "K_xa", "K_cam")
#: Fields holding one value per finger joint (scalar or 6 accepted).
JOINT_FIELDS = ("k_fd", "k_ff")
#: Fields holding one value per finger (scalar or 3 accepted).
FINGER_FIELDS = ("f_fng_ref",)


def _zeros66() -> list[list[float]]:
    return [[0.0] * 6 for _ in range(6)]


def gain6(**constraints):
    """A 6x6 gain field (default zero); the YAML may give a scalar, 6 entries or 6x6."""
    return field(default_factory=_zeros66, metadata={"shape": ((6, 6),), **constraints})


def flag(default: int = 0):
    """A paper flag (is_hv, i_VFB): 0 or 1."""
    return field(default=default, metadata={"choices": (0, 1)})


@dataclass
class Phase:
    """One control phase's parameters: the paper's §2.3.4 set, plus what a real phase needs.

    Paper parameters (subscript Φ in eqs. 1, 4, 5):

    * ``r_d``: the arm's target velocity of eq. (1) [m/s, rad/s], world frame.
    * ``q_d``: finger joint targets of eq. (4) [rad], per finger (spread, flex). Omitted (or
      null): the finger command in force at phase entry, so the fingers carry on as they are
      (holding a grip without a jump: it contains the previous phase's integral corrections).
    * ``eps_arm``, ``eps_hnd``: goal tolerances on |v_arm| [m/s] and |q̇_act| [rad/s] (§2.3.3).
    * ``K_fh``, ``K_xa``: unit-conversion gains of eq. (1) (f_hnd → velocity, Δx → velocity).
    * ``is_hv``: 1 = the arm follows the fingertips' motion (last term of eq. 1).
    * ``k_fd`` (k_fΔ), ``k_ff``: per-joint gains of eq. (4)'s two integrals.
    * ``i_VFB``: 1 = visual feedback: Δx comes from the camera (eq. 5).

    Our additions (gaps the paper leaves open):

    * ``reference`` / ``offset``: the pose ΔX of eq. (5) aims at: ``pick`` (the given pick pose of
      the part composed with its grasp frame G, ``config.part.grasp_pose_in_part``), ``place``
      (the given place pose composed with G: the held part's grasp frame goes where it would
      be with the part seated), ``current`` (the tool frame measured at phase entry) or ``none``
      (ΔX = 0). Every reference frame R follows the palm frame's convention (+z along the
      approach, i.e. down for a hand pointing down). ``offset`` = [x, y, z (m), roll, pitch,
      yaw (deg)] of the target tool frame in R: ``z: -0.05`` is 5 cm back along the approach
      (above the target). The tool frame T has the palm's axes, at the tool point.
      ``offset_frame: part`` applies the offset in the given part pose's frame instead (before
      the grasp frame: T* = X_W,part · offset · X_part,G), so that e.g. "12 mm off the guide's
      walls" means the same for every part whatever its grasp yaw (pick / place only).
      ``offset_frame: world`` applies the offset's translation along the world axes
      (T* = Trans_W(offset) · X_ref · Rot(offset)): "15 mm straight above" stays straight above
      however the given pose is tilted (a 1.5° tilt error would move a 15 mm stand-off 0.4 mm
      sideways, and the vertical descent would keep it).
    * ``r_d_frame``: the axes r_d is given in: ``world`` (default), ``target`` (the target tool
      frame T*; needs a reference), ``pick`` or ``place`` (the given part pose's axes: e.g.
      "towards the guide's corner", -x and -y of the seat, whatever the fixture's yaw).
      The rotation is read at phase entry.
    * ``f_hnd_tare``: report f_hnd relative to its value at phase entry (a held part's weight
      and the pads' set then read zero: "zero without contact" holds again).
    * ``f_hnd_tilt``: f_hnd includes the cups' tilt term (``ControllerConfig.k_tilt``); false:
      eq. (6) exactly, the pads' push-in only. The tilt term assumes a load centred on the lip;
      a pinched board's edge is not, and a cup held tilted turns on to its limit when the seat
      pushes the board up, so that the term reads a touch-down as a push down.
    * ``f_hnd_tare_carry``: with ``f_hnd_tare``, the tare is the one the phase before read at
      its entry, not this phase's: a push continued from that phase keeps its stop (the slide
      into the corner after the push to the side wall; our addition).
    * ``f_hnd_z_larger``: with ``f_hnd_tare`` and ``f_hnd_tilt``, f_hnd z is the larger of the two
      readings' upward pushes, with and without the tilt term, each relative to its own value at
      phase entry: a touch-down that one of them reads as a push down (a tilted cup turning on to
      its limit) still stops the arm on the other (our addition; the abstraction's docstring).
    * ``tool_point``: the hand point aligned with the target: a cup's lip centre (a cup name),
      ``pinch_centre`` (the mean of the fingers' large-cup lips — the pinching pads — weighted
      by ``pinch_weights``; the default [0.25, 0.25, 0.5] is the middle between the parallel
      pair 1-2 and finger 3) or ``palm`` (the palm face's centre).
    * ``reference: mark``: the target is the upper system's given pose of the place fixture's
      visual mark (``mark_pose``) composed with ``offset`` — e.g. the palm camera (``tool_point:
      camera``) some height above the mark, before visual feedback (i_VFB) centres it.
      ``reference: place_by_mark`` (our filling of the paper's "camera on the guide mark"): the
      given place pose corrected by what the camera found, C ∘ place, where C = X_W,camera now ∘
      (mark ∘ ``mark_offset``)⁻¹ — the camera's measured pose after alignment against where the
      given mark said it would be (``mark_offset`` = the alignment phase's offset).
    * ``reference: pick_view`` and ``pick_by_view`` (the paper's pick-side Δcam, "the hand's
      grasp point vs. the part's grasp point", §3.3 and §4: every Experiment-2 part was picked
      with the camera): ``pick_view`` aims at the given pick pose composed with the part's
      taught feature point X_part,F (``feature_point``, ``kitting/teach.py``) and ``offset``:
      e.g. the camera 0.1 m above it, before visual feedback centres the part's feature
      (``camera_feature: part``). ``pick_by_view`` is the given pick pose corrected by what the
      camera found, C ∘ pick, with C = X_W,camera now ∘ (pick ∘ X_part,F ∘ ``view_offset``)⁻¹
      (``view_offset`` = the view phase's offset); then as ``pick``.
      C (for ``pick_by_view`` and ``place_by_mark`` alike) is measured at the entry of the
      by-view phase that directly follows a vision phase, and reused by the by-view phases
      after it (a descent after the approach holds the same corrected target).
    * ``mark_grasp_yaw``: the mark's frame, for ``reference: mark`` and for ``place_by_mark``'s
      ``mark_offset``, turned about its vertical by the part's grasp yaw: the camera looks at the
      mark with the hand turned as it will be at the place, so that the hand need not turn
      between the mark and the seat.
    * ``level`` (our addition): the target tool pose is levelled, its approach axis turned onto
      the vertical, keeping its heading: the given pose's roll and pitch are dropped. For a
      by-mark place: the camera corrects position and yaw but cannot see a tilt, and the given
      tilt is as uncertain as the true one (a 1.5° error landed the 1 cm part's far end first
      and it pivoted 1.3 mm as it went flat).
    * ``level_given`` (with ``level``, a pick or place reference): the given pose itself is
      levelled about its origin before the grasp point is placed on it, so that the grasp point
      lies where it does in the part, straight up on the level frame; plain ``level`` turns the
      composed target upright, which leaves a grasp point h above the origin h sin θ aside (θ
      the given tilt: 0.56 mm for 21 mm at 1.5°, at the pick and again at the place). The small
      cup's and the 3-finger places keep plain ``level`` (measured: the 1 cm part's Experiment-2
      error 0.23 → 0.34 mm with it; docs/design_notes.md, session 25).
    * ``height_from_camera`` (our addition; ``reference: place_by_mark`` only): the target's
      height comes from the fixture's top as the palm camera's depth image saw it around the
      mark at the end of the mark's visual feedback (``station/vision.py``, ``fit_plane``), not
      from the given pose: the seat is put at the given pose's height above the given mark's
      plane, on the plane measured. The paper's Δcam has no depth; a part held by two facing
      pads cannot feel the floor (eq. 6 sees no vertical load), so the given height's error
      (±3 mm in the Monte Carlo) was the place's. Without a measured plane the given height
      stands.
    * ``camera_feature``: what a vision phase (i_VFB = 1) looks for: ``mark`` (the guide mark)
      or ``part`` (the part's own visual feature, from its part file).
    * ``f_fng_ref``: per-finger set-point of eq. (4)'s force integral [m of pad push-in]; the
      integrand is f_fng_i − f_fng_ref_i (the paper's form is f_fng_ref = 0).
    * ``grip_sides`` (our addition): the fingers on each side of the part, numbered 1-3 (e.g.
      ``[[1, 2], [3]]``: 1 and 2 side by side oppose 3). Eq. (4)'s force integrand then
      regulates the grip's squeeze and, within a side, the fingers' shares, but not the balance
      between sides, which the part sets: per finger, set-points the part cannot balance (the
      pads' readings off scale: F1 + F2 ≠ F3 at their references) make the fingers drift
      together, carrying the part, until a joint limit (``hand_command_generator``). Empty
      (the default): per finger, as eq. (4).
    * ``K_cam``: eq. (5)'s pixel → metre (and rad → rad) conversion, world axes. Per phase because
      metres per pixel depend on the camera's distance to the feature.
    * ``K_cam_from_view`` (our addition): K_cam's x and y entries (metres per pixel) are derived
      when the trial is resolved (:meth:`Task.with_view_pixel_scale`), d / f: d the camera's
      stand-off |offset z| in the task's nearest earlier phase that placed the camera over the
      feature (``tool_point: camera`` and a reference other than ``current`` or ``none``: the
      view or mark approach), f the nominal camera's focal length [px]
      (``CameraConfig.nominal_focal_px``). Only with ``i_VFB: 1``, K_cam's x and y rows and
      columns left 0 (its other entries, e.g. the yaw's 1.0, stay as written).
    * ``suction``: cups whose valve is open in this phase (``hand_geometry.cup_names()``).
    * ``require_vacuum``: cups that must read sealed before the phase may finish.
    * ``hold_vacuum``: cups that must stay sealed (after ``min_duration``): else failure.
    * ``v_max``, ``w_max``: limits on the tool point's linear [m/s] and angular [rad/s] speed.
    * ``d_max``: the linear speed limit falls towards the target at this deceleration,
      v_lim ≤ √(2 d_max |Δx_lin|) [m/s²] (0: none): the end of a fast transfer brakes no harder
      than this (a pinched heavy part slips under a harder stop); near the target K_xa Δx is
      the smaller and rules.
    * ``a_max``: the linear speed limit ramps up from 0 at this rate after phase entry [m/s²]
      (0: no ramp) — a gentle start for a part that hangs off a small suction spot.
    * ``qdot_max``: limit on each finger joint's commanded rate [rad/s].
    * ``min_duration``: the phase cannot finish earlier [s] (guard: at entry nothing moves yet).
    * ``settle_time``: arm/hand must stay within tolerance this long to count as at rest [s].
    * ``timeout``: the phase fails if not finished by then [s].
    * ``finish``: ``both`` (arm and hand synchronised, the paper's rule), ``arm`` or ``hand``
      (only that one must be at rest: independent finishing) or ``either``.
    """

    description: str = ""
    # The paper's parameters.
    r_d: list[float] = vec(6)
    q_d: list[float] | None = field(default=None, metadata={"shape": (6,)})
    eps_arm: float = num(0.003, positive=True)
    eps_hnd: float = num(0.02, positive=True)
    K_fh: list[list[float]] = gain6()
    K_xa: list[list[float]] = gain6()
    is_hv: int = flag(0)
    k_fd: list[float] = vec(6)
    k_ff: list[float] = vec(6)
    i_VFB: int = flag(0)
    # What a real phase needs.
    reference: str = field(default="none", metadata={"choices": REFERENCES})
    r_d_frame: str = field(default="world", metadata={"choices": R_D_FRAMES})
    f_hnd_tare: bool = False
    f_hnd_tare_carry: bool = False
    f_hnd_tilt: bool = True
    f_hnd_z_larger: bool = False
    offset: list[float] = vec(6)
    offset_frame: str = field(default="reference", metadata={"choices": OFFSET_FRAMES})
    mark_offset: list[float] = vec(6)
    view_offset: list[float] = vec(6)
    mark_grasp_yaw: bool = False
    level: bool = False
    level_given: bool = False
    height_from_camera: bool = False
    camera_feature: str = field(default="mark", metadata={"choices": CAMERA_FEATURES})
    tool_point: str = field(default="palm", metadata={"choices": TOOL_POINTS})
    pinch_weights: list[float] = vec(3, [0.25, 0.25, 0.5], nonnegative=True)
    f_fng_ref: list[float] = vec(3)
    grip_sides: list[list[int]] = field(default_factory=list)
    K_cam: list[list[float]] = gain6()
    K_cam_from_view: bool = False
    suction: list[str] = field(default_factory=list)
    require_vacuum: list[str] = field(default_factory=list)
    hold_vacuum: list[str] = field(default_factory=list)
    v_max: float = num(0.5, positive=True)
    w_max: float = num(2.0, positive=True)
    a_max: float = num(0.0, nonnegative=True)
    d_max: float = num(0.0, nonnegative=True)
    qdot_max: float = num(3.0, positive=True)
    min_duration: float = num(0.02, nonnegative=True)
    settle_time: float = num(0.0, nonnegative=True)
    timeout: float = num(3.0, positive=True)
    finish: str = field(default="both", metadata={"choices": FINISH_RULES})


@dataclass
class TaskFile:
    """A task file: the phase library it draws from and its ordered phase names."""

    library: str = ""
    phases: list[str] = field(default_factory=list)


@dataclass
class Task:
    """A loaded task: its name, its file, and its phases in order (name, parameters)."""

    name: str
    phases: list[tuple[str, Phase]]
    file: str = "<task>"

    @property
    def phase_names(self) -> list[str]:
        return [n for n, _ in self.phases]

    def with_view_pixel_scale(self, focal_px: float) -> "Task":
        """This task with its ``K_cam_from_view`` phases' K_cam x and y entries set to d / f:
        metres per pixel of a feature at the camera's stand-off d (|offset z| of the nearest
        earlier phase placing the camera, :func:`view_phase_index`) seen with focal length
        ``focal_px`` = f (the nominal camera's [px]: the controller's belief, which a true
        camera's calibration error does not change). The phases' flag is then cleared: they
        hold their K_cam as if given (and pass the phase checks again, e.g. an overlay's)."""
        if not any(p.K_cam_from_view for _, p in self.phases):
            return self
        phases = []
        for k, (n, p) in enumerate(self.phases):
            if p.K_cam_from_view:
                view = view_phase_index(self, k)
                if view is None:
                    raise InputError(self.file, f"phases[{k}]", _NO_VIEW.format(n))
                scale = abs(self.phases[view][1].offset[2]) / focal_px
                K_cam = [list(row) for row in p.K_cam]
                K_cam[0][0] = K_cam[1][1] = scale
                p = dataclasses.replace(p, K_cam=K_cam, K_cam_from_view=False)
            phases.append((n, p))
        return Task(name=self.name, phases=phases, file=self.file)

    def with_grip_scale(self, scale: float) -> "Task":
        """This task with its holding phases' ``f_fng_ref`` times ``scale`` (the part's grip_scale).

        Our addition: the squeeze a pinch needs grows with the part's weight, while the phases
        (one library for every part) stay the same; the part file says how much harder to
        squeeze (``config.part``). Eq. (4) is unchanged: only its set-point moves. Scaled are the
        phases that hold a grip (``f_fng_ref`` set and no ``q_d`` of their own: they go on from
        the previous phase's finger command, e.g. lift and transfer), not a closing phase (its own
        ``q_d``): measured on the brass block, closing at twice the set-point overshoots the pads'
        8 mm push-in range and turns the block away from finger 3; closed at the library's
        set-point, then squeezed harder in the lift, it holds.
        """
        if scale == 1.0:
            return self
        phases = [
            (n, dataclasses.replace(p, f_fng_ref=[scale * f for f in p.f_fng_ref]))
            if p.q_d is None and any(p.f_fng_ref)
            else (n, p)
            for n, p in self.phases
        ]
        return Task(name=self.name, phases=phases, file=self.file)

    def with_pinch_axis_along_y(self) -> "Task":
        """This task with its ``r_d_frame: place`` phases turned for a part pinched across the
        seat's y: the x and y components of their ``r_d``, ``K_xa`` and ``K_fh`` swapped.

        Our addition: the library's place-by-contact phases of a pinch are written for a pinch
        across the seat's x (the wall across the pinch axis is read by the pads' push-in, so it
        is pushed first); ``controller/handling.py`` decides from the part's grasp yaw. The
        gains act in world axes, which are the seat's up to its given pose's yaw (a fixture
        turned by 90° would need them turned too)."""

        order = [1, 0, 2, 3, 4, 5]  # x <-> y

        def turned(p):
            return dataclasses.replace(
                p,
                r_d=[p.r_d[i] for i in order],
                # P K P for the permutation P: rows and columns swapped alike.
                K_xa=[[p.K_xa[i][j] for j in order] for i in order],
                K_fh=[[p.K_fh[i][j] for j in order] for i in order],
            )

        phases = [(n, turned(p) if p.r_d_frame == "place" else p) for n, p in self.phases]
        return Task(name=self.name, phases=phases, file=self.file)

    def with_diagonal_corner_push(self) -> "Task":
        """This task with the suction slides into the guide's corner (``hold_vacuum`` phases
        with ``r_d_frame: place``) pushing along the corner's diagonal: r_d's x and y at their
        mean magnitude, towards the corner (the signs of :meth:`corner_push_stops`; a slide to
        one wall then pushes into the corner too) (``controller/handling.py``: the corner-push
        rule)."""

        stops = self.corner_push_stops()
        if stops is None:
            return self
        signs = stops[1]  # towards the corner, also for a slide that pushes one wall

        def diagonal(p):
            m = 0.5 * (abs(p.r_d[0]) + abs(p.r_d[1]))
            r_d = [signs[0] * m, signs[1] * m, *p.r_d[2:]]
            return dataclasses.replace(p, r_d=r_d)

        phases = [(n, diagonal(p) if corner_slide(p) else p) for n, p in self.phases]
        return Task(name=self.name, phases=phases, file=self.file)

    def with_risen_slide_phases(
        self, rise: str, after: tuple[str, ...], library: dict[str, "Phase"]
    ) -> "Task":
        """The risen-slide rule's first step: ``library``'s phase ``rise`` inserted before the
        task's first suction slide into the guide's corner (:func:`corner_slide`), and its
        phases ``after`` (the set-down, the push that seats it) after the last. Run before a
        parameter overlay, so that the overlay's values for these phases reach them. The task
        as it is if it has no such slide."""
        slides = [k for k, (_, p) in enumerate(self.phases) if corner_slide(p)]
        if not slides:
            return self
        for name in (rise, *after):
            if name not in library:
                raise InputError(
                    self.file, "phases", f"unknown phase {name!r} (not in its library)"
                )
        phases = list(self.phases)
        end = slides[-1] + 1
        phases[end:end] = [(n, copy.deepcopy(library[n])) for n in after]
        phases.insert(slides[0], (rise, copy.deepcopy(library[rise])))
        return _check_task(Task(name=self.name, phases=phases, file=self.file))

    def with_slides_risen(self, rise: str) -> "Task":
        """The risen-slide rule's second step: the suction slides into the guide's corner
        (:func:`corner_slide`) that follow the phase ``rise`` up to the next phase that is not
        such a slide each hold the height they start at: z by position at ``rise``'s K_xa z
        (``reference: current``, no offset), no press and no z force gain; their x-y pushes and
        tare as they are. Run after a parameter overlay, on the values it gave. The task as it
        is if it has no phase ``rise``."""
        names = self.phase_names
        if rise not in names:
            return self
        start = names.index(rise) + 1
        end = start
        while end < len(names) and corner_slide(self.phases[end][1]):
            end += 1
        k_z = self.phases[start - 1][1].K_xa[2][2]

        def risen(p):
            K_xa = [list(row) for row in p.K_xa]
            K_fh = [list(row) for row in p.K_fh]
            K_xa[2] = [0.0] * 6
            K_xa[2][2] = k_z
            K_fh[2] = [0.0] * 6
            r_d = [*p.r_d[:2], 0.0, *p.r_d[3:]]
            return dataclasses.replace(
                p, reference="current", offset=[0.0] * 6, r_d=r_d, K_xa=K_xa, K_fh=K_fh
            )

        phases = [(n, risen(p) if start <= k < end else p) for k, (n, p) in enumerate(self.phases)]
        return _check_task(Task(name=self.name, phases=phases, file=self.file))

    def corner_push_stops(self) -> tuple[tuple[float, float], ...] | None:
        """((stop_x, stop_y), (sign_x, sign_y), (K_x, K_y)): per horizontal axis of the task's
        suction slides into the guide's corner (``hold_vacuum`` phases with ``r_d_frame:
        place`` and a horizontal r_d: :func:`corner_slide`), from the last that pushes on that
        axis (the push the part ends in): its stop reading |r_d_i| / K_fh_ii (0 for an axis
        without force gain or push), r_d_i's sign (towards which wall it pushes) and the force
        gain K_fh_ii; None if the task has no such slide."""
        slides = [p for _, p in self.phases if corner_slide(p)]
        if not slides:
            return None
        stop, sign, gain = [0.0, 0.0], [1.0, 1.0], [0.0, 0.0]
        for i in (0, 1):
            p = next((p for p in reversed(slides) if p.r_d[i]), slides[-1])
            gain[i] = p.K_fh[i][i]
            stop[i] = abs(p.r_d[i]) / gain[i] if gain[i] > 0.0 else 0.0
            sign[i] = math.copysign(1.0, p.r_d[i])
        return tuple(stop), tuple(sign), tuple(gain)

    def corner_push_axis(self) -> tuple[int, float] | None:
        """(i, sign): the firm push of the task's suction slide into the guide's corner
        (:meth:`corner_push_stops`): the axis i (0 x, 1 y) of the larger stop reading, and
        r_d_i's sign; None if the task has no such slide."""
        stops = self.corner_push_stops()
        if stops is None:
            return None
        (stop_x, stop_y), signs, _ = stops
        i = 0 if stop_x > stop_y else 1
        return i, signs[i]

    def with_corner_push_scales(self, scales: tuple[float, float]) -> "Task":
        """This task with the suction slides into the guide's corner (:func:`corner_slide`)
        stopping ``scales[i]`` times sooner on axis i (0 x, 1 y): that row of K_fh times the
        scale, in each slide that pushes on that axis. A firm axis (:meth:`corner_push_axis`)
        so scaled also meets its wall no faster than the other axis moves (its push's speed,
        :meth:`corner_push_stops`): its r_d at that magnitude, its K_fh row by the same ratio,
        the stop unchanged by it (``controller/handling.py``: the push rule)."""
        axis = self.corner_push_axis()
        if axis is None or all(s == 1.0 for s in scales):
            return self
        firm = axis[0]
        stop, _, gain = self.corner_push_stops()
        slow = stop[1 - firm] * gain[1 - firm]  # |r_d| of the other axis's push

        def firmer(p):
            r_d = list(p.r_d)
            K = [list(row) for row in p.K_fh]
            for i in (0, 1):
                if not p.r_d[i]:
                    continue
                ratio = 1.0
                if i == firm and scales[i] > 1.0 and 0.0 < slow < abs(p.r_d[i]):
                    ratio = slow / abs(p.r_d[i])
                    r_d[i] = math.copysign(slow, p.r_d[i])
                K[i] = [scales[i] * ratio * k for k in K[i]]
            return dataclasses.replace(p, r_d=r_d, K_fh=K)

        phases = [(n, firmer(p) if corner_slide(p) else p) for n, p in self.phases]
        return Task(name=self.name, phases=phases, file=self.file)

    def with_lift_brake_scale(self, scale: float) -> "Task":
        """This task with the lift brake of its pinch slides in the place's frame (phases with
        ``r_d_frame: place`` that hold no vacuum) times ``scale``: the K_fh entries by which
        f_hnd z brakes a horizontal push (rows x and y, column z), whichever of x and y the
        slide runs along (``controller/handling.py``: the lift-brake rule)."""
        if scale == 1.0:
            return self

        def braked(p):
            K = [list(row) for row in p.K_fh]
            for i in (0, 1):
                K[i][2] *= scale
            return dataclasses.replace(p, K_fh=K)

        phases = [
            (n, braked(p))
            if p.r_d_frame == "place" and not p.hold_vacuum and any(p.K_fh[i][2] for i in (0, 1))
            else (n, p)
            for n, p in self.phases
        ]
        return Task(name=self.name, phases=phases, file=self.file)

    def with_phase_swapped(self, name: str, new: str, library: dict[str, Phase]) -> "Task":
        """This task with its phase ``name`` (if it has it) replaced by ``library``'s phase
        ``new``, under that name (``controller/handling.py``: the upright-descent rule). A whole
        phase, not some fields: the phase log and the faults' ``on_phase`` name what runs."""
        if name not in self.phase_names:
            return self
        if new not in library:
            raise InputError(self.file, "phases", f"unknown phase {new!r} (not in the library)")
        swapped = [
            (new, copy.deepcopy(library[new])) if n == name else (n, p) for n, p in self.phases
        ]
        return _check_task(Task(name=self.name, phases=swapped, file=self.file))

    def with_hold_acceleration(self, a: float) -> "Task":
        """This task with the phases that hold a part by suction (``hold_vacuum``) accelerating
        it no harder than ``a`` [m/s²]: their ``a_max`` (the speed limit's ramp) and, where no
        ``r_d`` drives them, their ``d_max`` (its braking) at most ``a`` (0, "none", counts as
        more). ``controller/handling.py``'s acceleration rule gives ``a`` from the part's data.

        A slower ramp keeps the arm below ε_arm for longer at the phase's start, which the goal
        judgement would read as "at rest": such a phase's ``min_duration`` is raised to the
        time its ramp takes to reach :data:`RAMP_REST_MARGIN` ε_arm (a 1.4 m/s² transfer ended
        at its first tick at 28 mm/s, its ε_arm being 50 mm/s: docs/design_notes.md)."""

        def cap(v):
            return a if v <= 0.0 else min(v, a)

        def held(p):
            a_max = cap(p.a_max)
            return dataclasses.replace(
                p,
                a_max=a_max,
                d_max=p.d_max if any(p.r_d) else cap(p.d_max),
                min_duration=max(p.min_duration, RAMP_REST_MARGIN * p.eps_arm / a_max),
            )

        phases = [(n, held(p)) if p.hold_vacuum else (n, p) for n, p in self.phases]
        return Task(name=self.name, phases=phases, file=self.file)


def corner_slide(phase: Phase) -> bool:
    """True if ``phase`` is a suction slide into the guide's corner: it holds a part by suction
    and pushes it horizontally in the place's frame (the corner-push and push rules adapt it)."""
    return bool(phase.hold_vacuum) and phase.r_d_frame == "place" and any(phase.r_d[:2])


def places_camera(phase: Phase) -> bool:
    """True if ``phase`` puts the palm camera at a stand-off from a feature: its tool point the
    camera, aimed at a given pose (a reference other than ``current`` or ``none``)."""
    return phase.tool_point == "camera" and phase.reference not in ("current", "none")


def view_phase_index(task: Task, k: int) -> int | None:
    """The index of the phase before ``task``'s phase ``k`` nearest to it that places the
    camera (:func:`places_camera`): the view whose stand-off a ``K_cam_from_view`` phase sees
    from; None if there is none."""
    return next((j for j in range(k - 1, -1, -1) if places_camera(task.phases[j][1])), None)


_NO_VIEW = (
    "phase {!r} has K_cam_from_view but no earlier phase of the task places the camera "
    "(tool_point: camera, a reference other than current or none)"
)


def _check_task(task: Task) -> Task:
    """Checks across a task's phases: each ``K_cam_from_view`` phase has a view before it."""
    for k, (name, phase) in enumerate(task.phases):
        if phase.K_cam_from_view and view_phase_index(task, k) is None:
            raise InputError(task.file, f"phases[{k}]", _NO_VIEW.format(name))
    return task


# --------------------------------------------------------------------------------------------
# Normalisation of the flexible-shape fields before typed loading.


def _is_number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _check_finite(x, file, where):
    if not math.isfinite(float(x)):
        raise InputError(file, where, f"must be finite, got {x!r}")


def _normalise_gain6(value, file, where):
    """scalar → k·I, 6 entries → diag, 6x6 → as is; anything else is an InputError."""
    want = "a scalar, 6 entries (the diagonal) or a 6x6 matrix"
    if _is_number(value):
        _check_finite(value, file, where)
        return [[float(value) if r == c else 0.0 for c in range(6)] for r in range(6)]
    if isinstance(value, list) and len(value) == 6 and all(_is_number(v) for v in value):
        for v in value:
            _check_finite(v, file, where)
        return [[float(value[r]) if r == c else 0.0 for c in range(6)] for r in range(6)]
    if (
        isinstance(value, list)
        and len(value) == 6
        and all(isinstance(row, list) and len(row) == 6 for row in value)
        and all(_is_number(v) for row in value for v in row)
    ):
        for row in value:
            for v in row:
                _check_finite(v, file, where)
        return [[float(v) for v in row] for row in value]
    raise InputError(file, where, f"expected {want}, got {_describe(value)}")


def _normalise_per(value, n, file, where):
    """scalar → n copies; a list passes through (its shape is checked by the typed loader)."""
    if _is_number(value):
        _check_finite(value, file, where)
        return [float(value)] * n
    return value


def _describe(value) -> str:
    if isinstance(value, list):
        if value and all(isinstance(v, list) for v in value):
            lens = sorted({len(v) for v in value})
            return f"{len(value)} rows of {'/'.join(str(n) for n in lens)} entries"
        return f"{len(value)} entries"
    return repr(value)


def _normalise_phase_data(data, file, path):
    if not isinstance(data, dict):
        raise InputError(file, path, f"expected a mapping, got {type(data).__name__}")
    out = dict(data)
    for name in GAIN6_FIELDS:
        if name in out and out[name] is not None:
            out[name] = _normalise_gain6(out[name], file, f"{path}.{name}")
    for name in JOINT_FIELDS:
        if name in out and out[name] is not None:
            out[name] = _normalise_per(out[name], 6, file, f"{path}.{name}")
    for name in FINGER_FIELDS:
        if name in out and out[name] is not None:
            out[name] = _normalise_per(out[name], 3, file, f"{path}.{name}")
    return out


def _validate_phase(phase: Phase, file, path) -> None:
    """Checks across fields, after typed loading."""
    cups = set(hg.cup_names())
    for name in ("suction", "require_vacuum", "hold_vacuum"):
        for k, cup in enumerate(getattr(phase, name)):
            if cup not in cups:
                raise InputError(
                    file, f"{path}.{name}[{k}]", f"unknown cup {cup!r} (known: {sorted(cups)})"
                )
    seen = []
    for k, side in enumerate(phase.grip_sides):
        for j, finger in enumerate(side):
            if finger not in (1, 2, 3) or finger in seen:
                raise InputError(
                    file,
                    f"{path}.grip_sides[{k}][{j}]",
                    f"expected a finger 1, 2 or 3 named once, got {finger!r}",
                )
            seen.append(finger)
    if phase.grip_sides and sum(1 for side in phase.grip_sides if side) < 2:
        raise InputError(file, f"{path}.grip_sides", "needs at least two sides with fingers")
    if sum(phase.pinch_weights) <= 0.0:
        raise InputError(file, f"{path}.pinch_weights", "must not all be zero")
    if phase.r_d_frame == "target" and phase.reference == "none":
        raise InputError(file, f"{path}.r_d_frame", "'target' needs a reference other than 'none'")
    if phase.offset_frame == "part" and phase.reference not in (
        "pick",
        "place",
        "place_by_mark",
        "pick_by_view",
    ):
        raise InputError(file, f"{path}.offset_frame", "'part' needs reference pick or place")
    if phase.offset_frame == "world" and phase.reference in ("none", "current"):
        raise InputError(
            file, f"{path}.offset_frame", "'world' needs a given-pose reference (pick, place, ...)"
        )
    if phase.level_given and not (
        phase.level and phase.reference in ("pick", "place", "pick_by_view", "place_by_mark")
    ):
        raise InputError(
            file,
            f"{path}.level_given",
            "needs level: true and a reference pick, place, pick_by_view or place_by_mark",
        )
    if phase.height_from_camera and phase.reference != "place_by_mark":
        raise InputError(
            file, f"{path}.height_from_camera", "needs reference: place_by_mark (the mark's view)"
        )
    if phase.K_cam_from_view and phase.i_VFB != 1:
        raise InputError(
            file, f"{path}.K_cam_from_view", "needs i_VFB: 1 (K_cam is visual feedback's gain)"
        )
    if phase.K_cam_from_view:
        given = [
            (i, j) for i in range(6) for j in range(6) if (i < 2 or j < 2) and phase.K_cam[i][j]
        ]
        if given:
            i, j = given[0]
            raise InputError(
                file,
                f"{path}.K_cam",
                "its x and y entries must be 0 with K_cam_from_view (derived from the view), "
                f"got K_cam[{i}][{j}] = {phase.K_cam[i][j]}",
            )
    if phase.timeout <= phase.min_duration:
        raise InputError(
            file,
            f"{path}.timeout",
            f"must be greater than min_duration ({phase.min_duration}), got {phase.timeout}",
        )


def phase_from_data(data, file, path: str, defaults: dict | None = None) -> Phase:
    """One phase from parsed YAML (``defaults`` merged under it), fully checked."""
    merged = dict(defaults or {})
    if isinstance(data, dict):
        merged.update(data)
    elif data is not None:
        raise InputError(file, path, f"expected a mapping, got {type(data).__name__}")
    merged = _normalise_phase_data(merged, file, path)
    phase = from_data(merged, Phase, file, path)
    _validate_phase(phase, file, path)
    return phase


def load_phase_library(path: str | Path = DEFAULT_LIBRARY) -> dict[str, Phase]:
    """Load a phase library file: ``{phase name: Phase}``, in file order."""
    path = Path(path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError(path, None, "expected a mapping with a 'phases' key")
    for key in data:
        if key not in ("defaults", "phases"):
            raise InputError(path, str(key), "unknown key (known: defaults, phases)")
    defaults = data.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise InputError(path, "defaults", f"expected a mapping, got {type(defaults).__name__}")
    # Check the defaults on their own, so that an error there is reported there.
    phase_from_data(defaults, path, "defaults")
    phases = data.get("phases")
    if not isinstance(phases, dict) or not phases:
        raise InputError(path, "phases", "expected a non-empty mapping of phase name → phase")
    library: dict[str, Phase] = {}
    for name, body in phases.items():
        if not isinstance(name, str) or not name.isidentifier():
            raise InputError(path, f"phases.{name}", "a phase name must be an identifier")
        library[name] = phase_from_data(body, path, f"phases.{name}", defaults)
    return library


def task_library_path(path: str | Path) -> Path:
    """The phase library a task file draws from (its ``library:``, else the default); the
    default for a task not from a file (:func:`make_task`)."""
    path = Path(path)
    if not path.is_file():
        return DEFAULT_LIBRARY
    return _library_path(path, from_data(read_yaml(path), TaskFile, path))


def _library_path(path: Path, spec: TaskFile) -> Path:
    return (path.parent / spec.library) if spec.library else DEFAULT_LIBRARY


def load_task(path: str | Path, library: dict[str, Phase] | None = None) -> Task:
    """Load a task file; its phases are looked up in ``library`` or in the file it names."""
    path = Path(path)
    data = read_yaml(path)
    spec = from_data(data, TaskFile, path)
    if library is None:
        lib_path = _library_path(path, spec)
        library = load_phase_library(lib_path)
        lib_name = str(lib_path)
    else:
        lib_name = "the given library"
    if not spec.phases:
        raise InputError(path, "phases", "a task needs at least one phase")
    phases = []
    for k, name in enumerate(spec.phases):
        if name not in library:
            raise InputError(
                path,
                f"phases[{k}]",
                f"unknown phase {name!r} (not in {lib_name}; known: {', '.join(library)})",
            )
        phases.append((name, copy.deepcopy(library[name])))
    return _check_task(Task(name=path.stem, phases=phases, file=str(path)))


def make_task(name: str, phases: list[tuple[str, Phase]]) -> Task:
    """A task built in code (tests, benchmarks); the phases are checked like loaded ones."""
    checked = []
    for phase_name, phase in phases:
        data = dataclasses.asdict(phase)
        checked.append((phase_name, phase_from_data(data, f"<{name}>", f"phases.{phase_name}")))
    return _check_task(Task(name=name, phases=checked, file=f"<{name}>"))
