"""The one base class of every error the library raises on bad input.

Each module keeps its own error class (``ParameterError``, ``ControllerError``,
``DisturbanceError``, ``SimulationError``, ``SweepError``, ``SensorError``, ``SizeError``), all
subclasses of :class:`FlexarmError`, itself a ``ValueError``: ``except fl.FlexarmError`` catches
any input the library refused, with a message that names the parameter and its allowed range.
Where callers expect a builtin type (a lookup by name raises ``KeyError``, a missing attribute
``AttributeError``), the error mixes that type in, so both ``except`` clauses catch it.
``tests/test_errors.py`` scans the library's source and fails on any raise of a builtin.

Examples
--------
>>> import flexarm_lib as fl
>>> try:
...     fl.get_scenario("fig9")
... except fl.FlexarmError as exc:
...     print(type(exc).__name__, isinstance(exc, KeyError))
UnknownScenarioError True
"""
from __future__ import annotations

__all__ = ["FlexarmError", "SizeError", "UnknownNameError", "UnknownSettingError",
           "MissingAttributeError"]


class FlexarmError(ValueError):
    """Bad input to flexarm_lib: the message names the parameter and the allowed range."""


class SizeError(FlexarmError):
    """Work too large for a laptop, refused before it allocates (the message names the knob)."""


class UnknownNameError(FlexarmError, KeyError):
    """A name (scenario, metric, axis, grid value, panel) that is not one of the known ones;
    also a ``KeyError``, the message printed as is (not quoted like a key)."""

    __str__ = BaseException.__str__


class UnknownSettingError(FlexarmError, TypeError):
    """A keyword setting that does not exist (also a ``TypeError``, as for a function call)."""


class MissingAttributeError(FlexarmError, AttributeError):
    """An attribute that does not exist (also an ``AttributeError``, so ``hasattr`` works)."""

    __str__ = BaseException.__str__
