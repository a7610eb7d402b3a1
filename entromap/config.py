"""Dataclass configuration read from TOML-like dicts and dumped back whole.

``from_dict(cls, data, where)`` builds a (nested) dataclass from a mapping: a
ValueError lists every unknown key of the whole tree at once (each with the
closest known one, if any), or names the key whose value has the wrong type;
``to_dict(obj)`` is its inverse, ready for ``tomli_w``.
"""
from __future__ import annotations

import dataclasses
import types
import typing

import numpy as np

from entromap.validate import did_you_mean


def to_dict(obj) -> dict:
    """Every field of a (nested) dataclass, as plain TOML-serialisable values (None dropped)."""
    out = {}
    for f in dataclasses.fields(obj):
        if not f.init or f.name.startswith("_"):
            continue
        val = getattr(obj, f.name)
        if dataclasses.is_dataclass(val):
            val = to_dict(val)
        elif isinstance(val, (list, tuple)):
            val = [to_dict(v) if dataclasses.is_dataclass(v) else _plain(v) for v in val]
        else:
            val = _plain(val)
        if val is not None:
            out[f.name] = val
    return out


def from_dict(cls, data, where: str):
    """Build dataclass ``cls`` from ``data``; ``where`` names the source in errors (file and table)."""
    unknown = unknown_keys(cls, data)
    if unknown:
        raise ValueError(f"{where}: unknown key{'s' if len(unknown) > 1 else ''} {'; '.join(unknown)}")
    return _build(cls, data, where)


def unknown_keys(cls, data, prefix: str = "") -> list[str]:
    """Every key of ``data`` and its nested tables that dataclass ``cls`` has no field for, as
    ``"table.key"`` with the closest field's name, or the table's fields where none is close."""
    if not isinstance(data, dict):
        return []
    hints = typing.get_type_hints(cls)
    fields = _fields(cls)
    out = []
    for key, value in data.items():
        if key not in fields:
            table = prefix.rstrip(".") or "the top table"
            hint = did_you_mean(key, fields) or f" ({table} has {', '.join(sorted(fields))})"
            out.append(f"{prefix}{key}{hint}")
            continue
        tp = _unwrap(hints[key])
        if dataclasses.is_dataclass(tp):
            out += unknown_keys(tp, value, f"{prefix}{key}.")
        elif typing.get_origin(tp) in (list, tuple) and isinstance(value, list):
            item = _unwrap((typing.get_args(tp) or (typing.Any,))[0])
            if dataclasses.is_dataclass(item):
                for i, v in enumerate(value):
                    out += unknown_keys(item, v, f"{prefix}{key}[{i}].")
    return out


def _fields(cls) -> dict:
    return {f.name: f for f in dataclasses.fields(cls) if f.init and not f.name.startswith("_")}


def _unwrap(tp):
    """``X`` of ``X | None``."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return next(a for a in typing.get_args(tp) if a is not type(None))
    return tp


def _build(cls, data, where: str):
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected a table, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    kwargs = {name: _convert(hints[name], value, f"{where}.{name}") for name, value in data.items()}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def _convert(tp, value, where):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(args[0], value, where)
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, where)
    if origin in (list, tuple):
        (item,) = typing.get_args(tp)[:1] or (typing.Any,)
        if not isinstance(value, list):
            raise ValueError(f"{where}: expected a list, got {value!r}")
        items = [_convert(item, v, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ValueError(f"{where}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ValueError(f"{where}: expected a string, got {value!r}")
        return value
    return value


def _plain(val):
    if isinstance(val, np.ndarray):
        return val.tolist()
    if isinstance(val, np.generic):
        return val.item()
    return val
