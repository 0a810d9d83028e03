"""Metrics of a run: one definition per name, the same for a single run and a batch.

A single run (``run_scenario(...).metrics(window=...)``, :func:`compute_metrics`) and a batch
(:func:`~flexarm_lib.batch.run_batch`) feed the same :class:`WindowAccumulator` with the same
quantities, so every name below has one value for one case (to rounding, about 1e-12).

**The window.** ``window = (t0, t1)`` [s] selects the periods m whose sample instant
T_m = m delta lies in [t0, t1): m = ceil(t0/delta) .. ceil(t1/delta) - 1 (at most the last
period of the run), n_w periods spanning [T_first, T_first + n_w delta). Continuous metrics
integrate over those whole periods; sample metrics take their sample instants.

**Continuous metrics are exact integrals.** Over period m the plant, the disturbance's
exosystem z (d = h z), the held torque u_m and the held estimate d_est,m evolve as one linear
system w' = M w, w = [x; z; u; d_est] (eqs. (1)-(2) with the zero-order hold); for any output
y = r w (the elastic tip deflection, the tip, s = c x of eq. (6), the estimation error
d - d_est) the integral of y^2 over the period is w_m' Q w_m with
Q = integral_0^delta e^{M' t} r' r e^{M t} dt (Van Loan's method, one matrix exponential); a
step inside a period adds its exact cross terms (:func:`step_correction`). A disturbance given
as a function of time has no exosystem: a single run then integrates these four on its fine
grid by the trapezoid rule (batches refuse such disturbances).

============================  ========  ==========================================================
name                          unit      definition (window W of n_w periods unless stated)
============================  ========  ==========================================================
``vibration_rms``             m         sqrt(integral over W of v(t)^2 / (n_w delta)), v the
                                        elastic tip deflection sum_i phi_i(l) q_i (tip - l q0)
``tip_rms``                   m         same for the tip displacement y = l q0 + v
``s_rms``                     rad/s     same for the sliding variable s = c x (eq. (6))
``est_error_rms``             N m       same for e(t) = d(t) - d_est,m (the held estimate; the
                                        torque the switching term still fights at every instant)
``vibration_samples_rms``     m         sqrt(mean of v(T_m)^2 over the n_w sample instants)
``tip_samples_rms``           m         same for y(T_m)
``s_samples_rms``             rad/s     same for s(T_m)
``est_error_samples_rms``     N m       same for d(T_m) - d_est,m (what a plot of samples shows)
``u_rms``                     N m       RMS of the held (applied) torque; exact, u is constant
                                        over each period
``effort``                    N^2 m^2 s integral of u^2 over W = sum u_m^2 delta (exact)
``chattering``                N m/s     sum |u_{m+1} - u_m| over W / (n_w delta)
``vibration_peak``            m         max |v(T_m)| over the sample instants of W
``tip_peak``                  m         max |y(T_m)| over the sample instants of W
``est_error_peak``            N m       max |d(T_m) - d_est,m| over the sample instants of W
``est_overshoot``             N m       max of sgn(d) (d_est,m - d(T_m)) over W, at least 0 (a
                                        step: the extrapolation's overshoot)
``settling_time``             s         over the whole run: the first sample instant after which
                                        |y(T_m)| <= band (default 1 mm) at every sample; NaN
                                        if the last sample is outside the band
``aliased``                   flag      1.0 when a disturbance sine lies above the Nyquist
                                        frequency pi/delta [rad/s], else 0.0
``beyond_small_deflection``   flag      1.0 when |v(T_m)| exceeds SMALL_DEFLECTION x length at
                                        any sample of the run, else 0.0
============================  ========  ==========================================================

Peaks are taken at the sample instants: a sinusoid of frequency f sampled every delta is
under-read by at most 1 - cos(pi f delta) (2e-3 for the 20 Hz first mode at 1 ms).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from .exceptions import FlexarmError

__all__ = ["METRICS", "CONTINUOUS", "MetricsError", "rms", "estimate_overshoot", "settling_time",
           "total_variation", "compute_metrics", "window_indices", "held_system",
           "period_gramians", "step_correction", "WindowAccumulator", "SMALL_DEFLECTION",
           "aliased", "beyond_small_deflection", "validity_warnings"]

#: every metric a single run and a batch produce, in this order (see the table above)
METRICS = ("vibration_rms", "tip_rms", "s_rms", "est_error_rms",
           "vibration_samples_rms", "tip_samples_rms", "s_samples_rms", "est_error_samples_rms",
           "u_rms", "effort", "chattering", "vibration_peak", "tip_peak", "est_error_peak",
           "est_overshoot", "settling_time", "aliased", "beyond_small_deflection")
#: the outputs integrated exactly, in the order of the rows of :func:`held_system`
CONTINUOUS = ("vibration_rms", "tip_rms", "s_rms", "est_error_rms")

#: the largest elastic tip deflection, as a fraction of the length, that the linear model
#: (small deflections, Euler-Bernoulli) is trusted for
SMALL_DEFLECTION = 0.1


class MetricsError(FlexarmError):
    """A metric asked of a window or band the run cannot give."""


# --------------------------------------------------------------------------------------------
# small helpers (kept for users and tests)
# --------------------------------------------------------------------------------------------
def rms(v) -> float:
    """sqrt(mean(v^2)) of the values given (NaN for none)."""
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
    """sum |u_{m+1} - u_m| [N m]: how much the held torque jumps (chattering)."""
    return float(np.sum(np.abs(np.diff(np.asarray(u, dtype=float)))))


def estimate_overshoot(d, d_est, where=None, axis=None):
    """How far an estimate goes past the disturbance in the disturbance's own direction:
    max of sgn(d) (d_est - d), at least 0 [N m] (for a step: the extrapolation's overshoot).

    ``where`` (a boolean array like d) restricts it to some samples (a window); ``axis`` takes
    the maximum along one axis (over the samples, per case).
    """
    over = np.sign(d) * (np.asarray(d_est) - d)
    if where is not None:
        over = np.where(where, over, 0.0)
    return np.maximum(np.max(over, axis=axis), 0.0)


# --------------------------------------------------------------------------------------------
# the exact period integrals
# --------------------------------------------------------------------------------------------
def window_indices(window, delta, n_periods: int) -> tuple[int, int]:
    """Periods m = k0 .. k1 - 1 of a window (t0, t1) [s]: T_m = m delta in [t0, t1).

    Raises
    ------
    MetricsError
        When the window holds no sample instant of the run (0 .. (n_periods - 1) delta).
    """
    if window is None:
        return 0, int(n_periods)
    try:
        t0, t1 = (float(v) for v in window)
    except (TypeError, ValueError):
        raise MetricsError(f"window must be two times (t0, t1) in s, got {window!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
        raise MetricsError(f"window must be two finite times t0 < t1 in s, got {window!r}")
    k0 = max(int(math.ceil(t0 / delta - 1e-9)), 0)
    k1 = min(int(math.ceil(t1 / delta - 1e-9)), int(n_periods))
    if k1 <= k0:
        raise MetricsError(f"window {tuple(window)} s contains no sample instant of the run "
                           f"(0 .. {(n_periods - 1) * delta:.4g} s); choose t0 < t1 inside it")
    return k0, k1


def _window_mask(t, window):
    """The samples of ``t`` [s] inside the half-open window [t0, t1) (for a fine grid, e.g. the
    sensors' modal RMS); refuses a window that is not two finite times t0 < t1, or that holds
    no sample of the run."""
    t = np.asarray(t, dtype=float)
    if window is None:
        return np.ones_like(t, dtype=bool)
    try:
        lo, hi = (float(v) for v in window)
    except (TypeError, ValueError):
        raise MetricsError(f"window must be two times (t0, t1) in s, got {window!r}") from None
    if isinstance(window, str) or not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
        raise MetricsError(f"window must be two finite times t0 < t1 in s, got {window!r}")
    mask = (t >= lo) & (t < hi)
    if not mask.any():
        span = f"{t[0]:.3g}..{t[-1]:.3g} s" if t.size else "no samples"
        raise MetricsError(f"window {window} s contains no sample of the run ({span}); choose a "
                           f"window inside the run")
    return mask


def held_system(A, B, c, C_vib, C_tip, G, h):
    """The inter-sample system w' = M w, w = [x; z; u; d_est], and its output rows.

    Parameters
    ----------
    A, B : plant matrices (n, n), (n, 1) of eqs. (1)-(2) in state form.
    c : (4,) the sliding surface s = c [q0, q0', q1, q1'] (eq. (6)).
    C_vib, C_tip : (n,) output rows of the elastic tip deflection and the tip [m].
    G, h : the disturbance's exosystem z' = G z, d = h z (ne states, ne may be 0).

    Returns
    -------
    M : (n + ne + 2, n + ne + 2)
    rows : (4, n + ne + 2), the outputs of :data:`CONTINUOUS`: v, y, s, d - d_est.
    """
    n, ne = A.shape[0], G.shape[0]
    nw = n + ne + 2
    M = np.zeros((nw, nw))
    M[:n, :n] = A
    M[:n, n:n + ne] = np.outer(B[:, 0], h)
    M[:n, n + ne] = B[:, 0]
    M[n:n + ne, n:n + ne] = G
    rows = np.zeros((4, nw))
    rows[0, :n], rows[1, :n], rows[2, :4] = C_vib, C_tip, c
    rows[3, n:n + ne], rows[3, n + ne + 1] = h, -1.0
    return M, rows


def period_gramians(M, rows, tau: float) -> np.ndarray:
    """Q_r(tau) = integral_0^tau e^{M' t} r' r e^{M t} dt for each row r, shape (K, nw, nw).

    One matrix exponential (Van Loan): the block matrix with -M' K times on the diagonal, M
    last, and r' r coupling each -M' block to M; then Q_r = F_MM' F_rM.
    """
    K, nw = rows.shape
    big = np.zeros(((K + 1) * nw, (K + 1) * nw))
    for i in range(K):
        big[i * nw:(i + 1) * nw, i * nw:(i + 1) * nw] = -M.T
        big[i * nw:(i + 1) * nw, K * nw:] = np.outer(rows[i], rows[i])
    big[K * nw:, K * nw:] = M
    F = scipy.linalg.expm(big * tau)
    E = F[K * nw:, K * nw:]
    Q = np.stack([E.T @ F[i * nw:(i + 1) * nw, K * nw:] for i in range(K)])
    return 0.5 * (Q + Q.transpose(0, 2, 1))


def step_correction(M, rows, delta: float, events) -> tuple[np.ndarray, np.ndarray]:
    """The exact change of the period integrals when steps fall inside a period.

    ``events`` lists (tau, j): the state w_j (an exosystem state) jumps by 1 at tau in
    (0, delta). With the period's start state w, the integral of (r w(t))^2 becomes
    w' Q(delta) w + 2 a . w + q, where (e_j the unit vector of w_j)

        a = sum_j E(tau_j)' Q(delta - tau_j) e_j,
        q = sum_j e_j' Q(delta - tau_j) e_j + 2 sum_{i<j} e_i' E(tau_j - tau_i)' Q(delta - tau_j) e_j.

    Returns (a (K, nw), q (K,)).
    """
    K, nw = rows.shape
    a = np.zeros((K, nw))
    q = np.zeros(K)
    events = sorted(events)
    for jx, (tau_j, j) in enumerate(events):
        Qj = period_gramians(M, rows, delta - tau_j)            # (K, nw, nw)
        a += np.einsum("ab,kbc->kac", scipy.linalg.expm(M * tau_j).T, Qj)[:, :, j]
        q += Qj[:, j, j]
        for tau_i, i in events[:jx]:
            Ei = scipy.linalg.expm(M * (tau_j - tau_i))[:, i]      # E(tau_j - tau_i) e_i
            q += 2.0 * np.einsum("a,kab->kb", Ei, Qj)[:, j]
    return a, q


# --------------------------------------------------------------------------------------------
# the accumulator shared by single runs and batches
# --------------------------------------------------------------------------------------------
class WindowAccumulator:
    """Sums of every metric of :data:`METRICS` over the window, chunk by chunk, for a set of
    cases (one for a single run, a group for a batch); memory does not grow with the run.

    Parameters
    ----------
    rows : (4, nw) or (cases, 4, nw)
        Output rows of :func:`held_system` (v, y, s, d - d_est) on w = [x; z; u; d_est], one
        set for every case or one per case (a batch whose cases differ in the surface c or in
        the disturbance's output h, e.g. a step's amplitude).
    Q : (cases, 4, nw, nw) or None
        :func:`period_gramians` per case over delta; None: the continuous metrics are given
        later with :meth:`set_continuous` (a disturbance without exosystem).
    k_start, k_stop : ndarray of int (cases,)
        The window's periods (:func:`window_indices`).
    delta : ndarray (cases,) [s]
    corrections : dict
        sample index -> (cases, a (n, 4, nw), q (n, 4)) of :func:`step_correction`.
    length : float
        Arm length [m] (for ``beyond_small_deflection``).
    band : float
        Settling band on the tip [m].
    max_frequency : ndarray (cases,)
        Highest disturbance sine frequency [rad/s] (for ``aliased``).
    """

    def __init__(self, rows, Q, k_start, k_stop, delta, corrections, length, band,
                 max_frequency):
        nc = len(delta)
        self.rows, self.Q, self.corrections = rows, Q, corrections
        # Q as one (cases, nw, 4 nw) block [Q_0 | Q_1 | Q_2 | Q_3], for one product per chunk
        self.Qcat = None if Q is None else np.ascontiguousarray(
            Q.transpose(0, 2, 1, 3).reshape(Q.shape[0], Q.shape[2], -1))
        self.k_start, self.k_stop = np.asarray(k_start), np.asarray(k_stop)
        self.delta = np.asarray(delta, dtype=float)
        self.length, self.band = float(length), float(band)
        self.max_frequency = np.asarray(max_frequency, dtype=float)
        self.iu = rows.shape[-1] - 2
        self.sums = {name: np.zeros(nc) for name in
                     ("int0", "int1", "int2", "int3", "sq0", "sq1", "sq2", "sq3", "u2", "tv")}
        self.peaks = np.zeros((3, nc))
        self.overshoot = np.zeros(nc)
        self.max_vib = np.zeros(nc)
        self.last_out = np.full(nc, -1)                      # last sample with |y| > band
        self.u_last = np.full(nc, np.nan)                    # last torque of the previous chunk
        self.continuous = None

    def add(self, k0: int, bw) -> None:
        """Rows k0 .. k0 + L - 1 of the first na cases: w = [x; z; u; d_est] at the sample
        instants, shape (L, na, nw)."""
        L, na, _ = bw.shape
        kk = (k0 + np.arange(L))[:, None]
        if self.rows.ndim == 2:                               # (L, na, 4): v, tip, s, e
            y = bw @ self.rows.T
        else:                                                 # each case with its own rows
            y = np.matmul(bw.transpose(1, 0, 2), self.rows[:na].transpose(0, 2, 1)).transpose(1, 0, 2)
        vib, tip, e = y[:, :, 0], y[:, :, 1], y[:, :, 3]
        bu, bde = bw[:, :, self.iu], bw[:, :, self.iu + 1]
        # over the whole run: settling and the small-deflection flag
        outside = np.abs(tip) > self.band
        hit = outside.any(axis=0)
        last = L - 1 - np.argmax(outside[::-1], axis=0)
        self.last_out[:na] = np.where(hit, k0 + last, self.last_out[:na])
        self.max_vib[:na] = np.maximum(self.max_vib[:na], np.max(np.abs(vib), axis=0))
        ks, ke = self.k_start[:na], self.k_stop[:na]
        inwin = (kk >= ks) & (kk < ke)
        if inwin.any():
            m = inwin.astype(float)
            msum = lambda v: np.einsum("lc,lc->c", m, v)         # window sum over the rows
            sums = self.sums
            for i in range(4):
                sums[f"sq{i}"][:na] += msum(y[:, :, i] ** 2)
            if self.Q is not None:
                # the four quadratic forms w' Q_r w at once: one batched product per chunk
                wc = np.ascontiguousarray(bw.transpose(1, 0, 2))          # (na, L, nw)
                nw = wc.shape[2]
                wQ = np.matmul(wc, self.Qcat[:na]).reshape(na, L, 4, nw)
                quad = np.einsum("clrj,clj->lcr", wQ, wc, optimize=True)  # (L, na, 4)
                for r in range(L):
                    hitc = self.corrections.get(k0 + r)
                    if hitc is not None:
                        cases, a, q = hitc
                        sel = cases < na
                        c_, a_, q_ = cases[sel], a[sel], q[sel]
                        quad[r, c_] += 2.0 * np.einsum("crj,cj->cr", a_, bw[r, c_]) + q_
                for i in range(4):
                    sums[f"int{i}"][:na] += msum(quad[:, :, i])
            sums["u2"][:na] += msum(bu * bu)
            # total variation of u inside the window, continuing from the previous chunk
            prev = np.vstack([self.u_last[None, :na], bu[:-1]])
            before = (np.zeros((1, na), bool) if k0 == 0 else
                      ((k0 - 1 >= ks) & (k0 - 1 < ke))[None])
            pair = inwin & np.vstack([before, inwin[:-1]])
            sums["tv"][:na] += np.sum(np.where(pair, np.abs(bu - prev), 0.0), axis=0)
            for i, v in enumerate((vib, tip, e)):
                self.peaks[i, :na] = np.maximum(self.peaks[i, :na], np.max(m * np.abs(v), axis=0))
            self.overshoot[:na] = np.maximum(self.overshoot[:na],
                                             estimate_overshoot(e + bde, bde, where=inwin, axis=0))
        self.u_last[:na] = bu[-1]

    def set_continuous(self, integrals) -> None:
        """The four window integrals of :data:`CONTINUOUS` computed elsewhere, (4, cases)."""
        self.continuous = np.asarray(integrals, dtype=float)

    def result(self, n_samples) -> dict:
        """Every metric of :data:`METRICS` per case; ``n_samples`` the run's sample count."""
        s, dd = self.sums, self.delta
        nw = (self.k_stop - self.k_start).astype(float)
        span = nw * dd
        ints = self.continuous if self.continuous is not None else \
            np.stack([s[f"int{i}"] for i in range(4)])
        out = {name: np.sqrt(np.maximum(ints[i], 0.0) / span) for i, name in enumerate(CONTINUOUS)}
        for i, name in enumerate(("vibration", "tip", "s", "est_error")):
            out[f"{name}_samples_rms"] = np.sqrt(s[f"sq{i}"] / nw)
        out["u_rms"] = np.sqrt(s["u2"] / nw)
        out["effort"] = s["u2"] * dd
        out["chattering"] = s["tv"] / span
        out["vibration_peak"], out["tip_peak"], out["est_error_peak"] = self.peaks
        out["est_overshoot"] = self.overshoot
        n_samples = np.asarray(n_samples)
        nxt = self.last_out + 1
        out["settling_time"] = np.where(nxt < n_samples, nxt * dd, np.nan)
        out["aliased"] = (self.max_frequency > np.pi / dd).astype(float)
        out["beyond_small_deflection"] = (self.max_vib > SMALL_DEFLECTION * self.length).astype(float)
        return {name: out[name] for name in METRICS}


# --------------------------------------------------------------------------------------------
# a single run
# --------------------------------------------------------------------------------------------
def compute_metrics(result, window=None, band: float = 1e-3) -> dict:
    """Every metric of :data:`METRICS` of a :class:`~flexarm_lib.simulator.SimulationResult`.

    Parameters
    ----------
    window : (t0, t1), optional
        Time window [s]: the periods whose sample instant lies in [t0, t1) (the module's table);
        default the whole run.
    band : float
        Settling band on the tip displacement [m] (default 1 mm, as in batches).

    Returns
    -------
    dict
        name -> float, the table of :mod:`flexarm_lib.metrics` (flags 1.0 / 0.0).

    Raises
    ------
    MetricsError
        For a window that holds no sample instant of the run, or a band that is not positive.
    """
    if isinstance(band, bool) or not isinstance(band, (int, float, np.floating)) or \
            not (math.isfinite(band) and band > 0):
        raise MetricsError(f"band must be a positive settling band in m, got {band!r}")
    delta, N = float(result.delta), len(result.t_k)
    k0, k1 = window_indices(window, delta, N)
    plant, dist, c = result.plant, result.dist, result.c
    exact = not dist.functions
    x = np.asarray(result.x_k)[:N]
    if exact:
        G, h = dist.generator(), dist.output()
        z = dist.state(result.t_k).reshape(N, -1)
    else:                               # no exosystem: d itself as a one-state "exosystem"
        G, h = np.zeros((1, 1)), np.ones(1)
        z = np.asarray(result.d_k, dtype=float)[:, None]
    A, B, C_tip, length = plant.A, plant.B, plant.C[0], plant.params.length
    C_vib = C_tip.copy()
    C_vib[0] -= length
    cc = np.asarray(c, dtype=float)
    M, rows = held_system(A, B, cc, C_vib, C_tip, G, h)
    w = np.concatenate([x, z, np.asarray(result.u_k)[:, None],
                        np.asarray(result.d_est_k)[:, None]], axis=1)
    corrections = {}
    Q = None
    if exact:
        Q = period_gramians(M, rows, delta)[None]
        n = A.shape[0]
        by_period: dict = {}
        for k, tau, col in dist.step_events(delta, N):
            if tau > 0:
                by_period.setdefault(k, []).append((tau, n + col))
        for k, ev in by_period.items():
            a, q = step_correction(M, rows, delta, ev)
            corrections[k] = (np.array([0]), a[None], q[None])
    acc = WindowAccumulator(rows, Q, [k0], [k1], [delta], corrections, length, band,
                            [getattr(result, "max_frequency", 0.0)])
    acc.add(0, w[:, None, :])
    if not exact:
        acc.set_continuous(_fine_grid_integrals(result, k0, k1)[:, None])
    return {name: float(v[0]) for name, v in acc.result(N).items()}


def _fine_grid_integrals(result, k0, k1) -> np.ndarray:
    """The four continuous integrals by the trapezoid rule on the fine grid over
    [T_k0, T_k1] (a disturbance without exosystem)."""
    t = result.t
    lo, hi = k0 * result.delta, k1 * result.delta
    sel = (t >= lo - 1e-12 * max(1.0, lo)) & (t <= hi + 1e-12 * max(1.0, hi))
    tt = t[sel]
    e = (result.d - result.d_est)[sel]
    return np.array([np.trapezoid(v[sel] ** 2, tt) if hasattr(np, "trapezoid")
                     else np.trapz(v[sel] ** 2, tt)
                     for v in (result.vibration, result.tip, result.s)] +
                    [np.trapezoid(e ** 2, tt) if hasattr(np, "trapezoid") else np.trapz(e ** 2, tt)])


def aliased(result) -> bool:
    """True when a disturbance sine lies above the Nyquist frequency pi / delta [rad/s]: the
    estimator's averages then see an aliased, slower sinusoid and can do worse than no estimate."""
    return bool(result.max_frequency > np.pi / result.delta)


def beyond_small_deflection(result) -> bool:
    """True when the elastic tip deflection at a sample instant of the run exceeds
    SMALL_DEFLECTION times the length: the linear model (1)-(2) no longer describes that arm;
    read the numbers as a sign of failure, not as a prediction."""
    every = (len(result.t) - 1) // len(result.t_k)
    vib = result.vibration[::every][:len(result.t_k)]
    return bool(np.max(np.abs(vib)) > SMALL_DEFLECTION * result.length)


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
