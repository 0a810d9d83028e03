"""Metrics of a simulated run.

Estimation error: ``est_error_*`` is the **continuous** error e(t) = d(t) - d_estimated(t) on
the fine grid, the torque the switching term still has to fight at every instant (it includes
the hold: d_estimated is constant over a period while d moves). ``est_error_samples_*`` is the
error at the sample instants, d(T_k) - d_estimated(T_k), what a plot of samples shows.
"""
from __future__ import annotations

import numpy as np

from .exceptions import FlexarmError

__all__ = ["rms", "estimate_overshoot", "settling_time", "total_variation", "compute_metrics",
           "SMALL_DEFLECTION", "aliased", "beyond_small_deflection", "validity_warnings"]


def _window_mask(t, window):
    """The samples of ``t`` inside the half-open window [t0, t1) [s]; refuses a window that is
    not two finite times with t0 < t1, or that holds no sample of the run."""
    t = np.asarray(t, dtype=float)
    if window is None:
        return np.ones_like(t, dtype=bool)
    try:
        lo, hi = (float(v) for v in window)
    except (TypeError, ValueError):
        raise FlexarmError(f"window must be two times (t0, t1) in s, got {window!r}") from None
    if isinstance(window, str) or not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
        raise FlexarmError(f"window must be two finite times t0 < t1 in s, got {window!r}")
    mask = (t >= lo) & (t < hi)                # half-open: [t0, t1)
    if not mask.any():
        span = f"{t[0]:.3g}..{t[-1]:.3g} s" if t.size else "no samples"
        raise FlexarmError(f"window {window} s contains no sample of the run ({span}); choose a "
                           f"window inside the run")
    return mask


def rms(v) -> float:
    v = np.asarray(v, dtype=float)
    return float(np.sqrt(np.mean(v**2))) if v.size else float("nan")


def settling_time(t, y, band: float) -> float:
    """First time after which |y| stays within ``band`` until the end; NaN if it never does."""
    outside = np.nonzero(np.abs(y) > band)[0]
    if outside.size == 0:
        return float(t[0])
    last = outside[-1]
    return float(t[last + 1]) if last + 1 < len(t) else float("nan")


def total_variation(u) -> float:
    """sum |u_{k+1} - u_k| [N m]: how much the held torque jumps (chattering)."""
    return float(np.sum(np.abs(np.diff(np.asarray(u, dtype=float)))))


def estimate_overshoot(d, d_est, where=None, axis=None):
    """How far an estimate goes past the disturbance in the disturbance's own direction:
    max of sgn(d) (d_est - d), at least 0 [N m] (for a step: the extrapolation's overshoot).

    ``where`` (a boolean array like d) restricts it to some samples (a window); ``axis`` takes
    the maximum along one axis (the batch runner: over the samples, per case).
    """
    over = np.sign(d) * (np.asarray(d_est) - d)
    if where is not None:
        over = np.where(where, over, 0.0)
    return np.maximum(np.max(over, axis=axis), 0.0)


def compute_metrics(result, window=None, band: float = 1e-3) -> dict:
    """Metrics of a :class:`~flexarm_lib.simulator.SimulationResult`.

    Parameters
    ----------
    window : (t0, t1), optional
        Time window [t0, t1) [s] for the RMS, peak, effort and chattering values; default the
        whole run.
    band : float
        Settling band on the tip displacement [m] (default 1 mm).

    Returns
    -------
    dict
        ``vibration_rms``, ``vibration_peak`` [m]: the elastic tip deflection
        sum phi_i(l) q_i (tip minus the rigid l q0), the residual vibration;
        ``tip_rms``, ``tip_peak`` [m]; ``settling_time`` [s] (NaN if never settled);
        ``est_error_rms``, ``est_error_peak`` (continuous), ``est_error_samples_rms`` [N m];
        ``u_rms`` [N m]; ``effort`` = integral u^2 dt [N^2 m^2 s]; ``chattering`` = total variation
        of the held torque per second [N m/s]; ``s_rms``; the validity flags ``aliased``
        (a disturbance sine above the Nyquist frequency) and ``beyond_small_deflection`` (an
        elastic tip deflection over 10 % of the length), 1.0 when raised, 0.0 otherwise.
    """
    t, mask = result.t, _window_mask(result.t, window)
    mk = _window_mask(result.t_k, window)
    e = (result.d - result.d_est)[mask]
    ek = (result.d_k - result.d_est_k)[mk]
    u = result.u_k[mk]
    span = max(u.size, 1) * result.delta
    vib = result.vibration[mask]
    return {
        "vibration_rms": rms(vib),
        "vibration_peak": float(np.max(np.abs(vib))),
        "tip_rms": rms(result.tip[mask]),
        "tip_peak": float(np.max(np.abs(result.tip[mask]))),
        "settling_time": settling_time(t, result.tip, band),
        "est_error_rms": rms(e),
        "est_error_peak": float(np.max(np.abs(e))),
        "est_error_samples_rms": rms(ek),
        "u_rms": rms(u),
        "effort": float(np.sum(u**2) * result.delta),
        "chattering": total_variation(u) / span,
        "s_rms": rms(result.s[mask]),
        # validity flags (1.0 = raised), over the whole run
        "aliased": float(aliased(result)),
        "beyond_small_deflection": float(beyond_small_deflection(result)),
    }


#: the largest elastic tip deflection, as a fraction of the length, that the linear model
#: (small deflections, Euler-Bernoulli) is trusted for
SMALL_DEFLECTION = 0.1


def aliased(result) -> bool:
    """True when a disturbance sine lies above the Nyquist frequency pi / delta [rad/s]: the
    estimator's averages then see an aliased, slower sinusoid and can do worse than no estimate."""
    return bool(result.max_frequency > np.pi / result.delta)


def beyond_small_deflection(result) -> bool:
    """True when the elastic tip deflection anywhere in the run exceeds SMALL_DEFLECTION times
    the length: the linear model (1)-(2) no longer describes that arm; read the numbers as a
    sign of failure, not as a prediction."""
    return bool(np.max(np.abs(result.vibration)) > SMALL_DEFLECTION * result.length)


def validity_warnings(metrics: dict) -> list[str]:
    """Plain sentences for the flags raised in ``metrics`` (empty when the run is valid)."""
    out = []
    if metrics.get("aliased"):
        out.append("the disturbance frequency is above the Nyquist frequency 1/(2 delta): the "
                   "estimator sees an aliased signal")
    if metrics.get("beyond_small_deflection"):
        out.append(f"the tip deflection exceeds {SMALL_DEFLECTION:.0%} of the length: outside the "
                   "small-deflection model, the numbers are not physical")
    return out
