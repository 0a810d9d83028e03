"""The estimation-error law behind the paper's last sentence (notebook 05).

For d = A sin(w t) and an estimator whose averages are exact (the assumptions: the trapezoid (12)
is accurate, the control model matches the plant), write x = w delta, sinc = sin(x/2)/(x/2) and
P(z) = sum_j w_j z^j for the extrapolation weights of (14). The held estimate over [T, T + delta)
is Im(A G e^{j w T}) with G = sinc e^{-j x/2} P(e^{-j x}), and averaging over the phase and the
position inside the period gives the mean-square continuous error as a sum of two orthogonal
parts,

    hold:        (A^2/2) (1 - sinc^2)                     ~ (A x)^2 / 24
    prediction:  (A^2/2) sinc^2 |P(e^{-j x}) - e^{j x}|^2  = (A^2/2) sinc^2 (2 sin(x/2))^(2n+2)

(the second form for the polynomial weights of order n), and the error at the sample instants as
(A^2/2) |1 - G|^2.
"""
from __future__ import annotations

import numpy as np

from ._checks import check_memory, finite_number, real_array
from .estimators import DEFAULT_BANDWIDTH, prediction_filter
from .exceptions import FlexarmError

__all__ = ["estimation_error_law"]


def estimation_error_law(amplitude, omega, delta, taylor_order: int = 1,
                         derivatives: str = "polynomial", estimator: str = "SMCDE",
                         bandwidth: float = DEFAULT_BANDWIDTH) -> dict[str, np.ndarray]:
    """Predicted RMS estimation errors [N m] of SMCDE (or a successor) for d = amplitude sin(omega t).

    Parameters
    ----------
    amplitude : float
        A [N m].
    omega : float or array
        Disturbance angular frequency [rad/s].
    delta : float or array
        Estimation period [s] (broadcast against omega).
    taylor_order, derivatives
        As for :class:`~flexarm_lib.controllers.SMCDE`.
    estimator : {"SMCDE", "DOB", "ESO", "UDE"}
        Whose filter of the averages P(z^-1) (:func:`~flexarm_lib.estimators.prediction_filter`).
    bandwidth : float
        The successors' knob [rad/s] (unused for SMCDE).

    Returns
    -------
    dict
        ``hold``, ``prediction``, ``total`` (continuous error, the RMS of d - d_est over time) and
        ``samples`` (at the sample instants), each broadcast to omega * delta.
    """
    amplitude = finite_number("amplitude", amplitude, FlexarmError, nonnegative=True, unit="N m")
    for v in (omega, delta):                 # an array's size is known before converting it
        if isinstance(v, np.ndarray):
            check_memory(400.0 * v.size, f"the error law on {v.size} points",
                         "evaluate fewer (omega, delta) points at a time")
    omega_a = real_array("omega", omega, FlexarmError, nonnegative=True, unit="rad/s")
    delta_a = real_array("delta", delta, FlexarmError, positive=True, unit="s")
    try:
        shape = np.broadcast_shapes(omega_a.shape, delta_a.shape)
    except ValueError:
        raise FlexarmError(f"omega (shape {omega_a.shape}) and delta (shape {delta_a.shape}) must "
                           f"broadcast against each other") from None
    # about twenty complex and real temporaries per point: refuse before allocating them
    check_memory(400.0 * float(np.prod(shape)), f"the error law on {int(np.prod(shape))} points",
                 "evaluate fewer (omega, delta) points at a time")
    if estimator == "UDE":
        bw = finite_number("bandwidth", bandwidth, FlexarmError, positive=True, unit="rad/s")
        if np.any(bw * delta_a >= 1):
            raise FlexarmError(f"bandwidth must lie in (0, 1/delta) rad/s for the UDE's integration "
                               f"rule (the UDE controller refuses it otherwise), got {bw:g} rad/s "
                               f"with delta up to {float(np.max(delta_a)):g} s")
    x = omega_a * delta_a
    z = np.exp(-1j * x)
    P = prediction_filter(estimator, z, delta_a, taylor_order, derivatives, bandwidth)
    sinc = np.sinc(x / (2 * np.pi))                      # numpy's sinc is sin(pi t)/(pi t)
    G = sinc * np.exp(-0.5j * x) * P
    half = 0.5 * float(amplitude) ** 2
    hold = half * (1 - sinc**2)
    pred = half * sinc**2 * np.abs(P - np.exp(1j * x)) ** 2      # (2 sin(x/2))^(2n+2) for SMCDE
    total = half * (1 + np.abs(G) ** 2 - 2 * sinc * np.real(np.conj(G) * np.exp(0.5j * x)))
    samples = half * np.abs(1 - G) ** 2
    return {"hold": np.sqrt(hold), "prediction": np.sqrt(pred), "total": np.sqrt(np.maximum(total, 0)),
            "samples": np.sqrt(samples)}
