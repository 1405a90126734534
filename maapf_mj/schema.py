"""The scenario schema engine: a TOML table becomes a keyword-only frozen dataclass
(:func:`from_table`), its keys exactly the dataclass's fields and each value checked against the
field's type (:func:`coerce`), so an unknown key, a wrong type or a value the dataclass rejects
is a :class:`~maapf_mj.errors.ScenarioError` naming the file, the section and the key. The
sections themselves are in :mod:`maapf_mj.scenario`."""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, Literal

from maapf_mj.errors import MaapfError, ScenarioError


def from_table(cls: type, table: Any, where: str) -> Any:
    """Instantiate the frozen dataclass ``cls`` from a TOML table, checking keys and types."""
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where} must be a table")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    kwargs = {}
    for key, value in table.items():
        if key not in fields:
            raise ScenarioError(f"{where}: unknown key '{key}' (expected one of: "
                                f"{', '.join(fields)})")
        kwargs[key] = coerce(hints[key], value, f"{where} {key}")
    missing = [n for n, f in fields.items() if n not in kwargs
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        raise ScenarioError(f"{where}: missing required key '{missing[0]}'")
    try:
        return cls(**kwargs)
    except (ValueError, TypeError, MaapfError) as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def coerce(tp: Any, value: Any, where: str) -> Any:
    """``value`` from TOML as type ``tp`` (numbers finite, tuples of the right length, Literal
    members, nested dataclasses as tables); a mismatch is a ScenarioError naming ``where``."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        return coerce(inner[0], value, where)
    if origin is Literal:
        if value not in args:
            raise ScenarioError(f"{where}: expected one of {', '.join(map(repr, args))}, got {value!r}")
        return value
    if dataclasses.is_dataclass(tp):
        return from_table(tp, value, where)
    if origin is tuple:
        if not isinstance(value, list):
            raise ScenarioError(f"{where}: expected a list, got {value!r}")
        elem = args[0] if len(args) == 2 and args[1] is Ellipsis else None
        if elem is None and len(args) != len(value):
            raise ScenarioError(f"{where}: expected {len(args)} values, got {len(value)}")
        return tuple(coerce(elem or a, v, where) for a, v in zip(args if elem is None else [elem] * len(value), value))
    if origin in (Mapping, dict) or tp is Mapping:
        if not isinstance(value, Mapping):
            raise ScenarioError(f"{where}: expected a table")
        return dict(value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{where}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ScenarioError(f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{where}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{where}: expected a string, got {value!r}")
        return value
    raise TypeError(f"scenario schema has an unsupported type {tp!r} at {where}")


def point(value: Any, where: str) -> tuple[float, float]:
    """An ``[x, y]`` pair of finite numbers."""
    return coerce(tuple[float, float], value, where)


def list_of_tables(value: Any, where: str) -> list[Mapping[str, Any]]:
    """An array of tables (``[[movers]]``)."""
    if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        raise ScenarioError(f"{where} must be an array of tables ([[movers]])")
    return value
