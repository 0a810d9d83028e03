"""Batch simulation: many (delta, frequency) cases of one experiment at once.

All cases advance together, one sample per iteration, as numpy arrays over the cases (not a
Python loop over simulations). A case with a longer period has fewer samples and drops out of
the active set when it is done (cases are sorted by their sample count, so the active set is
always a leading slice). Each case carries its plant, all its flexible modes and a sinusoidal
exosystem [sin(w t), cos(w t)] in one augmented state, propagated exactly by its own matrix
exponential, so the disturbance is integrated exactly.

The control law is the same as :class:`~flexarm_lib.controllers.SMC` and
:class:`~flexarm_lib.controllers.SMCDE` (written again here on arrays; a test checks that every
case equals the single-run simulation). Metrics are accumulated chunk by chunk, so memory does
not grow with the run length.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._checks import check_memory, finite_number
from .controllers import SMCDE, extrapolation_weights
from .exceptions import FlexarmError
from .progress import Progress
from .scenarios import get_scenario
from .simulator import DIVERGENCE_LIMIT, sine_exosystem, zoh

#: metrics returned by :func:`sweep`, each an array of shape (len(delta), len(frequency_hz))
SWEEP_METRICS = ("vibration_rms", "tip_rms", "est_error_rms", "est_error_samples_rms",
                 "u_rms", "chattering", "s_rms")
_CHUNK = 128


class SweepError(FlexarmError):
    """Bad sweep input."""


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """Metrics over a (delta, frequency) grid.

    Attributes
    ----------
    delta : ndarray, shape (nd,)
        Estimation (and control) periods [s].
    frequency_hz : ndarray, shape (nf,)
        Disturbance frequencies [Hz].
    amplitude : float
        Disturbance amplitude [N m].
    metrics : dict
        name -> array (nd, nf). ``est_error_rms`` is the continuous RMS of d - d_est over the
        window, integrated exactly period by period; ``est_error_samples_rms`` the same at the
        sample instants; ``vibration_rms`` (elastic tip deflection), ``tip_rms`` and ``s_rms`` are
        taken at the sample instants; ``u_rms`` [N m]; ``chattering`` total variation of the torque
        per second [N m/s]. NaN where the run diverged.
    diverged : ndarray of bool, shape (nd, nf)
        True where a state exceeded the divergence limit: the controller stopped working.
    scenario : str
    controller : str
    taylor_order : int
    window : (t0, t1) [s]
    """

    delta: np.ndarray
    frequency_hz: np.ndarray
    amplitude: float
    metrics: dict
    diverged: np.ndarray
    scenario: str
    controller: str
    taylor_order: int
    window: tuple

    def __getitem__(self, name: str) -> np.ndarray:
        return self.metrics[name]


def _as_grid(name, values, lo, hi):
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise SweepError(f"{name} must be a non-empty 1-D sequence")
    if not np.all(np.isfinite(arr)) or np.any(arr < lo) or np.any(arr > hi):
        raise SweepError(f"{name} values must lie in [{lo:g}, {hi:g}], got {arr.min():g}..{arr.max():g}")
    return arr


def _period_integrals(omega, delta):
    """Integrals over [0, delta] of cos, sin, cos^2, sin^2, cos sin of (omega tau)."""
    w, d = omega, delta
    small = w * d < 1e-6
    wsafe = np.where(small, 1.0, w)
    ic = np.where(small, d, np.sin(w * d) / wsafe)
    is_ = np.where(small, 0.5 * w * d * d, (1 - np.cos(w * d)) / wsafe)
    icc = np.where(small, d, 0.5 * d + np.sin(2 * w * d) / (4 * wsafe))
    iss = d - icc
    ics = np.where(small, 0.5 * w * d * d, np.sin(w * d) ** 2 / (2 * wsafe))
    return ic, is_, icc, iss, ics


def sweep(scenario: str, delta, frequency_hz, amplitude: float | None = None,
          progress: bool | None = None, **overrides) -> SweepResult:
    """Run a named experiment over a grid of estimation periods and disturbance frequencies.

    Parameters
    ----------
    scenario : str
        A scenario of ``data/scenarios.json`` ("fig3" ... "fig6"): plant, controller, gains,
        initial condition, duration and metric window come from it.
    delta : sequence of float
        Estimation periods [s], 1e-5 .. 0.1.
    frequency_hz : sequence of float
        Disturbance frequencies [Hz], 0 .. 500. The disturbance is
        amplitude sin(2 pi f t).
    amplitude : float, optional
        [N m]; default the scenario's sine amplitude (0.5 N m if it has none).
    progress : bool or None
        Show a progress bar; None (default): in a notebook, for a sweep estimated above 2 s.
    **overrides
        Any scenario setting (``controller="SMC"``, ``taylor_order=2``, ``boundary=0.1``, ``k``,
        ``x0_q0``, ``t_final``, ``window`` ...).

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepError
        For a grid or amplitude outside its range.
    SizeError
        For a grid whose arrays would exceed the memory budget (1 GB by default; see
        :func:`flexarm_lib._checks.memory_limit`), before anything is allocated.
    """
    base = get_scenario(scenario, **{k: v for k, v in overrides.items() if k != "disturbance"})
    deltas = _as_grid("delta", delta, 1e-5, 0.1)
    freqs = _as_grid("frequency_hz", frequency_hz, 0.0, 500.0)
    if amplitude is None:
        amplitude = base.disturbance.sines[0][0] if base.disturbance.sines else 0.5
    amplitude = finite_number("amplitude", amplitude, SweepError, unit="N m")
    if np.any(deltas > base.t_final):
        raise SweepError(f"every delta must be <= t_final = {base.t_final} s")
    t0, t1 = base.window
    plant, ctl, x0, _ = dataclasses.replace(base, delta=float(deltas[0])).build()
    estimator = isinstance(ctl, SMCDE)
    order = base.taylor_order if estimator else 0
    c = np.array(ctl.surface.c)
    K = np.array(ctl._K)
    g, kgain, boundary = ctl.g, ctl.k, ctl.boundary

    # the per-case matrices and chunk buffers: refuse before allocating
    n_cases = deltas.size * freqs.size
    check_memory(8.0 * n_cases * ((plant.n_states + 2) ** 2 + (_CHUNK + 2) * (plant.n_states + 4) + 40),
                 f"a sweep of {deltas.size} x {freqs.size} = {n_cases} cases",
                 "use fewer deltas or frequencies (or split the grid into several sweeps)")
    # cases, sorted by sample count (longest first)
    dd, ff = np.meshgrid(deltas, freqs, indexing="ij")
    dd, ff = dd.ravel(), ff.ravel()
    counts = np.floor(base.t_final / dd + 1e-9).astype(int)
    order_idx = np.argsort(-counts, kind="stable")
    dd, ff, counts = dd[order_idx], ff[order_idx], counts[order_idx]
    nc = dd.size
    omega = 2 * np.pi * ff
    n = plant.n_states
    na_ = n + 2
    B_aug = np.vstack([plant.B, np.zeros((2, 1))])
    Phi = np.empty((nc, na_, na_))
    Gam = np.empty((nc, na_))
    for i in range(nc):
        # plant + exosystem [sin, cos]; the torque enters through the plant's column only
        Phi[i], Gam[i] = zoh(sine_exosystem(plant.A, plant.B, omega[i], amplitude), B_aug, dd[i])
    ic, is_, icc, iss, ics = _period_integrals(omega, dd)
    # outputs at the sample instants: vibration, tip, s
    C_out = np.zeros((3, na_))
    C_out[0, :n] = plant.C[0]
    C_out[0, 0] -= plant.params.length
    C_out[1, :n] = plant.C[0]
    C_out[2, :4] = c
    k_start = np.ceil(t0 / dd - 1e-9).astype(int)
    k_stop = np.minimum(np.ceil(t1 / dd - 1e-9).astype(int), counts)
    n_window = np.maximum(k_stop - k_start, 0)
    if np.any(n_window == 0):
        raise SweepError(f"the window {base.window} s holds no sample for some delta; widen it")

    acc = {name: np.zeros(nc) for name in ("vib2", "tip2", "s2", "ms", "es2", "u2", "tv")}
    diverged = np.zeros(nc, dtype=bool)
    X = np.zeros((nc, na_))
    X[:, :n] = x0
    X[:, n + 1] = 1.0                                  # z(0) = [sin 0, cos 0]
    s_prev = np.zeros(nc)
    ueq_prev = np.zeros(nc)
    u_prev = np.zeros(nc)
    H = np.zeros((order + 1, nc))                      # past averages, newest first
    weights = [extrapolation_weights(m, ctl.derivatives if estimator else "polynomial")
               for m in range(order + 1)]
    CK = np.stack([c, K], axis=1)                      # (4, 2): s and u_eq in one product
    inv_gd = 1.0 / (g * dd)
    Nmax = int(counts[0])
    k = 0
    buf_x = np.empty((_CHUNK, nc, na_))
    buf_u = np.empty((_CHUNK, nc))
    buf_de = np.empty((_CHUNK, nc))
    u_last = np.full(nc, np.nan)                       # last torque of the previous chunk
    # a deterministic estimate of the run time (case-steps and steps), for the progress bar
    estimate_s = float(np.sum(counts)) / 4e6 + Nmax * 3e-5
    with np.errstate(over="ignore", invalid="ignore"), \
            Progress(Nmax, f"sweep {deltas.size} x {freqs.size}", progress, estimate_s) as bar:
        while k < Nmax:
            na = int(np.sum(counts > k))               # active cases: a leading slice
            seg_end = int(counts[na - 1])
            Pa, Ga, ig = Phi[:na], Gam[:na], inv_gd[:na]
            sp, up, uq, Ha = s_prev[:na], u_prev[:na], ueq_prev[:na], H[:, :na]
            while k < seg_end:
                L = min(_CHUNK, seg_end - k)
                Xa = X[:na]
                for r in range(L):
                    kk = k + r
                    SU = Xa[:, :4] @ CK
                    s, ueq = SU[:, 0], SU[:, 1]
                    if estimator and kk > 0:
                        d_avg = (s - sp) * ig - up + 0.5 * (ueq + uq)      # (13)
                        Ha[1:] = Ha[:-1]
                        Ha[0] = d_avg
                        w = weights[min(kk, order + 1) - 1]
                        d_est = w @ Ha[: w.size]                             # (14)
                    else:
                        d_est = np.zeros(na)
                    if boundary is None:
                        sw = kgain * np.sign(s)
                    else:
                        sw = kgain * np.clip(s * (1.0 / boundary), -1.0, 1.0)
                    u = ueq - sw - d_est                                     # (15)
                    buf_x[r, :na] = Xa
                    buf_u[r, :na] = u
                    buf_de[r, :na] = d_est
                    Xa = np.matmul(Pa, Xa[:, :, None])[:, :, 0] + Ga * u[:, None]
                    sp[:], uq[:], up[:] = s, ueq, u
                X[:na] = Xa
                _flush(buf_x[:L, :na], buf_u[:L, :na], buf_de[:L, :na], k, na, acc, u_last,
                       C_out, amplitude, ic, is_, icc, iss, ics, k_start, k_stop, dd, n)
                bad = ~np.all(np.isfinite(X[:na]) & (np.abs(X[:na]) < DIVERGENCE_LIMIT), axis=1)
                if bad.any():
                    diverged[:na] |= bad
                    X[:na][bad] = 0.0
                    Ha[:, bad] = 0.0
                    sp[bad] = up[bad] = uq[bad] = 0.0
                k += L
                bar.update(k)

    nw = n_window.astype(float)
    out = {
        "vibration_rms": np.sqrt(acc["vib2"] / nw),
        "tip_rms": np.sqrt(acc["tip2"] / nw),
        "est_error_rms": np.sqrt(acc["ms"] / (nw * dd)),
        "est_error_samples_rms": np.sqrt(acc["es2"] / nw),
        "u_rms": np.sqrt(acc["u2"] / nw),
        "chattering": acc["tv"] / (nw * dd),
        "s_rms": np.sqrt(acc["s2"] / nw),
    }
    inverse = np.empty(nc, dtype=int)
    inverse[order_idx] = np.arange(nc)
    shape = (deltas.size, freqs.size)
    metrics = {}
    for name, v in out.items():
        v = np.where(diverged, np.nan, v)
        metrics[name] = v[inverse].reshape(shape)
    return SweepResult(delta=deltas, frequency_hz=freqs, amplitude=amplitude, metrics=metrics,
                       diverged=diverged[inverse].reshape(shape), scenario=scenario,
                       controller=base.controller, taylor_order=order, window=base.window)


def _flush(bx, bu, bde, k0, na, acc, u_last, C_out, a, ic, is_, icc, iss, ics,
           k_start, k_stop, dd, n):
    """Accumulate the window sums of one chunk (rows k0 .. k0 + L - 1, first na cases)."""
    L = bx.shape[0]
    kk = (k0 + np.arange(L))[:, None]
    inwin = (kk >= k_start[None, :na]) & (kk < k_stop[None, :na])
    if not inwin.any():
        return
    y = bx @ C_out.T                                    # (L, na, 3)
    z1, z2 = bx[:, :, n], bx[:, :, n + 1]
    de = bde
    m = inwin.astype(float)
    acc["vib2"][:na] += np.sum(m * y[:, :, 0] ** 2, axis=0)
    acc["tip2"][:na] += np.sum(m * y[:, :, 1] ** 2, axis=0)
    acc["s2"][:na] += np.sum(m * y[:, :, 2] ** 2, axis=0)
    acc["es2"][:na] += np.sum(m * (a * z1 - de) ** 2, axis=0)
    # exact integral over the period of (a sin(theta + w tau) - d_est)^2, theta from z
    ms = (a * a * (z1 * z1 * icc[:na] + 2 * z1 * z2 * ics[:na] + z2 * z2 * iss[:na])
          - 2 * a * de * (z1 * ic[:na] + z2 * is_[:na]) + de * de * dd[:na])
    acc["ms"][:na] += np.sum(m * ms, axis=0)
    acc["u2"][:na] += np.sum(m * bu**2, axis=0)
    # total variation of u inside the window, continuing from the previous chunk
    prev = np.vstack([u_last[None, :na], bu[:-1]])
    step = np.abs(bu - prev)
    pair = inwin & np.vstack([np.zeros((1, na), bool) if k0 == 0 else
                              ((k0 - 1 >= k_start[:na]) & (k0 - 1 < k_stop[:na]))[None],
                              inwin[:-1]])
    acc["tv"][:na] += np.sum(np.where(pair, step, 0.0), axis=0)
    u_last[:na] = bu[-1]
