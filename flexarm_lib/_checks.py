"""One place for the "a finite number in its range" check that every input goes through."""
from __future__ import annotations

import math


def finite_number(name: str, value, error: type[Exception] = ValueError, *, positive: bool = False,
                  nonnegative: bool = False, where: str = "") -> float:
    """``float(value)``, or ``error`` naming the parameter and its allowed range.

    Booleans are refused (``True`` is not a length); ``where`` prefixes the message (a file).
    """
    prefix = f"{where}: " if where else ""
    if isinstance(value, bool):
        raise error(f"{prefix}'{name}' must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{prefix}'{name}' must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise error(f"{prefix}'{name}' must be finite, got {value!r}")
    if positive and v <= 0:
        raise error(f"{prefix}'{name}' must be > 0, got {v!r}")
    if nonnegative and v < 0:
        raise error(f"{prefix}'{name}' must be >= 0, got {v!r}")
    return v
