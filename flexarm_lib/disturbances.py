"""Torque disturbances d(t) [N m], entering the arm through the same input as the torque (3).

A :class:`Disturbance` is a sum of *parts* (:class:`Constant`, :class:`Step`, :class:`Sine`) and,
optionally, arbitrary functions of time. Every part is the output of a small linear exosystem,

    z' = G z,   d = h . z,

whose state is known in closed form at any time (:meth:`Sine.state` etc.); a step is a constant
exosystem whose state jumps from 0 to 1 at t0. Appending the exosystem to the plant,
[x; z]' = [[A, B h], [0, G]] [x; z], lets its matrix exponential integrate the disturbance
exactly: :func:`~flexarm_lib.simulator.simulate` and the batch runner
(:mod:`flexarm_lib.batch`) both propagate it that way, from the same parts, and both place a
step with :meth:`Disturbance.step_events`. Functions of time have no exosystem: ``simulate``
integrates them by quadrature and the batch runner refuses them.

The kinds a scenario or the command line may name are in :data:`DISTURBANCE_KINDS`
(``{"kind": "sine", ...}``); :func:`register_disturbance` adds one.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable, Protocol, runtime_checkable

import numpy as np
import scipy.linalg

from ._checks import finite_number
from .exceptions import FlexarmError

__all__ = ["DisturbanceError", "DisturbancePart", "Constant", "Step", "Sine", "Disturbance", "DISTURBANCE_KINDS",
           "register_disturbance", "disturbance_from_spec", "evaluate_function",
           "sine_disturbance", "step_disturbance", "constant_disturbance", "as_disturbance",
           "period_integrals"]


class DisturbanceError(FlexarmError):
    """A disturbance was given an amplitude, frequency or time outside its allowed range."""


def _num(name, value, nonnegative=False):
    return finite_number(name, value, DisturbanceError, nonnegative=nonnegative)


# --------------------------------------------------------------------------------------------
# parts: each one an exosystem z' = G z, d = h . z with a closed-form state
# --------------------------------------------------------------------------------------------
@runtime_checkable
class DisturbancePart(Protocol):
    """What a part of a :class:`Disturbance` supplies (Constant, Step and Sine implement it;
    README "Extending" adds a ramp): the exosystem z' = G z, d = h . z, its state in closed
    form, and the time its state jumps (None, or t0 for a step: z jumps by 1 there)."""

    n_states: int
    t_jump: float | None

    def generator(self) -> np.ndarray: ...

    def output(self) -> np.ndarray: ...

    def state(self, t) -> np.ndarray: ...

    def describe(self) -> str: ...


@dataclasses.dataclass(frozen=True)
class Constant:
    """d = amplitude [N m] for all t: z' = 0, z(0) = 1, d = amplitude z."""

    amplitude: float
    n_states = 1
    t_jump = None

    def generator(self) -> np.ndarray:
        return np.zeros((1, 1))

    def output(self) -> np.ndarray:
        return np.array([self.amplitude])

    def state(self, t) -> np.ndarray:
        """z(t), shape t.shape + (1,)."""
        return np.ones(np.shape(t) + (1,))

    @property
    def bound(self) -> float:
        return abs(self.amplitude)

    def describe(self) -> str:
        return f"{self.amplitude:g}"


@dataclasses.dataclass(frozen=True)
class Step(Constant):
    """d = amplitude [N m] for t >= t_start [s], 0 before: the constant exosystem of
    :class:`Constant` whose state jumps from 0 to 1 at t_start."""

    t_start: float = 0.0

    @property
    def t_jump(self) -> float:
        return self.t_start

    def state(self, t) -> np.ndarray:
        return (np.asarray(t, dtype=float) >= self.t_start).astype(float)[..., None]

    def describe(self) -> str:
        return f"{self.amplitude:g} H(t - {self.t_start:g})"


@dataclasses.dataclass(frozen=True)
class Sine:
    """d = amplitude sin(omega t + phase): z = [sin(omega t + phase), cos(omega t + phase)],
    z1' = omega z2, z2' = -omega z1, d = amplitude z1. amplitude [N m], omega [rad/s]."""

    amplitude: float
    omega: float
    phase: float = 0.0
    n_states = 2
    t_jump = None

    def generator(self) -> np.ndarray:
        return np.array([[0.0, self.omega], [-self.omega, 0.0]])

    def output(self) -> np.ndarray:
        return np.array([self.amplitude, 0.0])

    def state(self, t) -> np.ndarray:
        theta = self.omega * np.asarray(t, dtype=float) + self.phase
        return np.stack([np.sin(theta), np.cos(theta)], axis=-1)

    @property
    def bound(self) -> float:
        return abs(self.amplitude)

    def describe(self) -> str:
        return f"{self.amplitude:g} sin(2 pi {self.omega / (2 * math.pi):g} t)"


# --------------------------------------------------------------------------------------------
# the sum
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Disturbance:
    """d(t) = sum of the parts' outputs + sum of the functions f(t).

    Attributes
    ----------
    parts : tuple of Constant, Step, Sine
        The parts with an exosystem (integrated exactly).
    functions : tuple of callables t [s] -> d [N m] (vectorised over t if possible)
        Integrated by quadrature in :func:`~flexarm_lib.simulator.simulate` only.
    """

    parts: tuple = ()
    functions: tuple = ()

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        if self.parts:
            out = out + self.state(t) @ self.output()
        for f in self.functions:
            out = out + evaluate_function(f, t)
        return out

    def __add__(self, other):
        other = as_disturbance(other)
        return Disturbance(self.parts + other.parts, self.functions + other.functions)

    __radd__ = __add__

    # the exosystem of all parts together -------------------------------------------------
    @property
    def n_states(self) -> int:
        """Number of exosystem states (the parts' states stacked in order)."""
        return sum(p.n_states for p in self.parts)

    def generator(self) -> np.ndarray:
        """G, block diagonal over the parts, (n_states, n_states) [1/s]."""
        if not self.parts:
            return np.zeros((0, 0))
        return scipy.linalg.block_diag(*(p.generator() for p in self.parts))

    def output(self) -> np.ndarray:
        """h with d = h . z [N m], (n_states,)."""
        if not self.parts:
            return np.zeros(0)
        return np.concatenate([p.output() for p in self.parts])

    def state(self, t) -> np.ndarray:
        """z(t) in closed form, shape t.shape + (n_states,)."""
        t = np.asarray(t, dtype=float)
        if not self.parts:
            return np.zeros(t.shape + (0,))
        return np.concatenate([p.state(t) for p in self.parts], axis=-1)

    def step_events(self, delta: float, n_periods: int) -> list:
        """Where each step falls on the sample grid T_k = k delta, k < n_periods.

        Returns a list of (k, tau, column): the state ``column`` of the exosystem jumps by 1 at
        T_k + tau. tau = 0 means the step lands on the sample instant T_k (then z(T_k) already
        includes it, as :meth:`state` does with t >= t0); 0 < tau < delta means it falls inside
        period k. Steps at t0 = 0 are part of z(0) and give no event. The decision uses the
        sample instants computed as k * delta, the same floats the simulators use.
        """
        events, col = [], 0
        for p in self.parts:
            t0 = p.t_jump
            if t0 is not None and t0 > 0:
                k = math.ceil(t0 / delta)
                while k * delta < t0:
                    k += 1
                while k > 0 and (k - 1) * delta >= t0:
                    k -= 1
                if k * delta == t0:
                    if k < n_periods:
                        events.append((k, 0.0, col))
                elif k - 1 < n_periods:
                    events.append((k - 1, t0 - (k - 1) * delta, col))
            col += p.n_states
        return events

    # derived views ------------------------------------------------------------------------
    @property
    def sines(self) -> tuple:
        """(amplitude [N m], omega [rad/s], phase [rad]) of each sine part."""
        return tuple((p.amplitude, p.omega, p.phase) for p in self.parts if isinstance(p, Sine))

    @property
    def steps(self) -> tuple:
        """(amplitude [N m], start time [s]) of each step and constant (start 0) part."""
        return tuple((p.amplitude, getattr(p, "t_start", 0.0)) for p in self.parts
                     if isinstance(p, (Step, Constant)))

    @property
    def is_zero(self) -> bool:
        return not (self.parts or self.functions)

    @property
    def bound(self) -> float:
        """An upper bound of |d(t)| from the parts (functions excluded; inf for a part without
        a ``bound``, such as a ramp) [N m]."""
        return sum(getattr(p, "bound", math.inf) for p in self.parts)

    @property
    def max_frequency(self) -> float:
        """Highest sine frequency [rad/s]; NaN when a function of time makes it unknown."""
        if self.functions:
            return math.nan
        return max((w for _, w, _ in self.sines), default=0.0)

    def describe(self) -> str:
        parts = [p.describe() for p in self.parts]
        parts += [getattr(f, "__name__", "f(t)") for f in self.functions]
        return " + ".join(parts) + " N m" if parts else "none"


def period_integrals(G: np.ndarray, h: np.ndarray, tau: float):
    """Integrals over one period of the exosystem output, exact (Van Loan's method).

    For d(T + s) = h e^{G s} z(T), 0 <= s <= tau, returns (I, M) with

        I = integral_0^tau e^{G s} ds                (n, n),  so  integral d = h I z,
        M = integral_0^tau e^{G's} h'h e^{G s} ds    (n, n),  so  integral d^2 = z' M z.

    Both from one matrix exponential each: expm([[G, 1], [0, 0]] tau) holds I in its upper right
    block, and with F = expm([[-G', h'h], [0, G]] tau), M = F22' F12.
    """
    n = G.shape[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 0))
    E1 = scipy.linalg.expm(np.block([[G, np.eye(n)], [np.zeros((n, 2 * n))]]) * tau)
    Q = np.outer(h, h)
    F = scipy.linalg.expm(np.block([[-G.T, Q], [np.zeros((n, n)), G]]) * tau)
    M = F[n:, n:].T @ F[:n, n:]
    return E1[:n, n:], 0.5 * (M + M.T)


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
    return Disturbance(parts=(Sine(a, 2 * math.pi * f, _num("phase", phase)),))


def step_disturbance(amplitude: float, t_start: float = 0.0) -> Disturbance:
    """d = amplitude for t >= t_start, 0 before; amplitude [N m], t_start [s] >= 0."""
    return Disturbance(parts=(Step(_num("amplitude", amplitude),
                                   _num("t_start", t_start, nonnegative=True)),))


def constant_disturbance(amplitude: float) -> Disturbance:
    """d = amplitude [N m] at all times."""
    return Disturbance(parts=(Constant(_num("amplitude", amplitude)),))


def as_disturbance(obj) -> Disturbance:
    """None -> no disturbance; a Disturbance as is; a part -> a one-part Disturbance; a
    callable of time -> a function part."""
    if obj is None:
        return Disturbance()
    if isinstance(obj, Disturbance):
        return obj
    if isinstance(obj, (Constant, Step, Sine)) or (isinstance(obj, DisturbancePart) and not callable(obj)):
        return Disturbance(parts=(obj,))
    if callable(obj):
        return Disturbance(functions=(obj,))
    raise DisturbanceError(
        f"disturbance must be None, a Disturbance or a callable of time, got {type(obj).__name__}")


# --------------------------------------------------------------------------------------------
# the registry of kinds a scenario, a sweep or the command line may name
# --------------------------------------------------------------------------------------------
#: kind -> (constructor, required keys, optional keys); the constructor takes the keys as
#: keyword arguments and returns a Disturbance
DISTURBANCE_KINDS: dict[str, tuple[Callable, tuple, tuple]] = {}


def register_disturbance(kind: str, constructor: Callable, required: tuple = (),
                         optional: tuple = ()) -> None:
    """Make ``{"kind": kind, ...}`` a disturbance that scenarios, sweeps and the command line
    accept. ``constructor(**keys)`` returns a :class:`Disturbance`; ``required`` keys must be
    given, ``optional`` ones may be."""
    if not isinstance(kind, str) or not kind:
        raise DisturbanceError(f"a disturbance kind must be a non-empty string, got {kind!r}")
    DISTURBANCE_KINDS[kind] = (constructor, tuple(required), tuple(optional))


register_disturbance("sine", sine_disturbance, ("amplitude", "frequency_hz"), ("phase",))
register_disturbance("step", step_disturbance, ("amplitude",), ("t_start",))
register_disturbance("constant", constant_disturbance, ("amplitude",))


def disturbance_from_spec(spec) -> Disturbance:
    """A Disturbance from ``{"kind": ..., <keys>}`` (a kind of :data:`DISTURBANCE_KINDS`), a
    list of those (summed), or anything :func:`as_disturbance` takes (None, a Disturbance, a
    part, a function of time)."""
    if spec is None or isinstance(spec, (Disturbance, Constant, Step, Sine)) or callable(spec):
        return as_disturbance(spec)
    if isinstance(spec, (list, tuple)):
        return sum((disturbance_from_spec(s) for s in spec), Disturbance())
    if not isinstance(spec, dict):
        raise DisturbanceError(f"a disturbance is a dict such as {{'kind': 'sine', 'amplitude': 0.5, "
                               f"'frequency_hz': 4.15}}, got {spec!r}")
    kind = spec.get("kind")
    if kind not in DISTURBANCE_KINDS:
        raise DisturbanceError(f"unknown disturbance kind {kind!r}; use one of "
                               f"{', '.join(repr(k) for k in DISTURBANCE_KINDS)}")
    make, required, optional = DISTURBANCE_KINDS[kind]
    missing = [key for key in required if key not in spec]
    if missing:
        raise DisturbanceError(f"a {kind} disturbance needs {', '.join(repr(m) for m in missing)} "
                               f"(amplitude in N m, frequency_hz in Hz, t_start in s), got {spec!r}")
    unknown = set(spec) - {"kind", *required, *optional}
    if unknown:
        raise DisturbanceError(f"a {kind} disturbance takes {', '.join(required + optional)}; "
                               f"unknown key(s) {sorted(unknown)}")
    return make(**{key: spec[key] for key in required + optional if key in spec})
