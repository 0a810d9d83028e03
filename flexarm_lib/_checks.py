"""One place for the input checks every entry point goes through: a finite number in its range,
an integer in its range, and the memory a piece of work will need, refused before it allocates."""
from __future__ import annotations

import math
import numbers
import os

from .exceptions import FlexarmError, SizeError

__all__ = ["DEFAULT_MEMORY_LIMIT", "DEFAULT_TIME_LIMIT_S", "finite_number", "integer", "memory_limit",
           "real_array", "choice", "instance", "freeze_arrays", "check_memory", "time_limit",
           "check_time", "record_cost", "seconds_per_case_step"]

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


def _positive_env(name: str, default: float, unit: str, example: str) -> float:
    """A budget from the environment variable ``name`` (a positive, finite number), or ``default``.
    Anything else is refused: NaN, inf, 0 or a negative would switch every check off (or refuse
    everything)."""
    raw = os.environ.get(name)
    if raw is None:
        return default
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise SizeError(f"the environment variable {name} must be a positive, finite number of "
                        f"{unit} (e.g. {example}), got {raw!r}; unset it for the default {default:g}")
    return value


def memory_limit() -> float:
    """The memory budget [bytes] of one run or sweep: 1 GB, or FLEXARM_MEMORY_LIMIT_GB."""
    return 1e9 * _positive_env("FLEXARM_MEMORY_LIMIT_GB", DEFAULT_MEMORY_LIMIT / 1e9, "gigabytes", "4")


def check_memory(needed: float, what: str, knobs: str) -> None:
    """Refuse work whose arrays would exceed the memory budget, before allocating them."""
    limit = memory_limit()
    if needed > limit:
        raise SizeError(
            f"{what} would need about {needed / 1e9:.2g} GB, more than the {limit / 1e9:.3g} GB "
            f"allowed: {knobs}. (Raise the limit with the environment variable "
            f"FLEXARM_MEMORY_LIMIT_GB if this machine has the memory.)")


#: the default time budget of one batch [s]: a few minutes, FLEXARM_TIME_LIMIT_S to change it
DEFAULT_TIME_LIMIT_S = 300.0
#: seconds per case-step (one case advanced by one sampling period) of a batch: the prior is
#: benchmarks/bench.py's 32 x 32 map on an idle 2-core machine (about 370 ns), rounded up; each
#: batch of this session that runs long enough to time replaces it by what it took here
_SECONDS_PER_CASE_STEP = {"batch": 4e-7}


def time_limit() -> float:
    """The time budget [s] of one batch: :data:`DEFAULT_TIME_LIMIT_S`, or FLEXARM_TIME_LIMIT_S."""
    return _positive_env("FLEXARM_TIME_LIMIT_S", DEFAULT_TIME_LIMIT_S, "seconds", "600")


def seconds_per_case_step(kind: str = "batch") -> float:
    """The cost of one case-step [s]: measured in this session, or the benchmark's prior."""
    return _SECONDS_PER_CASE_STEP[kind]


def record_cost(kind: str, seconds: float, case_steps: float) -> None:
    """Remember what ``case_steps`` case-steps took (runs shorter than 0.5 s are not timed)."""
    if seconds >= 0.5 and case_steps > 0:
        _SECONDS_PER_CASE_STEP[kind] = seconds / case_steps


def check_time(case_steps: float, what: str, knobs: str, allow_long: bool, kind: str = "batch") -> float:
    """Refuse work estimated above the time budget, before it starts; return the estimate [s].

    The estimate is ``case_steps`` times :func:`seconds_per_case_step`. ``allow_long=True``
    runs it anyway (long work shows a progress bar)."""
    if not isinstance(allow_long, bool):
        raise SizeError(f"allow_long must be True or False, got {allow_long!r}")
    estimate = float(case_steps) * seconds_per_case_step(kind)
    limit = time_limit()
    if estimate > limit and not allow_long:
        raise SizeError(
            f"{what} would take about {estimate / 60:.3g} min ({case_steps:.3g} case-steps at "
            f"{1e9 * seconds_per_case_step(kind):.0f} ns each on this machine), more than the "
            f"{limit:g} s allowed: {knobs}. Pass allow_long=True to run it anyway, or raise the "
            f"limit with the environment variable FLEXARM_TIME_LIMIT_S.")
    return estimate


def freeze_arrays(obj) -> None:
    """Replace every ndarray field of a frozen dataclass by a read-only copy.

    Models are shared: the scenarios' cache hands the same plant to every run, so an in-place
    change such as ``plant.A[3, 2] *= 4`` would silently alter every later run in the process.
    Read-only arrays make that a ``ValueError: assignment destination is read-only`` at the
    line that tries; ``model.A.copy()`` gives a writable array to experiment with.
    """
    import dataclasses

    import numpy as np
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray):
            v = v.copy()
            v.setflags(write=False)
            object.__setattr__(obj, f.name, v)


def real_array(name: str, value, error: type[Exception] = FlexarmError, *, positive: bool = False,
               nonnegative: bool = False, unit: str = "", ndim: int | None = None,
               nonempty: bool = False):
    """``value`` as a float ndarray of finite real numbers, or ``error`` naming the parameter.

    Strings, booleans, None, ragged nesting and non-numbers are refused (numpy would turn
    ``"a"`` into a ValueError from deep inside and ``None`` into NaN); ``ndim`` limits the
    dimensions (a scalar counts as 0-d, and ndim=1 accepts it as a 1-element axis).
    """
    import numpy as np
    u = f" {unit}" if unit else ""
    bad = value is None or isinstance(value, (str, bytes, bool, dict, set, np.bool_))
    if not bad:
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):
            bad = True
        else:
            bad = arr.dtype.kind not in "iuf"
    if bad:
        raise error(f"'{name}' must be a real number or an array of them{u}, got {value!r}")
    arr = arr.astype(float)
    if ndim is not None and arr.ndim > ndim:
        raise error(f"'{name}' must have at most {ndim} dimension(s), got shape {arr.shape}")
    if nonempty and arr.size == 0:
        raise error(f"'{name}' needs at least one value")
    if not np.all(np.isfinite(arr)):
        raise error(f"'{name}' must be finite{u}, got {value!r}")
    if positive and np.any(arr <= 0):
        raise error(f"'{name}' must be > 0{u}, got {value!r}")
    if nonnegative and np.any(arr < 0):
        raise error(f"'{name}' must be >= 0{u}, got {value!r}")
    return arr


def choice(name: str, value, options, error: type[Exception] = FlexarmError):
    """``value`` if it is one of ``options`` (compared as strings), else ``error`` listing them."""
    opts = list(options)
    if not isinstance(value, str) or value not in opts:
        raise error(f"'{name}' must be one of {', '.join(map(repr, opts))}, got {value!r}")
    return value


def instance(name: str, value, cls: type, error: type[Exception] = FlexarmError, hint: str = ""):
    """``value`` if it is a ``cls``, else ``error`` saying what was expected."""
    if not isinstance(value, cls):
        raise error(f"'{name}' must be {hint or 'a ' + cls.__name__}, got {value!r}")
    return value
