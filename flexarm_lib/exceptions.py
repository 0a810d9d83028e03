"""The one base class of every error the library raises on bad input.

Each module keeps its own error class (``ParameterError``, ``ControllerError``,
``DisturbanceError``, ``SimulationError``, ``SweepError``, ``SensorError``, ``SizeError``), all
subclasses of :class:`FlexarmError`, itself a ``ValueError``: ``except fl.FlexarmError`` catches
any input the library refused, with a message that names the parameter and its allowed range.
"""
from __future__ import annotations

__all__ = ["FlexarmError", "SizeError"]


class FlexarmError(ValueError):
    """Bad input to flexarm_lib: the message names the parameter and the allowed range."""


class SizeError(FlexarmError):
    """Work too large for a laptop, refused before it allocates (the message names the knob)."""
