"""Checks of the numbers the Python layer hands on, shared so that every entry point refuses a bad
value the same way: a ``jndmesh.InputError`` naming the argument, never numpy's or pybind11's TypeError,
ValueError or OverflowError from deeper down (issue #20's audit of every numeric argument)."""

from __future__ import annotations

import math
import numbers
from typing import Optional

import numpy as np

from . import _core


def real(name: str, value, lo: Optional[float] = None, hi: Optional[float] = None, *, lo_open: bool = False) -> float:
    """``value`` as a finite float in [lo, hi] ((lo, hi] with ``lo_open``), or InputError. Bools and
    strings are not numbers; an int too large for a float is out of range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _core.InputError(f"{name} must be a number, got {value!r}")
    try:
        x = float(value)
    except (OverflowError, ValueError):
        raise _core.InputError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise _core.InputError(f"{name} must be a finite number, got {value!r}")
    below = lo is not None and (x <= lo if lo_open else x < lo)
    if below or (hi is not None and x > hi):
        span = f"{'(' if lo_open else '['}{'-inf' if lo is None else format(lo, 'g')}, {'inf' if hi is None else format(hi, 'g')}]"
        raise _core.InputError(f"{name} must be in {span}, got {value!r}")
    return x


def integer(name: str, value, lo: int, hi: int) -> int:
    """``value`` as an int in [lo, hi], or InputError (bools, floats, even integral ones, and strings
    are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise _core.InputError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise _core.InputError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return v


def seed(value) -> int:
    """A seed for ``numpy.random.default_rng``: an integer in [0, 2**63)."""
    return integer("seed", value, 0, 2**63 - 1)


__all__ = ["integer", "real", "seed"]
