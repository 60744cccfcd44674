"""Typed YAML loading with one-line errors that name the file and the field.

Files are parsed with a ``yaml.SafeLoader`` (plain data only: no tag constructs an object; a key
given twice in one mapping is an error, not a silent overwrite) and converted with Drake's
``yaml_load_typed`` (the ``examples/hardware_sim`` pattern). Drake's own errors do not say
*where* a value is wrong, so before handing the data to Drake we walk it against the
dataclass' type hints and report the exact field path (``phases[3].eps_arm``) for unknown keys,
missing required fields, wrong types, wrong shapes and non-finite numbers. Written by hand
because Drake 1.51.1's messages name no path: an unknown key gives "The fields ['zz'] were
unknown to the schema", a list for a float "Expected a <class 'float'> value for 'x'", a string
for a float a bare "could not convert string to float", and a NaN passes. After conversion,
per-field constraints declared in ``dataclasses.field(metadata=...)`` are checked:

* ``required=True``: the key must be present in the YAML;
* ``shape=(n,)`` or ``shape=((n, m), ...)``: allowed list shapes (a ``6`` also accepts a scalar
  when ``scalar_ok=True``, see :func:`gain6`);
* ``positive=True``, ``nonnegative=True``, ``min=..``, ``max=..``: numeric range, element-wise;
* ``choices=(...)``: allowed strings.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_kitting.errors import InputError

T = TypeVar("T")


def vec(n: int, default=None, **constraints) -> Any:
    """A ``list[float]`` field of exactly ``n`` entries (default zeros)."""
    default = [0.0] * n if default is None else list(default)
    return dataclasses.field(
        default_factory=lambda: list(default), metadata={"shape": (n,), **constraints}
    )


def num(default: float = 0.0, **constraints) -> Any:
    """A ``float`` field with range constraints (``positive``, ``min``, ``max`` ...)."""
    return dataclasses.field(default=default, metadata=constraints)


def required(default=None, **constraints) -> Any:
    """A field that the YAML must give. ``default`` only makes the dataclass constructible."""
    if isinstance(default, list):
        value = list(default)
        return dataclasses.field(
            default_factory=lambda: list(value), metadata={"required": True, **constraints}
        )
    return dataclasses.field(default=default, metadata={"required": True, **constraints})


def _fmt(path: str) -> str:
    return path or "<root>"


def _is_dataclass_type(tp) -> bool:
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def _strip_optional(tp):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _check_raw(value, tp, path: str, file) -> None:
    """Walk raw YAML ``value`` against type ``tp``; raise InputError at the first problem."""
    tp, optional = _strip_optional(tp)
    if value is None:
        if optional:
            return
        raise InputError(file, _fmt(path), "a value is required here (got null)")
    origin = typing.get_origin(tp)
    if _is_dataclass_type(tp):
        if not isinstance(value, dict):
            raise InputError(file, _fmt(path), f"expected a mapping, got {type(value).__name__}")
        hints = typing.get_type_hints(tp)
        fields = {f.name: f for f in dataclasses.fields(tp)}
        for key in value:
            if key not in fields:
                known = ", ".join(sorted(fields))
                where = f"{path}.{key}" if path else str(key)
                raise InputError(file, where, f"unknown key (known: {known})")
        for name, f in fields.items():
            sub = f"{path}.{name}" if path else name
            if name not in value:
                if f.metadata.get("required"):
                    raise InputError(file, sub, "missing required field")
                continue
            _check_raw(value[name], hints[name], sub, file)
        return
    if origin in (list, typing.List):  # noqa: UP006
        (item_tp,) = typing.get_args(tp) or (Any,)
        if not isinstance(value, list):
            raise InputError(file, _fmt(path), f"expected a list, got {type(value).__name__}")
        for k, item in enumerate(value):
            _check_raw(item, item_tp, f"{path}[{k}]", file)
        return
    if origin in (dict, typing.Dict):  # noqa: UP006
        _, val_tp = typing.get_args(tp)
        if not isinstance(value, dict):
            raise InputError(file, _fmt(path), f"expected a mapping, got {type(value).__name__}")
        for k, item in value.items():
            _check_raw(item, val_tp, f"{path}.{k}", file)
        return
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(file, _fmt(path), f"expected a number, got {value!r}")
        if not math.isfinite(float(value)):
            raise InputError(file, _fmt(path), f"must be finite, got {value!r}")
        return
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(file, _fmt(path), f"expected an integer, got {value!r}")
        return
    if tp is bool:
        if not isinstance(value, bool):
            raise InputError(file, _fmt(path), f"expected true or false, got {value!r}")
        return
    if tp is str:
        if not isinstance(value, str):
            raise InputError(file, _fmt(path), f"expected a string, got {value!r}")
        return


def _shape_of(value) -> tuple:
    if isinstance(value, list):
        if value and all(isinstance(v, list) for v in value):
            inner = {len(v) for v in value}
            return (len(value), inner.pop()) if len(inner) == 1 else (len(value), -1)
        return (len(value),)
    return ()


def _check_constraints(obj, path: str, file) -> None:
    """Check ``field(metadata=...)`` constraints on a converted dataclass, recursively."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        sub = f"{path}.{f.name}" if path else f.name
        meta = f.metadata
        if "shape" in meta and value is not None:
            shapes = meta["shape"]
            shapes = shapes if isinstance(shapes[0], tuple | list) else (tuple(shapes),)
            got = _shape_of(value)
            if got not in [tuple(s) for s in shapes] and not (meta.get("scalar_ok") and got == ()):
                want = " or ".join("x".join(str(d) for d in s) for s in shapes)
                if meta.get("scalar_ok"):
                    want = "a scalar or " + want
                raise InputError(file, sub, f"expected shape {want}, got {_describe_shape(got)}")
        if "choices" in meta and value not in meta["choices"]:
            raise InputError(file, sub, f"must be one of {list(meta['choices'])}, got {value!r}")
        nums = _flatten_numbers(value)
        for x in nums:
            if not math.isfinite(x):
                raise InputError(file, sub, f"must be finite, got {x!r}")
            if meta.get("positive") and not x > 0:
                raise InputError(file, sub, f"must be > 0, got {x!r}")
            if meta.get("nonnegative") and not x >= 0:
                raise InputError(file, sub, f"must be >= 0, got {x!r}")
            if "min" in meta and x < meta["min"]:
                raise InputError(file, sub, f"must be >= {meta['min']}, got {x!r}")
            if "max" in meta and x > meta["max"]:
                raise InputError(file, sub, f"must be <= {meta['max']}, got {x!r}")
        if dataclasses.is_dataclass(value):
            _check_constraints(value, sub, file)
        elif isinstance(value, list):
            for k, item in enumerate(value):
                if dataclasses.is_dataclass(item):
                    _check_constraints(item, f"{sub}[{k}]", file)
        elif isinstance(value, dict):
            for k, item in value.items():
                if dataclasses.is_dataclass(item):
                    _check_constraints(item, f"{sub}.{k}", file)


def _describe_shape(shape: tuple) -> str:
    return "a scalar" if shape == () else "x".join(str(d) for d in shape)


def _flatten_numbers(value) -> list[float]:
    if isinstance(value, bool):
        return []
    if isinstance(value, int | float):
        return [float(value)]
    if isinstance(value, list):
        out: list[float] = []
        for v in value:
            if isinstance(v, list) or (isinstance(v, int | float) and not isinstance(v, bool)):
                out.extend(_flatten_numbers(v))
        return out
    return []


class _StrictSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects a key given twice in one mapping (``<<`` merges may still
    be overridden, as YAML intends)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # an unhashable key: SafeLoader reports it below
                continue
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping",
                    node.start_mark,
                    f"duplicate key {key!r}",
                    key_node.start_mark,
                )
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file safely; a missing file or malformed YAML gives a one-line InputError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise InputError(path, None, f"cannot read file ({e.strerror or e})") from None
    except UnicodeDecodeError as e:
        raise InputError(path, None, f"not UTF-8 text (byte {e.start})") from None
    try:
        return yaml.load(text, Loader=_StrictSafeLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e)
        raise InputError(path, None, f"malformed YAML{where}: {problem}") from None


def from_data(data: Any, schema: type[T], file: str | Path, path: str = "") -> T:
    """Convert already-parsed YAML ``data`` into ``schema``, validating as described above."""
    if data is None:
        data = {}
    _check_raw(data, schema, path, file)
    try:
        obj = yaml_load_typed(
            schema=schema, data=yaml.safe_dump(data), allow_schema_with_no_yaml=True
        )
    except Exception as e:  # Drake's loader: should not happen after _check_raw
        raise InputError(file, _fmt(path), str(e)) from None
    _check_constraints(obj, path, file)
    return obj


def load_yaml_dataclass(path: str | Path, schema: type[T], child_name: str | None = None) -> T:
    """Load ``path`` (optionally its top-level key ``child_name``) as a ``schema`` dataclass."""
    data = read_yaml(path)
    prefix = ""
    if child_name is not None:
        if not isinstance(data, dict) or child_name not in data:
            raise InputError(path, child_name, "missing required top-level key")
        data = data[child_name]
        prefix = child_name
    return from_data(data, schema, path, prefix)
