"""A YAML mapping checked key by key against a schema ({key: (kind, required)}): an unknown or
mistyped key is an InputError naming it and the closest valid key; values are checked and converted
by kind (number, int, str, bool, path, paths, box, range, point, points; relative paths relative to
the file)."""

from __future__ import annotations

import difflib
import math
from collections.abc import Collection, Iterable
from pathlib import Path
from typing import Any

from garrt_enc.errors import InputError

POINT = {"lat": ("number", True), "lon": ("number", True)}


def closest(key: str, valid: Collection[str]) -> str:
    match = difflib.get_close_matches(key, sorted(valid), n=1, cutoff=0.0)
    return f"; did you mean '{match[0]}'?" if match else ""


def check_keys(
    mapping: Any, allowed: Collection[str], required: Iterable[str], where: str, file: Path
) -> None:
    if not isinstance(mapping, dict):
        raise InputError(f"{file}: '{where}' must be a mapping, got {type(mapping).__name__}")
    for key in mapping:
        if key not in allowed:
            name = str(key) if str(key).isprintable() else repr(key)  # the message stays on one line
            raise InputError(f"{file}: unknown key '{where}.{name}'{closest(str(key), allowed)}")
    for key in required:
        if key not in mapping:
            raise InputError(f"{file}: missing key '{where}.{key}'")


def number(value: Any, where: str, file: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{file}: '{where}' must be a finite number, got {value!r}")
    return float(value)


def converted(kind: str, value: Any, where: str, file: Path) -> Any:
    """A value checked and converted by its kind."""
    if kind == "number":
        return number(value, where, file)
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{file}: '{where}' must be an integer, got {value!r}")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise InputError(f"{file}: '{where}' must be a string, got {value!r}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{file}: '{where}' must be true or false, got {value!r}")
        return value
    if kind == "path":
        return converted("paths", [value], where, file)[0]
    if kind == "paths":
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise InputError(f"{file}: '{where}' must be a non-empty list of file paths, got {value!r}")
        return [(file.parent / v).resolve() if not Path(v).is_absolute() else Path(v) for v in value]
    if kind == "points":
        if not isinstance(value, list) or not value:
            raise InputError(f"{file}: '{where}' must be a non-empty list of {{lat, lon}}, got {value!r}")
        return tuple(point(p, f"{where}[{i}]", file) for i, p in enumerate(value))
    if kind in ("box", "range"):
        size = 4 if kind == "box" else 2
        if not isinstance(value, list) or len(value) != size:
            raise InputError(f"{file}: '{where}' must be a list of {size} numbers, got {value!r}")
        return tuple(number(v, f"{where}[{i}]", file) for i, v in enumerate(value))
    raise AssertionError(kind)


def section(raw: Any, schema: dict, where: str, file: Path) -> dict:
    """A mapping checked against its schema, values converted."""
    check_keys(raw, schema, [k for k, (_, req) in schema.items() if req], where, file)
    return {key: converted(schema[key][0], value, f"{where}.{key}", file) for key, value in raw.items()}


def point(values: Any, where: str, file: Path) -> tuple[float, float]:
    checked = section(values, POINT, where, file)
    if not (-90.0 <= checked["lat"] <= 90.0 and -180.0 <= checked["lon"] <= 180.0):
        raise InputError(f"{file}: '{where}' out of range: {checked}")
    return checked["lat"], checked["lon"]
