"""Search spaces of ``drake-kitting tune`` (issue 16): which phase parameters may move, and where.

``phases/search/<task>.yaml``::

    task: large_suction          # the task file phases/tasks/<task>.yaml (default: the file's stem)
    parameters:
      - name: transfer_v_max     # the name Optuna and the results table use
        phases: [approach_place_large_cup]
        field: v_max             # a Phase field (config/phases.py)
        low: 0.4
        high: 1.6
      - name: slide_gain
        phases: [slide_into_guide_corner_large_cup]
        field: K_xa
        scale: true              # the value multiplies the library's (a gain, a vector)
        low: 0.5
        high: 2.0
        log: true
      - name: approach_standoff
        phases: [approach_pick_by_view_large_cup]
        field: offset
        index: 2                 # one entry of a vector field, set to the value
        low: -0.03
        high: -0.01

      - name: squeeze_design_acceleration
        rule: design_acceleration  # a handling rule's constant (config/params.py: HandlingRules)
        low: 5.0
        high: 12.0

A parameter names one value that moves every phase it lists alike (or one constant of the
handling rules, ``rule``): ``scale: false`` (default)
sets a scalar field (or the ``index`` entry of a vector) to the value; ``scale: true`` multiplies
the library's value (a whole vector or gain matrix) by it. The library's own values (``scale``:
1) are where a search starts (``kitting/tune.py``), so every range must hold them.
Every problem (an unknown phase or field, an empty range, a range whose ends make an invalid
phase) is an InputError naming the file and the field.
"""

# No ``from __future__ import annotations``: yaml_load_typed needs real types.
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from drake_kitting.config.loading import from_data, load_yaml_dataclass, num, required
from drake_kitting.config.params import HandlingRules
from drake_kitting.config.phases import (
    GAIN6_FIELDS,
    Phase,
    Task,
    load_phase_library,
    load_task,
    phase_from_data,
    task_library_path,
)
from drake_kitting.errors import InputError
from drake_kitting.paths import PHASES_DIR, task_file

SEARCH_DIR = PHASES_DIR / "search"
#: The Phase fields a search may move: the numbers, and the vectors and gains of numbers.
SCALAR_FIELDS = tuple(
    f.name for f in dataclasses.fields(Phase) if f.type is float and f.name != "description"
)
VECTOR_FIELDS = (
    "r_d",
    "q_d",
    "offset",
    "mark_offset",
    "view_offset",
    "k_fd",
    "k_ff",
    "f_fng_ref",
    "pinch_weights",
)


@dataclass
class SearchParameter:
    """One searched value (see the module docstring)."""

    name: str = required("")
    phases: list[str] = dataclasses.field(default_factory=list)
    #: Instead of phases and a field: a handling rule's constant (``config/params.py``).
    rule: str = ""
    low: float = required(0.0)
    high: float = required(0.0)
    log: bool = False
    scale: bool = False
    index: int = num(-1, min=-1)
    # Named last: the class attribute ``field`` would hide dataclasses.field below it.
    field: str = ""


@dataclass
class SearchSpaceFile:
    task: str = ""
    parameters: list[SearchParameter] = required([])


@dataclass(frozen=True)
class SearchSpace:
    """A loaded, checked search space: its task (loaded) and parameters."""

    file: str
    task_file: str
    parameters: tuple
    #: (name, phase) of the library phases a handling rule may insert into the task (a search
    #: may move them too).
    rule_phases: tuple = ()

    @property
    def task(self) -> Task:
        return load_task(self.task_file)

    def phase_table(self, task: Task) -> dict[str, Phase]:
        """The phases this search may move: ``task``'s own and its :attr:`rule_phases` (an
        overlay's values for those apply where a rule inserts them)."""
        return {**dict(self.rule_phases), **dict(task.phases)}

    def baseline(self, task: Task) -> dict[str, float]:
        """Each parameter's value at the library's own phases (``scale``: 1) and rules; every
        range holds it (checked at load), so that a search starts from the hand-set point."""
        table = self.phase_table(task)
        return {p.name: _start(table, p) for p in self.parameters}

    def rules(self, values: dict[str, float]) -> dict[str, float]:
        """The overlay's ``rules`` (``config/params.py``) that ``values`` give."""
        return {p.rule: float(values[p.name]) for p in self.parameters if p.rule}

    def overlay(self, task: Task, values: dict[str, float]) -> dict[str, dict]:
        """The overlay's ``phases`` (``config/params.py``) that put ``values`` into ``task``."""
        phases = self.phase_table(task)
        out: dict[str, dict] = {}
        for p in self.parameters:
            for name in p.phases:
                fields = out.setdefault(name, {})
                current = fields.get(p.field, getattr(phases[name], p.field))
                if p.field in GAIN6_FIELDS and not isinstance(current[0], list):
                    current = [[current[i] if i == j else 0.0 for j in range(6)] for i in range(6)]
                fields[p.field] = _moved(current, p, float(values[p.name]))
        for fields in out.values():  # a diagonal gain written as its 6 entries
            for name in GAIN6_FIELDS:
                m = fields.get(name)
                if m is not None and all(
                    m[i][j] == 0 for i in range(6) for j in range(6) if i != j
                ):
                    fields[name] = [m[i][i] for i in range(6)]
        return out


def _start(table: dict[str, Phase], p: SearchParameter) -> float:
    """``p``'s value at the library's phases (``table``, by name) and the rules' own constants."""
    if p.rule:
        return float(getattr(HandlingRules(), p.rule))
    return 1.0 if p.scale else _entry(table[p.phases[0]], p)


def _entry(phase: Phase, p: SearchParameter) -> float:
    value = getattr(phase, p.field)
    if p.index >= 0:
        if p.field in GAIN6_FIELDS:
            return float(value[p.index][p.index])
        return float(value[p.index])
    return float(value)


def _moved(current, p: SearchParameter, value: float):
    """``current`` (a field's value) with ``p`` at ``value``."""
    if p.scale:
        if isinstance(current, list):
            return [_moved(v, p, value) for v in current] if current else current
        return float(f"{float(current) * value:.12g}")  # 18.855, not 18.854999999999997
    if p.index >= 0:
        out = [list(row) if isinstance(row, list) else row for row in current]
        if p.field in GAIN6_FIELDS:
            out[p.index][p.index] = value
        else:
            out[p.index] = value
        return out
    return value


def _check(p: SearchParameter, k: int, task: Task, table: dict[str, Phase], file) -> None:
    where = f"parameters[{k}]"
    if p.rule:
        rules = [f.name for f in dataclasses.fields(HandlingRules)]
        if p.phases or p.field or p.scale or p.index >= 0:
            raise InputError(file, f"{where}.rule", "a rule takes no phases, field, scale or index")
        if p.rule not in rules:
            raise InputError(file, f"{where}.rule", f"unknown rule (one of {', '.join(rules)})")
        _check_range(p, table, where, file)
        return
    if not p.field:
        raise InputError(file, f"{where}.field", "missing required field (or give a rule)")
    if not p.phases:
        raise InputError(file, f"{where}.phases", "needs at least one phase")
    for j, name in enumerate(p.phases):
        if name not in table:
            raise InputError(
                file,
                f"{where}.phases[{j}]",
                f"unknown phase {name!r} (not in task {task.name}, nor one a rule inserts)",
            )
    if p.field in SCALAR_FIELDS:
        if p.index >= 0:
            raise InputError(file, f"{where}.index", f"{p.field} is a number, not a vector")
    elif p.field in VECTOR_FIELDS or p.field in GAIN6_FIELDS:
        if p.index < 0 and not p.scale:
            raise InputError(
                file, f"{where}.field", f"{p.field} is a vector: give an index or scale: true"
            )
        size = 3 if p.field in ("f_fng_ref", "pinch_weights") else 6
        if p.index >= size:
            raise InputError(file, f"{where}.index", f"must be < {size}, got {p.index}")
        if p.field == "q_d" and any(table[n].q_d is None for n in p.phases):
            raise InputError(file, f"{where}.field", "q_d is not set in every listed phase")
    else:
        known = ", ".join((*SCALAR_FIELDS, *VECTOR_FIELDS, *GAIN6_FIELDS))
        raise InputError(file, f"{where}.field", f"not a numeric phase parameter (one of {known})")
    if p.scale and p.index >= 0:
        raise InputError(file, f"{where}.scale", "either scale or index, not both")
    if not p.scale:
        values = {_entry(table[n], p) for n in p.phases}
        if len(values) > 1:
            raise InputError(
                file,
                f"{where}.phases",
                f"the phases' library values of {p.field} differ ({sorted(values)}): a value "
                f"set alike would move them from different points; use scale: true",
            )
    _check_range(p, table, where, file)


def _check_range(p: SearchParameter, table: dict[str, Phase], where: str, file) -> None:
    if not p.low < p.high:
        raise InputError(file, f"{where}.high", f"empty range: low {p.low} >= high {p.high}")
    if p.log and not p.low > 0:
        raise InputError(file, f"{where}.low", f"a log range needs low > 0, got {p.low}")
    start = _start(table, p)
    if not p.low <= start <= p.high:
        raise InputError(
            file,
            f"{where}.low",
            f"the range [{p.low}, {p.high}] must hold the library's value {start} "
            f"(the search starts there)",
        )


def load_search_space(path: str | Path, rule_phases=None) -> SearchSpace:
    """Load and check a search space file against its task. ``rule_phases(task)``: the names of
    the library phases a handling rule may insert into the task (``kitting/trial.rule_phases``;
    the layer above knows the rules), which the search may name too."""
    path = Path(path)
    spec = load_yaml_dataclass(path, SearchSpaceFile)
    name = spec.task or path.stem
    tfile = task_file(name)
    if not tfile.is_file():
        raise InputError(path, "task", f"no task file {str(tfile)!r}")
    task = load_task(tfile)
    extra: tuple = ()
    if rule_phases:
        library = load_phase_library(task_library_path(task.file))
        extra = tuple((n, library[n]) for n in rule_phases(task) if n in library)
    if not spec.parameters:
        raise InputError(path, "parameters", "needs at least one parameter")
    space = SearchSpace(str(path), str(tfile), tuple(spec.parameters), extra)
    table = space.phase_table(task)
    seen = set()
    for k, p in enumerate(spec.parameters):
        if p.name in seen or not p.name:
            raise InputError(path, f"parameters[{k}].name", f"empty or given twice: {p.name!r}")
        seen.add(p.name)
        _check(p, k, task, table, path)
    # Both ends of every range must make valid phases (e.g. eps_arm > 0).
    base = space.baseline(task)
    for k, p in enumerate(spec.parameters):
        for end in ("low", "high"):
            if not math.isfinite(getattr(p, end)):
                raise InputError(path, f"parameters[{k}].{end}", "must be finite")
            values = {**base, p.name: getattr(p, end)}
            if p.rule:
                from_data(space.rules(values), HandlingRules, path, f"parameters[{k}].{end}")
            for phase_name, fields in space.overlay(task, values).items():
                if phase_name not in p.phases:
                    continue
                data = {**dataclasses.asdict(table[phase_name]), **fields}
                try:
                    phase_from_data(data, path, f"parameters[{k}].{end}")
                except InputError as e:
                    raise InputError(
                        path,
                        f"parameters[{k}].{end}",
                        f"makes phase {phase_name} invalid: {e.field}: {e.message}",
                    ) from None
    return space


def search_space_path(value: str) -> Path:
    """A task's shipped search space (``phases/search/<task>.yaml``) or a file."""
    p = Path(value)
    return p if p.suffix in (".yaml", ".yml") or p.exists() else SEARCH_DIR / f"{value}.yaml"
