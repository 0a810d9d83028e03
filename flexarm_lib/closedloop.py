"""The sampled closed loop, written once.

At each sample instant T_m = m delta every runner does the same seven things: measure the state
the controller sees, let the controller ``step``, clip the torque to the actuator limit, tell the
controller the torque applied (``applied``, only when the clip changed it), record what the
result keeps, propagate the plant over the held period (zero-order hold), and check for
divergence. :func:`closed_loop` is that loop; the runners differ only in their plant propagator
and what they record:

* :func:`~flexarm_lib.simulator.simulate`: the exact discretisation of the full state, or, with
  the exact measurement, the fast propagator of the four control-model states in plain Python
  floats (the higher modes follow afterwards, driven by the known torque);
* :func:`~flexarm_lib.batch.run_batch`: all cases of a group at once, arrays over the cases,
  each case's plant and disturbance exosystem in one augmented state;
* :func:`~flexarm_lib.loop.loop_matrix`: one period from each probing state.

The torque clip (:func:`clip_torque`) is the one written here, for floats and for arrays over
cases.

Examples
--------
>>> from flexarm_lib.closedloop import clip_torque
>>> clip_torque(1.5, 1.0), clip_torque(-0.2, 1.0), clip_torque(0.3, None)
(1.0, -0.2, 0.3)
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["clip_torque", "closed_loop"]


def clip_torque(u, limit):
    """u clipped to [-limit, limit] [N m]: the actuator limit.

    Parameters
    ----------
    u : float or ndarray
        The controller's torque [N m] (an array over the cases of a batch).
    limit : float, ndarray or None
        The limit [N m] (per case for a batch, inf where a case has none); None: no limit.

    Returns
    -------
    float or ndarray
        For a float within the limit, ``u`` itself (the same object: the loop then does not
        call ``applied``); else the clipped value.
    """
    if limit is None:
        return u
    if isinstance(u, np.ndarray):
        return np.clip(u, -limit, limit)
    if u > limit:
        return float(limit)
    if u < -limit:
        return -float(limit)
    return u


def closed_loop(controller, start: int, stop: int, measure, propagate, limit=None, record=None,
                check=None):
    """Samples m = start .. stop - 1 of a sampled closed loop.

    For each m: ``y = measure(m)`` (the state the controller sees at T_m), ``u =
    controller.step(y)``, the clip :func:`clip_torque` (and ``controller.applied(u)`` with the
    torque applied when it changed it; always, for arrays over cases), ``record(m, u)``,
    ``propagate(m, u)`` (the plant over [T_m, T_m + delta) under the held u), ``check(m)``
    (True: the state diverged).

    Parameters
    ----------
    controller : SampledController
        Anything with ``step`` and ``applied`` (:class:`~flexarm_lib.controllers.SampledController`).
    start, stop : int
        The sample indices to run.
    measure, propagate : callables
        The runner's plant: ``measure(m) -> state`` and ``propagate(m, u)``; a propagator
        that checks its own state may return True when it diverged (the fast path of
        :func:`~flexarm_lib.simulator.simulate` records, propagates and checks in one call).
    limit : float, ndarray or None
        Actuator limit [N m]; None or inf: none.
    record, check : callables or None
        ``record(m, u)`` after the clip; ``check(m) -> bool`` after the propagation.

    Returns
    -------
    int or None
        The sample m after whose period ``check`` found the state diverged (the loop stops
        there), or None.
    """
    step, applied = controller.step, controller.applied
    if limit is not None and not isinstance(limit, np.ndarray) and math.isinf(limit):
        limit = None
    for m in range(start, stop):
        u = step(measure(m))
        if limit is not None:
            clipped = clip_torque(u, limit)
            if clipped is not u:
                applied(clipped)
            u = clipped
        if record is not None:
            record(m, u)
        if propagate(m, u) or (check is not None and check(m)):
            return m
    return None
