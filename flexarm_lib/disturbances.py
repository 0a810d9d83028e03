"""Torque disturbances d(t) [N m], entering the arm through the same input as the torque (3).

A :class:`Disturbance` is a sum of sinusoids, steps and arbitrary functions of time. The
simulator integrates sinusoids and steps exactly and functions by Gauss-Legendre quadrature;
that is why the parts are kept apart rather than flattened into one callable.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np

from .exceptions import FlexarmError
from ._checks import finite_number


class DisturbanceError(FlexarmError):
    """A disturbance was given an amplitude, frequency or time outside its allowed range."""


def _num(name, value, nonnegative=False):
    return finite_number(name, value, DisturbanceError, nonnegative=nonnegative)


@dataclasses.dataclass(frozen=True)
class Disturbance:
    """d(t) = sum a sin(w t + phase) + sum a H(t - t0) + sum f(t).

    Attributes
    ----------
    sines : tuple of (amplitude [N m], angular frequency [rad/s], phase [rad])
    steps : tuple of (amplitude [N m], start time [s])
    functions : tuple of callables t [s] -> d [N m] (vectorised over t if possible)
    """

    sines: tuple = ()
    steps: tuple = ()
    functions: tuple = ()

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for a, w, ph in self.sines:
            out = out + a * np.sin(w * t + ph)
        for a, t0 in self.steps:
            out = out + a * (t >= t0)
        for f in self.functions:
            out = out + evaluate_function(f, t)
        return out

    def __add__(self, other):
        other = as_disturbance(other)
        return Disturbance(self.sines + other.sines, self.steps + other.steps,
                           self.functions + other.functions)

    __radd__ = __add__

    @property
    def is_zero(self) -> bool:
        return not (self.sines or self.steps or self.functions)

    @property
    def bound(self) -> float:
        """An upper bound of |d(t)| from the sine and step amplitudes (functions excluded)."""
        return sum(abs(a) for a, *_ in self.sines) + sum(abs(a) for a, _ in self.steps)

    def describe(self) -> str:
        parts = [f"{a:g} sin(2 pi {w / (2 * math.pi):g} t)" for a, w, _ in self.sines]
        parts += [f"{a:g} H(t - {t0:g})" for a, t0 in self.steps]
        parts += [getattr(f, "__name__", "f(t)") for f in self.functions]
        return " + ".join(parts) + " N m" if parts else "none"


def evaluate_function(f: Callable, t: np.ndarray) -> np.ndarray:
    """f(t) on an array, element by element if f does not take arrays; must be finite."""
    try:
        value = np.asarray(f(t), dtype=float)
        if value.shape != t.shape:
            value = np.broadcast_to(value, t.shape)
    except Exception:
        value = np.vectorize(lambda s: float(f(s)), otypes=[float])(t)
    if not np.all(np.isfinite(value)):
        raise DisturbanceError("the disturbance function returned a non-finite value")
    return value


def sine_disturbance(amplitude: float, frequency_hz: float, phase: float = 0.0) -> Disturbance:
    """d = amplitude sin(2 pi frequency_hz t + phase); amplitude [N m], frequency [Hz] >= 0."""
    a = _num("amplitude", amplitude)
    f = _num("frequency_hz", frequency_hz, nonnegative=True)
    return Disturbance(sines=((a, 2 * math.pi * f, _num("phase", phase)),))


def step_disturbance(amplitude: float, t_start: float = 0.0) -> Disturbance:
    """d = amplitude for t >= t_start, 0 before; amplitude [N m], t_start [s] >= 0."""
    return Disturbance(steps=((_num("amplitude", amplitude),
                               _num("t_start", t_start, nonnegative=True)),))


def as_disturbance(obj) -> Disturbance:
    """None -> no disturbance; a Disturbance as is; a callable of time -> a function part."""
    if obj is None:
        return Disturbance()
    if isinstance(obj, Disturbance):
        return obj
    if callable(obj):
        return Disturbance(functions=(obj,))
    raise DisturbanceError(
        f"disturbance must be None, a Disturbance or a callable of time, got {type(obj).__name__}")
