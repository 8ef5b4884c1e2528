"""Parameters as a schema: YAML files in the ROS 2 ``ros__parameters`` layout loaded into frozen dataclasses.

A parameter set is a frozen dataclass whose fields are declared with :func:`param` (unit, bounds,
one-line description). Nested dataclasses give dotted ROS parameter names (``lugre.sigma0``), as
a nested mapping in YAML does for ``ros2 run ... --params-file``. Loading checks every key and
value and raises :class:`~msgs_bridge.errors.ParameterError` naming the parameter and what was
expected. This module imports no middleware: models and control laws use it too.
"""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml

from msgs_bridge.errors import ParameterError

T = TypeVar("T")


# libyaml's parser where PyYAML was built with it: 9x faster on the packages' 40 parameter files (31 against
# 290 ms, the same documents), which a drawn scenario reads on every reset; the resolvers below stay Python.
_SafeLoader: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Yaml12FloatLoader(_SafeLoader):  # type: ignore[misc, valid-type]
    """PyYAML's safe loader, but reading ``5e-7`` and ``1e5`` as floats as YAML 1.2 (and rcl) do.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent, so ``5e-7`` would
    silently become a string; physical parameters are full of such numbers.
    """


_Yaml12FloatLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))

# launch_ros (Jazzy) writes the parameter files it hands to nodes with ``yaml.dump``, so a list
# parameter appears as ``!!python/tuple [...]``; rcl reads it as a plain sequence, and so do we.
_Yaml12FloatLoader.add_constructor("tag:yaml.org,2002:python/tuple",
                                   lambda loader, node: loader.construct_sequence(node, deep=True))

_SCALARS = (float, int, bool, str)


def param(
    default: Any = dataclasses.MISSING,
    *,
    unit: str = "",
    doc: str = "",
    low: float | None = None,
    high: float | None = None,
    choices: tuple[str, ...] | None = None,
    low_exclusive: bool = False,
) -> Any:
    """Declare a parameter field with its unit, bounds (inclusive unless ``low_exclusive``) and description."""
    meta = {"unit": unit, "doc": doc, "low": low, "high": high, "choices": choices,
            "low_exclusive": low_exclusive}
    if isinstance(default, (list, tuple)):
        frozen = tuple(default)
        return dataclasses.field(default_factory=lambda: frozen, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)



def positive(unit: str, doc: str) -> Any:
    """A required :func:`param` that must be > 0."""
    return param(unit=unit, doc=doc, low=0.0, low_exclusive=True)

def node_parameters(document: Mapping[str, Any], node_name: str) -> dict[str, Any]:
    """Merge the ``ros__parameters`` of the ``/**`` wildcard and of ``node_name`` (with or without a leading ``/``)."""
    merged: dict[str, Any] = {}
    for key in ("/**", node_name.lstrip("/"), "/" + node_name.lstrip("/")):
        section = document.get(key)
        if section is None:
            continue
        if not isinstance(section, Mapping) or "ros__parameters" not in section:
            raise ParameterError(f"section '{key}' has no 'ros__parameters' mapping")
        merged = _deep_merge(merged, section["ros__parameters"] or {})
    return merged


def parse_yaml(text: str, what: str = "the YAML text") -> Any:
    """Parse YAML text with YAML 1.2 floats (``1e5``), as :func:`read_yaml` does for files.

    Malformed YAML is a ParameterError naming ``what`` (e.g. ``--plant-overrides``) and where it fails.
    """
    try:
        return yaml.load(text, Loader=_Yaml12FloatLoader)
    except yaml.YAMLError as exc:
        raise ParameterError(f"{what} is not valid YAML: {yaml_problem(exc)} in {text!r}") from None


def yaml_problem(exc: yaml.YAMLError) -> str:
    """What PyYAML found wrong and where (1-based line and column), in one line."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    return f"{problem} at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else problem


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML file into a mapping, with an error that names the file."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"parameter file '{path}' does not exist")
    try:
        document = yaml.load(path.read_text(), Loader=_Yaml12FloatLoader)
    except yaml.YAMLError as exc:
        raise ParameterError(f"parameter file '{path}' is not valid YAML: {yaml_problem(exc)}") from exc
    if not isinstance(document, dict):
        raise ParameterError(f"parameter file '{path}' must hold a mapping at the top level")
    return document


def load_parameters(
    cls: type[T],
    path: str | Path,
    node_name: str,
    *,
    overrides: Mapping[str, Any] | None = None,
) -> T:
    """Load ``cls`` from the node's section of a ROS 2 parameter file, then apply dotted-name ``overrides``."""
    values = node_parameters(read_yaml(path), node_name)
    if overrides:
        values = _deep_merge(values, unflatten(overrides))
    try:
        return from_mapping(cls, values)
    except ParameterError as exc:
        raise ParameterError(f"{path} [{node_name}]: {exc}") from None


def from_mapping(cls: type[T], values: Mapping[str, Any], prefix: str = "") -> T:
    """Build the frozen dataclass ``cls`` from a nested mapping, validating every field."""
    if not isinstance(values, Mapping):
        raise ParameterError(f"'{prefix.rstrip('.') or cls.__name__}' must be a mapping, got {values!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ParameterError(
            f"unknown parameter '{prefix}{unknown[0]}' (expected one of: {', '.join(sorted(fields))})")
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for name, field in fields.items():
        full = prefix + name
        if name in values:
            kwargs[name] = _convert(hints[name], values[name], full, field.metadata)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            if dataclasses.is_dataclass(hints[name]):
                kwargs[name] = from_mapping(hints[name], {}, full + ".")
            else:
                raise ParameterError(f"parameter '{full}' is missing ({_describe(hints[name], field.metadata)})")
    return cls(**kwargs)


def flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    """Dotted ROS parameter names and values of a parameter dataclass (tuples become lists)."""
    flat: dict[str, Any] = {}
    for field in dataclasses.fields(obj):
        value = getattr(obj, field.name)
        if dataclasses.is_dataclass(value):
            flat.update(flatten(value, prefix + field.name + "."))
        else:
            flat[prefix + field.name] = list(value) if isinstance(value, tuple) else value
    return flat


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Turn dotted names (``lugre.sigma0``) into a nested mapping."""
    nested: dict[str, Any] = {}
    for key, value in flat.items():
        node = nested
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return nested


def describe(cls: type) -> list[tuple[str, str, str, str]]:
    """(name, type and bounds, unit, description) for every parameter of ``cls``, for docs and ``--help``."""
    rows: list[tuple[str, str, str, str]] = []
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        kind = hints[field.name]
        if dataclasses.is_dataclass(kind):
            rows += [(f"{field.name}.{n}", t, u, d) for n, t, u, d in describe(kind)]  # type: ignore[arg-type]
        else:
            rows.append((field.name, _describe(kind, field.metadata), field.metadata.get("unit", ""),
                         field.metadata.get("doc", "")))
    return rows


def _deep_merge(base: Mapping[str, Any], extra: Mapping[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in extra.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _convert(kind: Any, value: Any, name: str, meta: Mapping[str, Any]) -> Any:
    if dataclasses.is_dataclass(kind):
        return from_mapping(kind, value, name + ".")
    origin = typing.get_origin(kind)
    if origin is tuple:
        (item_kind, *_rest) = typing.get_args(kind)
        if not isinstance(value, (list, tuple)):
            raise ParameterError(f"parameter '{name}' must be a list of {item_kind.__name__}, got {value!r}")
        return tuple(_convert(item_kind, item, f"{name}[{i}]", meta) for i, item in enumerate(value))
    if origin is typing.Literal:
        choices = typing.get_args(kind)
        if value not in choices:
            raise ParameterError(f"parameter '{name}' must be one of {list(choices)}, got {value!r}")
        return value
    if kind not in _SCALARS:
        raise ParameterError(f"parameter '{name}' has an unsupported declared type {kind!r}")
    return _check_bounds(_coerce_scalar(kind, value, name), name, meta)


def _coerce_scalar(kind: type, value: Any, name: str) -> Any:
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f"parameter '{name}' must be a finite number, got {value!r}")
        return value
    if isinstance(value, kind) and not (kind is int and isinstance(value, bool)):
        return value
    raise ParameterError(f"parameter '{name}' must be {kind.__name__}, got {type(value).__name__} {value!r}")


def _check_bounds(value: Any, name: str, meta: Mapping[str, Any]) -> Any:
    low, high, choices = meta.get("low"), meta.get("high"), meta.get("choices")
    below = low is not None and (value <= low if meta.get("low_exclusive") else value < low)
    if below or (high is not None and value > high):
        raise ParameterError(f"parameter '{name}' = {value!r} is out of range ({_bounds_text(meta)})")
    if choices is not None and value not in choices:
        raise ParameterError(f"parameter '{name}' must be one of {list(choices)}, got {value!r}")
    return value


def _bounds_text(meta: Mapping[str, Any]) -> str:
    low, high = meta.get("low"), meta.get("high")
    left = "(" if meta.get("low_exclusive") else "["
    return f"{left}{'-inf' if low is None else low}, {'inf' if high is None else high}]"


def _describe(kind: Any, meta: Mapping[str, Any]) -> str:
    name = getattr(kind, "__name__", str(kind))
    if meta.get("low") is not None or meta.get("high") is not None:
        return f"{name} in {_bounds_text(meta)}"
    return name
