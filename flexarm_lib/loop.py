"""The sampled closed loop as one linear map: its eigenvalues say why a loop diverges.

Between two sample instants everything in the loop is linear when the switching term is inside
its boundary layer (sat(s / Phi) = s / Phi), the encoder is not quantised and there is no
noise: the plant (exact ZOH over delta), the sensor chain's filter and observer, and the
controller's memory (last s, u_eq, u, the estimator's history or state). The state of the
whole loop is then z = [plant state; controller memory; sensor memory] and one period is
z(T + delta) = M z(T). :func:`loop_matrix` finds M column by column, by running one period of
the *same* objects the simulator runs from each unit vector (scaled small, so that the
boundary layer stays linear): no second description of any law. The loop is stable iff every
eigenvalue of M lies inside the unit circle; an eigenvalue outside it names the frequency at
which the run diverges.

What an object remembers is declared by its class attribute ``memory`` (attribute names, each a
float, a sequence of floats or an array): :class:`~flexarm_lib.controllers.SMC` and its
subclasses, :class:`~flexarm_lib.sensors.SensorChain`, :class:`~flexarm_lib.sensors.RigObserver`.
"""
from __future__ import annotations

import copy

import numpy as np

from ._checks import finite_number, instance, integer
from .closedloop import closed_loop
from .exceptions import FlexarmError
from .models import ArmModel
from .simulator import zoh

__all__ = ["LoopError", "loop_matrix", "loop_eigenvalues", "dominant_eigenvalue"]


class LoopError(FlexarmError):
    """A loop that cannot be linearised (an object without a ``memory`` declaration)."""


def _names(obj) -> tuple:
    names = getattr(type(obj), "memory", None)
    if names is None:
        raise LoopError(f"{type(obj).__name__} declares no 'memory' (the attributes that carry its "
                        f"state between samples), so its loop cannot be linearised")
    return tuple(n for n in names if getattr(obj, n, None) is not None)


def _get(obj) -> np.ndarray:
    return np.concatenate([np.ravel(np.asarray(getattr(obj, n), dtype=float)) for n in _names(obj)]
                          or [np.zeros(0)])


def _set(obj, vec) -> None:
    i = 0
    for n in _names(obj):
        v = getattr(obj, n)
        m = np.size(v)
        part = np.asarray(vec[i:i + m], dtype=float)
        i += m
        if isinstance(v, np.ndarray):
            setattr(obj, n, part.reshape(v.shape))
        elif isinstance(v, (list, tuple)):
            setattr(obj, n, type(v)(float(p) for p in part))
        else:
            setattr(obj, n, float(part[0]))


class _Silent:
    """A noise generator that draws zeros (the linearised loop has no noise)."""

    def standard_normal(self, *args):
        return 0.0


def loop_matrix(plant: ArmModel, controller, measure=None, warmup: int = 8,
                scale: float = 1e-9) -> np.ndarray:
    """M with z(T + delta) = M z(T) for the loop of ``controller`` on ``plant``.

    Parameters
    ----------
    plant : ArmModel
        The simulated arm.
    controller : SMC or a subclass
        Its ``delta`` is the period. A copy is run: the object passed is left as it was.
    measure : SensorChain or RigObserver, optional
        The sensors. In a copy of them the quantisation and noise are switched off (the
        observer keeps the gains designed for them); the object passed keeps both. None: the
        exact [q0, q0', q1, q1'].
    warmup : int
        Periods run from rest before linearising, so that every memory is filled; 0..100000.
    scale : float
        Size of the probing perturbation (small against the boundary layer), in (0, 1e-3].

    Returns
    -------
    ndarray, (n, n)
        n = plant states + controller memory + sensor memory.

    Raises
    ------
    LoopError
        For a plant or controller of the wrong kind, a ``warmup`` or ``scale`` out of range, and
        a loop that is not linear at the probing scale (the linearisation is outside its
        validity: a signum law, boundary=None, switches at s = 0, and its "matrix" would hold
        entries of order 1/scale): checked by one more probe along the diagonal direction,
        which a linear map must reproduce as the sum of the columns.
    """
    instance("plant", plant, ArmModel, LoopError, "an ArmModel (arm_model or control_model)")
    if not all(hasattr(controller, m) for m in ("delta", "step", "reset")):
        raise LoopError(f"controller must be a digital controller such as SMCDE(model, "
                        f"boundary=0.05), got {controller!r}")
    warmup = integer("warmup", warmup, 0, 100_000, LoopError)
    scale = finite_number("scale", scale, LoopError, positive=True, hi=1e-3)
    Phi, Gam = zoh(plant.A, plant.B, controller.delta)
    controller = copy.deepcopy(controller)
    controller.reset()
    if measure is not None:
        measure = copy.deepcopy(measure)
        measure.reset()
        measure.rng, measure.resolution = _Silent(), 0.0
        read = measure
    else:
        read = lambda k, x, u: (x[0], x[1], x[2], x[3])
    def run(ctl, sensors, x, start, stop):
        """The one closed loop (:func:`~flexarm_lib.closedloop.closed_loop`) over samples
        start..stop-1 from plant state x (no limit, no noise); returns the state after."""
        state = [x]

        def propagate(k, u):
            state[0] = Phi @ state[0] + Gam * u

        closed_loop(ctl, start, stop, lambda k: sensors(k, state[0], ctl.u), propagate)
        return state[0]

    run(controller, read, np.zeros(plant.n_states), 0, warmup)
    objects = [controller] + ([measure] if measure is not None else [])
    sizes = [len(_get(o)) for o in objects]
    n = plant.n_states + sum(sizes)
    def response(z):
        objs = [copy.deepcopy(o) for o in objects]
        i = plant.n_states
        for o, size in zip(objs, sizes):
            _set(o, z[i:i + size])
            i += size
        ctl = objs[0]
        f = objs[1] if measure is not None else read
        x_next = run(ctl, f, z[:plant.n_states], warmup, warmup + 1)
        return np.concatenate([x_next] + [_get(o) for o in objs])

    M = np.empty((n, n))
    for j in range(n):
        z = np.zeros(n)
        z[j] = scale
        M[:, j] = response(z) / scale
    # the map is linear only if a combined probe gives the sum of the columns
    v = np.full(n, scale / np.sqrt(n))
    combined, predicted = response(v), M @ v
    mismatch = np.linalg.norm(combined - predicted)
    if not mismatch <= 1e-4 * max(np.linalg.norm(predicted), scale):
        raise LoopError(
            f"the loop is not linear at the probing scale {scale:g} (a combined probe differs from "
            f"the sum of the columns by {mismatch / max(np.linalg.norm(predicted), scale):.2g} "
            f"relative): the linearisation is outside its validity. A signum law "
            f"(boundary=None) switches at s = 0 and has no linearisation; give a boundary layer, "
            f"e.g. boundary=0.05, or a smaller scale")
    return M


def loop_eigenvalues(plant: ArmModel, controller, measure=None) -> np.ndarray:
    """Eigenvalues of :func:`loop_matrix`, largest magnitude first."""
    ev = np.linalg.eigvals(loop_matrix(plant, controller, measure))
    return ev[np.argsort(-np.abs(ev))]


def dominant_eigenvalue(plant: ArmModel, controller, measure=None) -> dict:
    """The eigenvalue of largest magnitude: ``rho`` (its magnitude; the loop is stable for
    rho < 1), ``hz`` (its frequency, |angle| / (2 pi delta) [Hz]), ``growth`` (per second,
    ln(rho) / delta [1/s]: the run's envelope grows as exp(growth t) when > 0)."""
    lam = loop_eigenvalues(plant, controller, measure)[0]
    d = controller.delta
    return {"rho": float(abs(lam)), "hz": float(abs(np.angle(lam)) / (2 * np.pi * d)),
            "growth": float(np.log(abs(lam)) / d)}
