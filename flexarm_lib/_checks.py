"""One place for the input checks every entry point goes through: a finite number in its range,
an integer in its range, and the memory a piece of work will need, refused before it allocates."""
from __future__ import annotations

import math
import numbers
import os

from .exceptions import FlexarmError, SizeError

__all__ = ["DEFAULT_MEMORY_LIMIT", "finite_number", "integer", "memory_limit",
           "check_memory"]

#: default memory budget of one run or sweep [bytes]; FLEXARM_MEMORY_LIMIT_GB overrides it
DEFAULT_MEMORY_LIMIT = 1e9


def finite_number(name: str, value, error: type[Exception] = FlexarmError, *, positive: bool = False,
                  nonnegative: bool = False, where: str = "", lo: float | None = None,
                  hi: float | None = None, unit: str = "") -> float:
    """``float(value)``, or ``error`` naming the parameter and its allowed range.

    Only real numbers are accepted: booleans (``True`` is not a length) and strings (``'0.5'``
    is a typing slip, not a torque) are refused. ``where`` prefixes the message (a file);
    ``lo``/``hi`` bound the value (inclusive), ``unit`` is named in the message.
    """
    prefix = f"{where}: " if where else ""
    u = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{prefix}'{name}' must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise error(f"{prefix}'{name}' must be finite, got {value!r}")
    if positive and v <= 0:
        raise error(f"{prefix}'{name}' must be > 0{u}, got {v!r}")
    if nonnegative and v < 0:
        raise error(f"{prefix}'{name}' must be >= 0{u}, got {v!r}")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise error(f"{prefix}'{name}' must be in [{lo:g}, {hi:g}]{u}, got {v!r}"
                    if lo is not None and hi is not None else
                    f"{prefix}'{name}' must be {'>=' if lo is not None else '<='} "
                    f"{lo if lo is not None else hi:g}{u}, got {v!r}")
    return v


def integer(name: str, value, lo: int, hi: int, error: type[Exception] = FlexarmError) -> int:
    """``int(value)`` for an integer in [lo, hi] (numpy integers included, bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"'{name}' must be an integer in {lo}..{hi}, got {value!r}")
    if not lo <= int(value) <= hi:
        raise error(f"'{name}' must be an integer in {lo}..{hi}, got {value!r}")
    return int(value)


def memory_limit() -> float:
    """The memory budget [bytes] of one run or sweep: 1 GB, or FLEXARM_MEMORY_LIMIT_GB."""
    raw = os.environ.get("FLEXARM_MEMORY_LIMIT_GB")
    if raw is None:
        return DEFAULT_MEMORY_LIMIT
    try:
        return float(raw) * 1e9
    except ValueError:
        raise SizeError(f"FLEXARM_MEMORY_LIMIT_GB must be a number of gigabytes, got {raw!r}") from None


def check_memory(needed: float, what: str, knobs: str) -> None:
    """Refuse work whose arrays would exceed the memory budget, before allocating them."""
    limit = memory_limit()
    if needed > limit:
        raise SizeError(
            f"{what} would need about {needed / 1e9:.2g} GB, more than the {limit / 1e9:.3g} GB "
            f"allowed: {knobs}. (Raise the limit with the environment variable "
            f"FLEXARM_MEMORY_LIMIT_GB if this machine has the memory.)")
