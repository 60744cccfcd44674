"""The fault schema (issue 5): what goes wrong in the raw data layer, and when.

A fault is data (:class:`FaultSpec`): a scenario's ``faults:`` list, or ``--fault`` on the command
line (:func:`parse_fault_option`). Nothing in the station or the controller changes for it:

* **Signal faults** go through a :class:`FaultInjector`, a ``LeafSystem`` that ``kitting/trial.py``
  inserts between the controller's raw commands and the station's inputs (and between the camera
  and its feature extractor, and the extractor and the controller). It passes everything through
  until a fault's trigger, then:

  - ``vacuum_loss``: the valves of ``cups`` (default: every cup) are forced shut from the trigger
    on (the cups vent, the part drops);
  - ``camera_blackout``: the feature extractor is fed a black image (no feature can be found);
  - ``no_feature``: the extractor's output reads "no feature" (``valid = 0``);
  - ``stuck_finger``: ``finger`` (1-3) is held where its encoders read at the trigger (both
    joints), whatever the controller commands.

* **Scene faults** change the true world before it is built (:func:`apply_scene_faults`); they are
  there from the start, so they take no trigger:

  - ``part_missing``: the part is not where the given pick pose says: it lies ``offset`` [m]
    (default 0.15 m along the belt's x) from there, in the pick surface's frame. The given pick
    pose is computed from the world *without* the fault.
  - ``blocked_guide``: an obstacle in the place fixture's seat: a part (``part``, default
    :data:`BLOCKED_GUIDE_OBSTACLE`) standing on the seat's floor right under where the kitted
    part's grasp point goes (its frame's origin there), moved by ``offset`` [m] in the seat's
    frame. The default is a 20 mm brass block (153 g, ``models/scene/obstacle_block.yaml``): low
    enough that a part carried over the guide (25 mm above the seat) clears it, heavy enough to
    stay put; a second 30 mm resin case was swept out of the seat by the approach instead, and a
    block in the guide's corner only tilted the case (its centre stopped 9 mm high).

A trigger is ``at: <time s>`` or ``on_phase: <phase name>`` (the first tick whose phase id is
that phase: the controller's ``phase_id`` output, so the fault starts at the very tick the phase
does). Neither: from the start (``at: 0``).

Detection is the controller's business and uses only what it sees (``controller/goal_judgement.py``
names every failure reason); the injector never talks to the controller.
"""

# No ``from __future__ import annotations`` here: Drake's yaml_load_typed needs real types.
import math
from dataclasses import asdict, dataclass, field

from drake_kitting import paths
from drake_kitting.config.part import load_part
from drake_kitting.errors import InputError
from drake_kitting.robot import hand_geometry as hg

FAULT_KINDS = (
    "vacuum_loss",
    "camera_blackout",
    "no_feature",
    "stuck_finger",
    "part_missing",
    "blocked_guide",
)
#: Faults of the world itself (no trigger: present from the start).
SCENE_FAULTS = ("part_missing", "blocked_guide")
#: The default obstacle of ``blocked_guide``.
BLOCKED_GUIDE_OBSTACLE = str(paths.MODELS_DIR / "scene" / "obstacle_block.yaml")
#: Where a missing part lies instead, by default, in the pick surface's frame [m].
PART_MISSING_OFFSET = (0.15, 0.0, 0.0)


@dataclass
class FaultSpec:
    """One injected fault (module docstring). YAML: an entry of a scenario's ``faults:`` list."""

    kind: str = field(default="vacuum_loss", metadata={"required": True, "choices": FAULT_KINDS})
    #: Trigger: from this simulated time [s] on.
    at: float | None = field(default=None, metadata={"nonnegative": True})
    #: Trigger: from the entry of this phase of the task on.
    on_phase: str | None = None
    #: vacuum_loss: the cups whose valves fail (``hand_geometry.cup_names()``; empty: all).
    cups: list[str] = field(default_factory=list)
    #: stuck_finger: which finger, 1-3.
    finger: int = 0
    #: blocked_guide: the obstacle (a part name or file; default BLOCKED_GUIDE_OBSTACLE).
    part: str | None = None
    #: part_missing / blocked_guide: displacement [m] (pick-surface frame / seat frame).
    offset: list[float] | None = field(default=None, metadata={"shape": (3,)})

    def describe(self) -> str:
        """E.g. ``vacuum_loss(cups=finger_3_cup_large, on_phase=lift_large_cup)``."""
        items = []
        if self.cups:
            items.append("cups=" + "+".join(self.cups))
        if self.finger:
            items.append(f"finger={self.finger}")
        if self.part:
            items.append(f"part={self.part}")
        if self.offset is not None:
            items.append("offset=" + "+".join(f"{v:g}" for v in self.offset))
        if self.on_phase is not None:
            items.append(f"on_phase={self.on_phase}")
        elif self.at is not None:
            items.append(f"at={self.at:g}")
        return f"{self.kind}({', '.join(items)})"

    def as_json(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v not in (None, [], 0) or k == "kind"}


def validate_fault(f: FaultSpec, file, where: str, phase_names=None) -> FaultSpec:
    """Check one fault's fields together; ``where`` is its field path (``faults[0]``).

    ``phase_names``: the task's phases, to check ``on_phase`` (None: not checked yet)."""

    def bad(key, message):
        raise InputError(file, f"{where}.{key}", message)

    if f.kind not in FAULT_KINDS:
        bad("kind", f"must be one of {list(FAULT_KINDS)}, got {f.kind!r}")
    if f.at is not None and not (math.isfinite(f.at) and f.at >= 0.0):
        bad("at", f"must be a finite time >= 0 s, got {f.at!r}")
    if f.at is not None and f.on_phase is not None:
        bad("on_phase", "give either at or on_phase, not both")
    if f.kind in SCENE_FAULTS and (f.on_phase is not None or (f.at or 0.0) > 0.0):
        bad("on_phase" if f.on_phase is not None else "at", f"{f.kind} is there from the start")
    if f.on_phase is not None and phase_names is not None and f.on_phase not in phase_names:
        bad("on_phase", f"no phase {f.on_phase!r} in the task (phases: {', '.join(phase_names)})")
    cups = hg.cup_names()
    if f.cups and f.kind != "vacuum_loss":
        bad("cups", "only for vacuum_loss")
    for c in f.cups:
        if c not in cups:
            bad("cups", f"unknown cup {c!r} (cups: {', '.join(cups)})")
    if f.kind == "stuck_finger":
        if f.finger not in range(1, hg.NUM_FINGERS + 1):
            bad("finger", f"must be 1, 2 or 3, got {f.finger}")
    elif f.finger:
        bad("finger", "only for stuck_finger")
    if f.part is not None and f.kind != "blocked_guide":
        bad("part", "only for blocked_guide")
    if f.part is not None:
        try:
            load_part(f.part)
        except InputError as e:
            bad("part", e.message)
    if f.offset is not None:
        if f.kind not in SCENE_FAULTS:
            bad("offset", "only for part_missing and blocked_guide")
        if len(f.offset) != 3 or not all(math.isfinite(v) for v in f.offset):
            bad("offset", f"expected 3 finite numbers [m], got {f.offset}")
    return f


def validate_faults(faults, file, prefix: str = "faults", phase_names=None) -> list[FaultSpec]:
    for k, f in enumerate(faults):
        validate_fault(f, file, f"{prefix}[{k}]", phase_names)
    return list(faults)


_KEYS = ("at", "on_phase", "cups", "finger", "part", "offset")


def parse_fault_option(text: str, file="<command line>", where: str = "--fault") -> FaultSpec:
    """``KIND[:key=value,...]`` → a checked :class:`FaultSpec` (``on_phase`` against the task is
    checked later). Lists (``cups``, ``offset``) are written with ``+``: ``cups=a+b``,
    ``offset=0+0.2+0``. E.g. ``vacuum_loss:on_phase=lift_large_cup``,
    ``stuck_finger:finger=2,at=0.8``.
    """
    kind, _, rest = text.strip().partition(":")
    if kind not in FAULT_KINDS:
        raise InputError(file, f"{where}.kind", f"must be one of {list(FAULT_KINDS)}, got {kind!r}")
    values: dict = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eq, value = item.partition("=")
        key = key.strip()
        if not eq or key not in _KEYS:
            raise InputError(
                file, where, f"expected key=value with a key of {list(_KEYS)}, got {item!r}"
            )
        if key in values:
            raise InputError(file, f"{where}.{key}", "given twice")
        value = value.strip()
        try:
            if key == "at":
                values[key] = float(value)
            elif key == "finger":
                values[key] = int(value)
            elif key == "cups":
                values[key] = [c for c in value.split("+") if c]
            elif key == "offset":
                values[key] = [float(v) for v in value.split("+")]
            else:
                values[key] = value
        except ValueError:
            raise InputError(file, f"{where}.{key}", f"not a valid value: {value!r}") from None
    return validate_fault(FaultSpec(kind=kind, **values), file, where)
