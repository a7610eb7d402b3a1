"""One validation layer, as scikit-learn's ``utils.validation``: each check names the field or
argument it checks; a bad value raises a ValueError, a wrong type (:func:`check_instance`) a
TypeError.

``where`` is the owner and field as the user sees it (``"AgentParams.max_range_m"``),
so every dataclass's ``__post_init__`` reads as a list of one-line rules.
"""
from __future__ import annotations

import difflib
import math

import numpy as np


def is_real(val) -> bool:
    """A finite int or float (numpy scalars included), not a bool."""
    return (not isinstance(val, (bool, np.bool_)) and isinstance(val, (int, float, np.integer, np.floating))
            and math.isfinite(val))


def number(where: str, val, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """A finite number within the given (closed unless ``*_open``) limits, returned as a float."""
    ok = is_real(val)
    if ok and lo is not None:
        ok = val > lo if lo_open else val >= lo
    if ok and hi is not None:
        ok = val < hi if hi_open else val <= hi
    if not ok:
        raise ValueError(f"{where} must be {_describe('a finite number', lo, hi, lo_open, hi_open)}, got {val!r}")
    return float(val)


def positive(where: str, val) -> float:
    return number(where, val, lo=0, lo_open=True)


def non_negative(where: str, val) -> float:
    return number(where, val, lo=0)


def integer(where: str, val, lo: int | None = None, hi: int | None = None) -> int:
    """An int (not a bool) within the closed limits, returned as an int."""
    ok = not isinstance(val, (bool, np.bool_)) and isinstance(val, (int, np.integer))
    if ok and ((lo is not None and val < lo) or (hi is not None and val > hi)):
        ok = False
    if not ok:
        raise ValueError(f"{where} must be {_describe('an integer', lo, hi, False, False)}, got {val!r}")
    return int(val)


def one_of(where: str, val, choices) -> None:
    """One of the names in ``choices`` (a module's tuple of the allowed values, or a registry)."""
    if not isinstance(val, str) or val not in choices:
        raise ValueError(f"{where} must be one of {', '.join(choices)}, got {val!r}{did_you_mean(val, choices)}")


def did_you_mean(word, names) -> str:
    """``" (did you mean 'x'?)"`` naming the closest of ``names`` to a mistyped ``word``, or ``""``
    when none is close (difflib's ratio of at least 0.6)."""
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, list(names), n=2)
    if not close:
        return ""
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)"


def flag(where: str, val) -> None:
    """A bool (numpy's included): not 0/1 or a string."""
    if not isinstance(val, (bool, np.bool_)):
        raise ValueError(f"{where} must be a bool, got {val!r}")


def check_instance(where: str, val, types):
    """``val`` if it is an instance of ``types`` (a class or a tuple of them), else a TypeError."""
    if not isinstance(val, types):
        names = " or ".join(t.__name__ for t in (types if isinstance(types, tuple) else (types,)))
        raise TypeError(f"{where} must be an instance of {names}, got {type(val).__name__}")
    return val


def check_array(where: str, val, shape: tuple[int | None, ...]) -> np.ndarray:
    """A numeric array of finite values and the given ``shape`` (``None``: any length on that axis),
    returned as float64."""
    arr = np.asarray(val)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise ValueError(f"{where} must be a numeric array, got dtype {arr.dtype}")
    if arr.ndim != len(shape) or any(n is not None and m != n for m, n in zip(arr.shape, shape)):
        wanted = "(" + ", ".join("N" if n is None else str(n) for n in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ValueError(f"{where} must have shape {wanted}, got {arr.shape}")
    arr = arr.astype(np.float64, copy=False)
    finite = np.isfinite(arr)
    if not finite.all():
        if arr.ndim == 2:
            raise ValueError(f"{where} has {int((~finite.all(axis=1)).sum())} row(s) with NaN or inf")
        raise ValueError(f"{where} must be finite, got {arr.tolist()}")
    return arr


def _describe(kind: str, lo, hi, lo_open: bool, hi_open: bool) -> str:
    if lo is not None and hi is not None:
        return f"{kind} in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{kind} {'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        return f"{kind} {'<' if hi_open else '<='} {hi:g}"
    return kind


def shorten(value, limit: int = 120) -> str:
    """``str(value)``, its middle cut out past ``limit`` characters, for messages that echo user input
    (a 10 000-character name must not fill the screen)."""
    text = str(value)
    if len(text) <= limit:
        return text
    keep = limit - 20
    return f"{text[:keep]}...({len(text) - keep - 15} more)...{text[-15:]}"
