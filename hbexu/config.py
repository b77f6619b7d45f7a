"""Validated configuration sections: plain mappings (TOML, dicts) into frozen dataclasses."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, TypeVar

from hbexu.errors import HbexuInputError

T = TypeVar("T")


def section_from_mapping(cls: type[T], data: Mapping[str, Any] | None, path: str) -> T:
    """Build the dataclass ``cls`` from ``data``; unknown keys and wrongly typed values are errors naming
    ``path.key``. Missing keys take the dataclass defaults; ranges are checked by ``cls`` itself."""
    if data is not None and not isinstance(data, Mapping):
        raise HbexuInputError(f"{path} must be a table (section) of keys, got {data!r}")
    data = dict(data or {})
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise HbexuInputError(f"unknown key(s) {[f'{path}.{k}' for k in unknown]}; allowed: "
                              f"{[f'{path}.{k}' for k in fields]}")
    values = {}
    for key, value in data.items():
        default = fields[key].default
        expected = type(default) if default is not dataclasses.MISSING else None
        if default is None:  # an optional number: None takes the value from elsewhere (the field says where)
            expected = float
            if value is None:
                values[key] = value
                continue
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if expected is not None and not isinstance(value, expected):
            raise HbexuInputError(f"{path}.{key} must be a {expected.__name__}, got {value!r}")
        values[key] = value
    try:
        return cls(**values)
    except HbexuInputError as error:
        raise HbexuInputError(f"{path}: {error}") from None


def check_tables(data: Any, sections: Any, path: str = "configuration") -> None:
    """Raise unless ``data`` is a mapping whose entries named in ``sections`` are mappings (TOML tables)."""
    if not isinstance(data, Mapping):
        raise HbexuInputError(f"{path} must be a table of sections {list(sections)}, got {data!r}")
    for name in sections:
        if name in data and not isinstance(data[name], Mapping):
            raise HbexuInputError(f"{name} must be a table (write [{name}] and its keys below it), got "
                                  f"{name} = {data[name]!r}")


def check_count(value: Any, label: str, minimum: int = 1) -> int:
    """Raise unless ``value`` is an integer (not a bool) >= ``minimum``; returns it."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise HbexuInputError(f"{label} must be an integer >= {minimum}, got {value!r}")
    return value


def check_range(value: float, low: float, high: float, label: str, unit: str = "") -> None:
    """Raise unless ``low <= value <= high`` (and finite)."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise HbexuInputError(f"{label} must be in [{low:g}, {high:g}]{' ' + unit if unit else ''}, got {value!r}")


def check_choice(value: str, choices: tuple[str, ...], label: str) -> None:
    """Raise unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise HbexuInputError(f"{label} must be one of {list(choices)}, got {value!r}")
