"""Sampled-data simulation: a digital controller, a zero-order hold and the linear arm.

The controller acts at the sample instants T_k = k delta; its torque is held over
[T_k, T_k + delta). Between samples the plant x' = A x + B (u + d) is propagated exactly with
its matrix exponential:

    x(T_k + tau) = e^{A tau} x(T_k) + Gamma(tau) u_k + integral_0^tau e^{A(tau - s)} B d(T_k + s) ds,

where Gamma(tau) = integral_0^tau e^{A s} B ds. The disturbance integral is exact for sinusoids
(an exosystem [sin, cos] appended to the matrix exponential) and for steps (the period that
contains the step is split at it); for an arbitrary function of time it is computed by
Gauss-Legendre quadrature, 4 nodes on every sub-interval of length delta / substeps (exact for
polynomials of degree 7 on each, so the error is of order (w h)^8 for a smooth d of
frequency w).

By default the controller sees the exact rigid and first-mode states [q0, q0', q1, q1'].
Because the modes of an :class:`~flexarm_lib.models.ArmModel` are decoupled, the closed loop then
involves only those four states: they are stepped in plain Python, and the higher modes, driven
by the now known torque, are computed afterwards in one vectorised pass. A ``measure`` function
(sensor models) switches to the general loop over the full state.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg
import scipy.signal

from ._checks import check_memory, finite_number, integer, real_array
from .closedloop import closed_loop
from .controllers import CONTROLLER_MEMBERS, SampledController
from .disturbances import Disturbance, as_disturbance, evaluate_function
from .exceptions import FlexarmError
from .models import ArmModel

__all__ = ["DIVERGENCE_LIMIT", "SimulationError", "Discretisation", "zoh", "augmented",
           "discretise", "disturbance_response", "SimulationResult", "simulate"]

DIVERGENCE_LIMIT = 1e4          # |state| beyond this (rad, m, modal units) is a divergence
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(4)


class SimulationError(FlexarmError):
    """Bad simulation input, or a run that diverged."""


# --------------------------------------------------------------------------------------------
# discretisation
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Discretisation:
    """Matrix exponentials of the plant on the fine grid h = delta / substeps.

    phi[j] = e^{A j h}, gamma[j] = Gamma(j h), j = 0..substeps.
    """

    A: np.ndarray
    B: np.ndarray
    delta: float
    substeps: int
    phi: np.ndarray
    gamma: np.ndarray

    @property
    def h(self) -> float:
        return self.delta / self.substeps


def zoh(A: np.ndarray, B: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{A tau}, Gamma(tau)) from one augmented matrix exponential."""
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, B[:, 0]
    E = scipy.linalg.expm(M * tau)
    return E[:n, :n], E[:n, n]


def augmented(A: np.ndarray, B: np.ndarray, dist: Disturbance) -> np.ndarray:
    """The plant with the disturbance's exosystem appended, state [x; z]:

        [x; z]' = [[A, B h], [0, G]] [x; z],

    with G, h the generator and output row of ``dist`` (:meth:`Disturbance.generator`). Its
    matrix exponential integrates the disturbance's parts exactly.
    """
    n, ne = A.shape[0], dist.n_states
    M = np.zeros((n + ne, n + ne))
    M[:n, :n] = A
    M[:n, n:] = np.outer(B[:, 0], dist.output())
    M[n:, n:] = dist.generator()
    return M


def discretise(A, B, delta: float, substeps: int) -> Discretisation:
    """Fine-grid matrix exponentials (powers of the one-substep exponential)."""
    n = A.shape[0]
    ph, gh = zoh(A, B, delta / substeps)
    phi = np.empty((substeps + 1, n, n))
    gam = np.empty((substeps + 1, n))
    phi[0], gam[0] = np.eye(n), 0.0
    for j in range(1, substeps + 1):
        phi[j] = ph @ phi[j - 1]
        gam[j] = ph @ gam[j - 1] + gh
    return Discretisation(A, B, delta, substeps, phi, gam)


def disturbance_response(disc: Discretisation, dist: Disturbance, n_periods: int) -> np.ndarray:
    """W[k, j] = integral_0^{j h} e^{A(j h - s)} B d(k delta + s) ds, shape (N, substeps + 1, n).

    The open-loop part of the state update; it does not depend on the controller, so it is
    computed for all periods at once. The parts with an exosystem are exact: W[k, j] =
    P_j z(T_k) with P_j the plant rows of e^{M j h} (M of :func:`augmented`) and z(T_k) in
    closed form; a step inside a period adds P(j h - tau) from the instant it falls at
    (:meth:`Disturbance.step_events`). Functions of time by Gauss-Legendre quadrature.
    """
    A, B, delta, m = disc.A, disc.B, disc.delta, disc.substeps
    n, h = A.shape[0], disc.h
    W = np.zeros((n_periods, m + 1, n))
    T = np.arange(n_periods) * delta
    if dist.parts:
        M = augmented(A, B, dist)
        Eh = scipy.linalg.expm(M * h)
        E = np.eye(M.shape[0])
        P = np.zeros((m + 1, n, dist.n_states))
        for j in range(1, m + 1):
            E = Eh @ E
            P[j] = E[:n, n:]
        W += np.einsum("jab,kb->kja", P, dist.state(T))
        for k, tau, col in dist.step_events(delta, n_periods):
            if tau > 0:
                for j in range(1, m + 1):
                    if j * h > tau:
                        W[k, j] += scipy.linalg.expm(M * (j * h - tau))[:n, n + col]
    if dist.functions:
        ph_h = disc.phi[1]
        tau = 0.5 * h * (_GL_NODES + 1.0)
        G = np.array([zoh(A, B, h - t)[0] @ B[:, 0] for t in tau])       # (4, n)
        wq = 0.5 * h * _GL_WEIGHTS
        times = T[:, None, None] + (np.arange(m) * h)[None, :, None] + tau[None, None, :]
        dvals = sum(evaluate_function(f, times) for f in dist.functions)   # (N, m, 4)
        contrib = np.einsum("kjq,q,qn->kjn", dvals, wq, G)
        acc = np.zeros((n_periods, n))
        for j in range(1, m + 1):
            acc = acc @ ph_h.T + contrib[:, j - 1]
            W[:, j] += acc
    return W


# --------------------------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class SimulationResult:
    """A simulated run.

    Fine grid (sample instants and ``substeps`` points inside each period):
    ``t`` [s], ``x`` (len(t), 2n+2), ``tip`` [m], ``hub_angle`` [rad], ``u`` (held torque) [N m],
    ``d`` (true disturbance) [N m], ``d_est`` (held estimate) [N m], ``s`` (surface).
    At the sample instants T_k, k = 0..N-1: ``t_k``, ``x_k``, ``u_k``, ``s_k``, ``d_est_k``,
    ``d_avg_k`` (the estimator's average (13), NaN where there is none), ``d_k`` = d(T_k).
    ``diverged_at`` [s]: None, or (a run with ``on_divergence="nan"``) the end of the period
    where the state left :data:`DIVERGENCE_LIMIT`; every sample from that period on is NaN.
    """

    t: np.ndarray
    x: np.ndarray
    tip: np.ndarray
    hub_angle: np.ndarray
    u: np.ndarray
    d: np.ndarray
    d_est: np.ndarray
    s: np.ndarray
    t_k: np.ndarray
    x_k: np.ndarray
    u_k: np.ndarray
    s_k: np.ndarray
    d_est_k: np.ndarray
    d_avg_k: np.ndarray
    d_k: np.ndarray
    delta: float
    controller: str
    disturbance: str
    length: float
    max_frequency: float = 0.0      # highest sine frequency of the disturbance [rad/s] (NaN: unknown)
    plant: ArmModel | None = None   # the simulated plant, the disturbance and the surface row c:
    dist: Disturbance | None = None  # what the exact metrics integrate (flexarm_lib.metrics)
    c: tuple | None = None
    diverged_at: float | None = None  # [s] the end of the period where the state diverged

    @property
    def vibration(self) -> np.ndarray:
        """Elastic tip deflection sum phi_i(l) q_i [m] on the fine grid (tip minus l q0)."""
        return self.tip - self.length * self.x[:, 0]

    @property
    def t_final(self) -> float:
        return float(self.t[-1])

    def metrics(self, window: tuple[float, float] | None = None, band: float = 1e-3) -> dict:
        """Metrics of the run; see :func:`flexarm_lib.metrics.compute_metrics`."""
        from .metrics import compute_metrics
        return compute_metrics(self, window=window, band=band)


# --------------------------------------------------------------------------------------------
# simulate
# --------------------------------------------------------------------------------------------
def _check_inputs(plant, controller, t_final, x0, substeps):
    if not isinstance(plant, ArmModel):
        raise SimulationError("plant must be an ArmModel (arm_model(...) or control_model(...))")
    if not isinstance(controller, SampledController):
        missing = [m for m in CONTROLLER_MEMBERS if not hasattr(controller, m)]
        raise SimulationError(f"controller must be a digital controller such as SMC(model) or "
                              f"SMCDE(model) (a DigitalController); {controller!r} lacks "
                              f"{', '.join(missing)}")
    t_final = finite_number("t_final", t_final, SimulationError, positive=True, unit="s")
    delta = controller.delta
    if not (math.isfinite(delta) and 0 < delta <= t_final):
        raise SimulationError(f"the controller's delta must be in (0, t_final = {t_final}] s, got {delta!r}")
    n_periods = int(math.floor(t_final / delta + 1e-9))
    if n_periods > 2_000_000:
        raise SimulationError(f"t_final / delta = {n_periods} periods is too many (at most 2e6)")
    nx = plant.n_states
    if x0 is None:
        x0 = np.zeros(nx)
    x0 = real_array("x0", x0, SimulationError).reshape(-1)
    if x0.shape != (nx,):
        raise SimulationError(
            f"x0 must have {nx} entries (the plant's state {plant.state_names}), got {x0.size}")
    if not np.all(np.isfinite(x0)):
        raise SimulationError("x0 must be finite")
    substeps = integer("substeps", substeps, 1, 1000, SimulationError)
    # the fine-grid arrays (disturbance response, states, outputs): refuse before allocating
    check_memory(8.0 * n_periods * (substeps + 1) * (3 * nx + 8),
                 f"a run of {t_final:g} s at delta = {delta:g} s with {substeps} output points per period",
                 "shorten t_final, or use fewer output points per period (substeps), or a larger delta")
    return t_final, delta, n_periods, x0


def _diverged(t):
    return SimulationError(
        f"the run diverged at t = {t:.4g} s (a state exceeded {DIVERGENCE_LIMIT:g}): the "
        f"closed loop is unstable for these settings")


def simulate(plant: ArmModel, controller, t_final: float, x0=None, disturbance=None,
             substeps: int = 10, measure=None, torque_limit: float | None = None,
             on_divergence: str = "raise") -> SimulationResult:
    """Run ``controller`` on ``plant`` from ``x0`` for ``t_final`` seconds.

    Parameters
    ----------
    plant : ArmModel
        Any model of :mod:`flexarm_lib.models` (one or n flexible modes).
    controller : SampledController
        SMC, SMCDE, SMCPE or any object with what
        :class:`~flexarm_lib.controllers.SampledController` (the run part of
        :class:`~flexarm_lib.controllers.DigitalController`) names (``delta``, ``surface``, ``s``,
        ``d_est``, ``d_avg``, ``reset``, ``step``, ``applied``, ``describe``); anything else is
        refused with the list of what it lacks. Its ``delta`` [s] is the sampling period.
    t_final : float
        Duration [s]; the run covers floor(t_final / delta) whole periods.
    x0 : array, optional
        Initial plant state, 2n + 2 entries in the order of ``plant.state_names``; default 0.
    disturbance : Disturbance, callable of t, or None
        Torque disturbance d(t) [N m].
    substeps : int
        Points per period on the fine output grid (1..1000).
    measure : callable, optional
        ``measure(k, x_full, u_applied) -> x4`` gives the controller's view of the state at
        sample k; ``u_applied`` is the torque actually applied over the last period (0 at
        k = 0), what an observer needs. Default: the exact [q0, q0', q1, q1'].
    torque_limit : float, optional
        Actuator limit [N m]: the applied torque is clipped to +/- torque_limit.
    on_divergence : {"raise", "nan"}
        What a run whose state exceeds :data:`DIVERGENCE_LIMIT` does: raise SimulationError
        (default), or stop there and return a result whose samples from that period on are NaN,
        with ``diverged_at`` [s] set (its metrics are then NaN): a loop over perturbed plants or
        sensor settings can record the failure instead of catching it.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        For bad input, or when the run diverges (unless ``on_divergence="nan"``).

    Examples
    --------
    >>> import numpy as np
    >>> import flexarm_lib as fl
    >>> params = fl.load_parameters("table1_calibrated")
    >>> plant, cm = fl.arm_model(params, 3), fl.control_model(params)
    >>> x0 = np.zeros(plant.n_states); x0[0] = 0.1          # 0.1 rad from the target
    >>> r = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 2.0, x0, fl.sine_disturbance(0.5, 4.15))
    >>> r.t_k.size, r.controller
    (2000, 'SMCDE: k = 0.45 N m, sat(s/0.05), delta = 1 ms, Taylor order 1')
    >>> bool(r.metrics(window=(1.0, 2.0))["est_error_rms"] < 0.01)   # [N m], of a 0.5 N m sine
    True
    """
    t_final, delta, N, x0 = _check_inputs(plant, controller, t_final, x0, substeps)
    if on_divergence not in ("raise", "nan"):
        raise SimulationError(f"on_divergence must be 'raise' or 'nan', got {on_divergence!r}")
    if measure is not None:
        import inspect
        try:
            inspect.signature(measure).bind(0, x0, 0.0)
        except TypeError:
            raise SimulationError(f"measure must be a function measure(k, x, u) -> 4 states "
                                  f"(sample index, plant state, applied torque), or None, got "
                                  f"{measure!r}") from None
        except ValueError:          # a builtin without a signature: let the call decide
            pass
    if torque_limit is not None:
        torque_limit = finite_number("torque_limit", torque_limit, SimulationError, positive=True,
                                     unit="N m")
    dist = as_disturbance(disturbance)
    disc = discretise(plant.A, plant.B, delta, substeps)
    W = disturbance_response(disc, dist, N)
    controller.reset()
    if measure is not None and hasattr(measure, "reset"):
        measure.reset()
    nx = plant.n_states
    U = np.empty(N)
    S = np.empty(N)
    DE = np.empty(N)
    DA = np.empty(N)
    U[:] = S[:] = DE[:] = DA[:] = np.nan
    if measure is None:
        X, bad = _loop_decoupled(plant, controller, disc, W, x0, U, S, DE, DA, torque_limit)
    else:
        X, bad = _loop_general(controller, disc, W, x0, U, S, DE, DA, torque_limit, measure)
    if bad is not None:
        if on_divergence == "raise":
            raise _diverged((bad + 1) * delta)
        U[bad + 1:] = S[bad + 1:] = DE[bad + 1:] = DA[bad + 1:] = np.nan
    # fine grid
    P2 = disc.phi.transpose(2, 0, 1).reshape(nx, (substeps + 1) * nx)      # P2[b, j n + a] = phi[j, a, b]
    xf = (X[:-1] @ P2).reshape(N, substeps + 1, nx) + U[:, None, None] * disc.gamma[None] + W
    x_fine = np.concatenate([xf[:, :substeps].reshape(N * substeps, nx), X[-1:]], axis=0)
    t_fine = (np.arange(N)[:, None] * delta + np.arange(substeps)[None, :] * disc.h).reshape(-1)
    t_fine = np.append(t_fine, N * delta)
    hold = lambda v: np.append(np.repeat(v, substeps), v[-1])
    y = x_fine @ plant.C.T
    c = np.array(controller.surface.c)
    t_k = np.arange(N) * delta
    return SimulationResult(
        t=t_fine, x=x_fine, tip=y[:, 0], hub_angle=y[:, 1], u=hold(U), d=dist(t_fine),
        d_est=hold(DE), s=x_fine[:, :4] @ c, t_k=t_k, x_k=X, u_k=U, s_k=S, d_est_k=DE,
        d_avg_k=DA, d_k=dist(t_k), delta=delta, controller=controller.describe(),
        disturbance=dist.describe(), length=plant.params.length,
        max_frequency=dist.max_frequency, plant=plant, dist=dist, c=tuple(c.tolist()),
        diverged_at=None if bad is None else (bad + 1) * delta)


def _loop_general(controller, disc, W, x0, U, S, DE, DA, lim, measure):
    """The closed loop (:func:`~flexarm_lib.closedloop.closed_loop`) on the full state, with
    the exact discretisation as its plant propagator. Returns (X, index of the diverging sample
    or None)."""
    N = len(U)
    X = np.full((N + 1, len(x0)), np.nan)
    Phi, Gam, Wm = disc.phi[-1], disc.gamma[-1], W[:, -1]
    state = [x0.copy()]

    def sense(k):
        x = X[k] = state[0]
        y = measure(k, x, U[k - 1] if k else 0.0)
        if k == 0:
            _check_measurement(y)
        return y

    def record(k, u):
        U[k], S[k], DE[k], DA[k] = u, controller.s, controller.d_est, controller.d_avg

    def propagate(k, u):
        state[0] = Phi @ state[0] + Gam * u + Wm[k]

    def check(k):
        return not np.all(np.abs(state[0]) < DIVERGENCE_LIMIT)

    bad = closed_loop(controller, 0, N, sense, propagate, lim, record, check)
    if bad is None:
        X[N] = state[0]
    return X, bad


def _check_measurement(y) -> None:
    """The first value of a ``measure`` function: four finite numbers (the control model's
    state), refused otherwise before the controller sees it."""
    try:
        arr = real_array("measure(k, x, u)", y, SimulationError)
    except SimulationError:
        raise SimulationError(f"measure(k, x, u) must return the 4 control-model states "
                              f"(q0, q0_dot, q1, q1_dot) as numbers, got {y!r}") from None
    if arr.shape != (4,):
        raise SimulationError(f"measure(k, x, u) must return the 4 control-model states "
                              f"(q0, q0_dot, q1, q1_dot), got shape {arr.shape}")


def _loop_decoupled(plant, controller, disc, W, x0, U, S, DE, DA, lim):
    """The closed loop (:func:`~flexarm_lib.closedloop.closed_loop`) with the fast plant
    propagator: the four states [q0, q0', q1, q1'] the controller sees, in plain Python floats
    (a step is a handful of multiplications, where numpy's per-call overhead would dominate);
    the higher modes afterwards, driven by the now known torque. Returns (X, index of the
    diverging sample or None)."""
    N = len(U)
    Phi, Gam = disc.phi[-1], disc.gamma[-1]
    p = Phi[:4, :4].tolist()
    (p00, p01, p02, p03), (p10, p11, p12, p13), (p20, p21, p22, p23), (p30, p31, p32, p33) = p
    g0, g1, g2, g3 = Gam[:4].tolist()
    w4 = W[:, -1, :4].tolist()
    X4 = [tuple(x0[:4].tolist())]
    big = DIVERGENCE_LIMIT
    Ul, Sl, DEl, DAl = [], [], [], []
    rec_u, rec_s, rec_de, rec_da = Ul.append, Sl.append, DEl.append, DAl.append
    sense = X4.__getitem__

    def advance(k, u):
        # record, propagate and check in one call: three Python calls per sample cost the fast
        # path about a fifth of its time
        rec_u(u)
        rec_s(controller.s)
        rec_de(controller.d_est)
        rec_da(controller.d_avg)
        x0_, x1, x2, x3 = X4[k]
        wk = w4[k]
        y0 = p00 * x0_ + p01 * x1 + p02 * x2 + p03 * x3 + g0 * u + wk[0]
        y1 = p10 * x0_ + p11 * x1 + p12 * x2 + p13 * x3 + g1 * u + wk[1]
        y2 = p20 * x0_ + p21 * x1 + p22 * x2 + p23 * x3 + g2 * u + wk[2]
        y3 = p30 * x0_ + p31 * x1 + p32 * x2 + p33 * x3 + g3 * u + wk[3]
        X4.append((y0, y1, y2, y3))
        return not (-big < y0 < big and -big < y1 < big and -big < y2 < big and -big < y3 < big)

    bad = closed_loop(controller, 0, N, sense, advance, lim)
    n = len(Ul)
    U[:n], S[:n], DE[:n], DA[:n] = Ul, Sl, DEl, DAl
    X = np.full((N + 1, plant.n_states), np.nan)
    X[:len(X4), :4] = X4
    # higher modes: x_{k+1} = Phi_i x_k + Gamma_i u_k + w_k, one 2x2 block each, diagonalised
    for i in range(1, plant.n_modes):
        sl = slice(2 + 2 * i, 4 + 2 * i)
        lam, V = np.linalg.eig(Phi[sl, sl])
        Vinv = np.linalg.inv(V)
        drive = (np.outer(U, Gam[sl]) + W[:, -1, sl]) @ Vinv.T         # (N, 2) complex
        z0 = Vinv @ x0[sl]
        Z = np.empty((N + 1, 2), dtype=complex)
        Z[0] = z0
        for r in range(2):
            Z[1:, r], _ = scipy.signal.lfilter([1.0], [1.0, -lam[r]], drive[:, r], zi=[lam[r] * z0[r]])
        X[:, sl] = (Z @ V.T).real
    if bad is not None:                  # the four states diverged: nothing after is a number
        X[bad + 1:] = np.nan
        return X, bad
    if not np.all(np.abs(X) < big):      # a higher mode diverged
        bad = int(np.argmax(np.any(np.abs(X) >= big, axis=1)))
        X[bad:] = np.nan
        return X, bad - 1
    return X, None
