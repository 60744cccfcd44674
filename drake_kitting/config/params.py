"""Phase-parameter overlays (issue 16): new values for some phases' parameters, as a file.

An overlay changes the phase library's values without editing it: ``drake-kitting tune`` writes
one (``--out tuned.yaml``), and ``run``, ``experiment``, ``montecarlo``, ``generalize`` and the
notebook take it (``--params FILE``, ``TrialSpec(params=load_params(FILE))``). File::

    tuned_on:                 # optional: where the values were tuned (the seeds not to report on)
      task: large_suction
      parts: [resin_case_10cm]
      seeds: [0]
      trials: 4
    phases:
      approach_place_large_cup: {v_max: 1.2, d_max: 6.0}
      slide_into_guide_corner_large_cup: {K_xa: [4, 4, 0, 0, 0, 0]}
    rules:                    # optional: the handling rules' constants (HandlingRules)
      design_acceleration: 8.0

Each phase named must be in the phase library (``library:``, relative to the file; default
``phases/library.yaml``), and each of its fields is checked as a library phase's is, with the
library's values under it. An overlay is applied to a task's phases before the handling rules
(``kitting/trial.py: resolve``), so the rules adapt a tuned phase as they adapt the library's.
Phases of the overlay that a task does not use are left alone: one overlay may serve the tasks
of several parts.
"""

# No ``from __future__ import annotations``: yaml_load_typed needs real types.
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from drake_kitting.config.loading import from_data, num, read_yaml
from drake_kitting.config.phases import (
    DEFAULT_LIBRARY,
    Phase,
    Task,
    load_phase_library,
    phase_from_data,
)
from drake_kitting.errors import InputError

_KEYS = ("description", "library", "tuned_on", "phases", "rules")


@dataclass
class HandlingRules:
    """The handling rules' constants (``controller/handling.py``, which documents them); an
    overlay's ``rules:`` may change some (e.g. tuned by ``drake-kitting tune``)."""

    #: The squeeze rule's largest acceleration of a held part [m/s²].
    design_acceleration: float = num(5.0, positive=True)
    #: The squeeze and torsion rules' safety factor on friction.
    safety_factor: float = num(2.0, min=1.0)
    #: The hand's largest squeeze, as a multiple of the library's (the pads' push-in range).
    max_scale: float = num(4.0, min=1.0)
    #: The acceleration rule's design tilt of a cup's mount [rad].
    design_tilt: float = num(0.1, positive=True, max=0.35)
    #: The acceleration rule's peel bound: the moment a held part may put on a cup's seal, as a
    #: fraction of what the seal holds (its pull times its radius).
    peel_ratio: float = num(0.7, positive=True, max=1.0)
    #: The acceleration rule's limits [m/s²].
    a_min: float = num(1.0, positive=True)
    a_max: float = num(30.0, positive=True)
    #: The push rule's design tipping force [N]: just below the push over the guide wall's edge
    #: that tips the part the library's slide was tuned on (the 10 cm case, 1.23 N).
    push_tip_force: float = num(1.2, positive=True)
    #: The push rule's largest multiple of the slide's firm-axis force gain (a steady loop).
    push_max_scale: float = num(2.5, min=1.0)
    #: The risen-slide rule's tipping ratio: a suction part whose μ_s h_p / a
    #: (``kitting/trial.tip_ratio``) is at least this is slid into the corner off the floor, as
    #: a round part is (on the floor, seed 22000's boxes from 1.2 up seated 2 of 6, those below
    #: 23 of 24: docs/design_notes.md, session 23).
    risen_tip_ratio: float = num(1.1, positive=True)
    #: The lift-brake rule's reference flex [rad]: the 3-finger pinch's contact flex at which the
    #: library's brake is tuned (just below the PCB's −29.6°, 0.517 rad, which keeps it).
    lift_brake_flex: float = num(0.51, positive=True, max=1.5)
    #: The lift-brake rule's largest multiple of the library's brake (a steady loop).
    lift_brake_max_scale: float = num(2.0, min=1.0)


@dataclass
class TunedOn:
    """Where an overlay's values were tuned: a validation must use other seeds."""

    task: str = ""
    parts: list[str] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    trials: int = 0
    study: str = ""


@dataclass(frozen=True)
class ParamsOverlay:
    """A loaded, checked overlay: per phase name, the fields it sets (as given in the file)."""

    file: str
    phases: dict
    tuned_on: TunedOn = dataclasses.field(default_factory=TunedOn)
    rules: HandlingRules = dataclasses.field(default_factory=HandlingRules)

    def apply(self, task: Task) -> Task:
        """``task`` with the overlay's values in the phases it names (each checked again)."""
        phases = [
            (name, self.phase(name, phase)) if name in self.phases else (name, phase)
            for name, phase in task.phases
        ]
        return Task(name=task.name, phases=phases, file=task.file)

    def phase(self, name: str, phase: Phase) -> Phase:
        """``phase`` (named ``name``) with the overlay's fields for it."""
        data = {**dataclasses.asdict(phase), **self.phases[name]}
        return phase_from_data(data, self.file, f"phases.{name}")

    def used_seed(self, seed: int) -> bool:
        """True if ``seed`` was one of the tuning's: a run on it is not a validation."""
        return seed in self.tuned_on.seeds


def params_from_data(data, file, library: dict[str, Phase] | None = None) -> ParamsOverlay:
    """An overlay from parsed YAML ``data`` (``file`` names it in errors)."""
    if not isinstance(data, dict):
        raise InputError(file, None, "expected a mapping with a 'phases' key")
    for key in data:
        if key not in _KEYS:
            raise InputError(file, str(key), f"unknown key (known: {', '.join(_KEYS)})")
    if library is None:
        lib = data.get("library") or ""
        if not isinstance(lib, str):
            raise InputError(file, "library", f"expected a file name, got {lib!r}")
        library = load_phase_library(Path(file).parent / lib if lib else DEFAULT_LIBRARY)
    tuned_on = from_data(data.get("tuned_on") or {}, TunedOn, file, "tuned_on")
    rules = from_data(data.get("rules") or {}, HandlingRules, file, "rules")
    if rules.a_min > rules.a_max:
        raise InputError(
            file, "rules.a_min", f"must be <= a_max ({rules.a_max}), got {rules.a_min}"
        )
    phases = data.get("phases") or {}
    if not isinstance(phases, dict) or not (phases or data.get("rules")):
        raise InputError(file, "phases", "expected a non-empty mapping of phase name → fields")
    fields = {f.name for f in dataclasses.fields(Phase)}
    checked = {}
    for name, body in phases.items():
        where = f"phases.{name}"
        if name not in library:
            raise InputError(file, where, "unknown phase (not in the phase library)")
        if not isinstance(body, dict) or not body:
            raise InputError(file, where, "expected a non-empty mapping of field → value")
        for key in body:
            if key not in fields:
                raise InputError(file, f"{where}.{key}", "unknown phase parameter")
        checked[name] = dict(body)
    overlay = ParamsOverlay(file=str(file), phases=checked, tuned_on=tuned_on, rules=rules)
    for name in checked:  # every value checked now, before any trial is built
        overlay.phase(name, library[name])
    return overlay


def load_params(path: str | Path) -> ParamsOverlay:
    """Load and check an overlay file; every problem is an InputError naming file and field."""
    return params_from_data(read_yaml(path), path)


def overlay_yaml(
    phases: dict, tuned_on: TunedOn | None = None, description: str = "", rules: dict | None = None
) -> str:
    """The text of an overlay file (what :func:`load_params` reads)."""
    import yaml

    data: dict = {}
    if description:
        data["description"] = description
    if tuned_on is not None:
        data["tuned_on"] = dataclasses.asdict(tuned_on)
    if rules:
        data["rules"] = rules
    data["phases"] = phases
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
