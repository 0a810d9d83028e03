"""Flexible modes of an Euler-Bernoulli beam on a rotating hub (the phi_i of (1)-(2)).

The beam occupies 0 <= x <= l, is pinned to a hub of inertia I_h at x = 0 and is free at the
tip. Deflection is measured in the fixed frame (unconstrained modes), so the rigid mode is
phi_0(x) = x and each flexible mode solves

    EI phi'''' = rho A omega^2 phi,
    phi(0) = 0,   EI phi''(0) = -omega^2 I_h phi'(0),   phi''(l) = phi'''(l) = 0.

With beta^4 = rho A omega^2 / EI, lambda = beta l and the inertia ratio r = I_h / (rho A l^3),
the characteristic equation is (derived step by step in ``notebooks/01_beam_modes.ipynb``)

    cos(lambda) sinh(lambda) - sin(lambda) cosh(lambda) - r lambda^3 (1 + cos(lambda) cosh(lambda)) = 0.

r = 0 gives the pinned-free beam, tan(lambda) = tanh(lambda); r -> infinity the clamped-free
beam, 1 + cos(lambda) cosh(lambda) = 0. The i-th root moves monotonically between the two,
lambda_i(clamped) <= lambda_i(r) <= lambda_i(pinned), which gives a bracket for each root.

Normalisation (fixed by B in (2)): integral(rho A phi_i phi_j dx) + I_h phi_i'(0) phi_j'(0)
= I_t delta_ij, with I_t = I_h + rho A l^3 / 3. Sign convention: phi_i'(0) > 0.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq

from ._checks import finite_number, freeze_arrays, integer, real_array
from .parameters import ArmParameters, ParameterError

__all__ = ["MAX_MODES", "characteristic_function", "clamped_free_roots",
           "pinned_free_roots", "characteristic_roots", "ModeSet", "hub_beam_modes",
           "rayleigh_quotient", "fem_frequencies", "calibrate_hub_inertia",
           "frequencies_vs_hub_inertia"]

MAX_MODES = 50
_QUAD_NODES, _QUAD_WEIGHTS = np.polynomial.legendre.leggauss(160)


# --------------------------------------------------------------------------------------------
# characteristic equation
# --------------------------------------------------------------------------------------------
def characteristic_function(beta_l, ratio):
    """Left side of the characteristic equation, scaled to stay O(1).

    Parameters
    ----------
    beta_l : float or array
        lambda = beta l [-].
    ratio : float
        r = I_h / (rho A l^3) [-], >= 0.

    Returns
    -------
    float or array
        [cos(lam) tanh(lam) - sin(lam) - r lam^3 (sech(lam) + cos(lam))] / (1 + r lam^3),
        which is the characteristic function divided by cosh(lam) (1 + r lam^3); it has the
        same roots for lam > 0 and no poles.
    """
    lam = np.asarray(beta_l, dtype=float)
    rl3 = ratio * lam**3
    value = (np.cos(lam) * np.tanh(lam) - np.sin(lam)
             - rl3 * (1.0 / np.cosh(lam) + np.cos(lam))) / (1.0 + rl3)
    return value if value.ndim else float(value)


def clamped_free_roots(n: int) -> np.ndarray:
    """First n roots of 1 + cos(lam) cosh(lam) = 0 (the r -> infinity limit)."""
    f = lambda lam: math.cos(lam) + 1.0 / math.cosh(lam)
    return np.array([brentq(f, (i - 1) * math.pi + 1e-12 if i > 1 else 1e-9, i * math.pi,
                            xtol=1e-15, rtol=1e-15) for i in range(1, n + 1)])


def pinned_free_roots(n: int) -> np.ndarray:
    """First n positive roots of tan(lam) = tanh(lam) (the r = 0 limit)."""
    f = lambda lam: math.sin(lam) - math.cos(lam) * math.tanh(lam)
    return np.array([brentq(f, i * math.pi, i * math.pi + math.pi / 2, xtol=1e-15, rtol=1e-15)
                     for i in range(1, n + 1)])


def characteristic_roots(ratio: float, n_modes: int) -> np.ndarray:
    """The first n_modes positive roots lambda_i = beta_i l of the characteristic equation.

    Each root is bracketed by its clamped-free and pinned-free limits and refined with Brent's
    method, so no root is missed or found twice.

    Parameters
    ----------
    ratio : float
        r = I_h / (rho A l^3) >= 0.
    n_modes : int
        Number of flexible modes, 1..50.
    """
    _check_n_modes(n_modes)
    ratio = finite_number("ratio", ratio, ParameterError, nonnegative=True)
    if not (math.isfinite(ratio) and ratio >= 0):
        raise ParameterError(f"inertia ratio must be a finite number >= 0, got {ratio!r}")
    lo, hi = clamped_free_roots(n_modes), pinned_free_roots(n_modes)
    if ratio == 0:
        return hi
    f = lambda lam: characteristic_function(lam, ratio)
    roots = np.empty(n_modes)
    for i in range(n_modes):
        a, b = lo[i], hi[i]
        fa, fb = f(a), f(b)
        if fa == 0.0:
            roots[i] = a
        elif fb == 0.0:
            roots[i] = b
        else:
            roots[i] = brentq(f, a, b, xtol=1e-15, rtol=1e-15)
    return roots


def _check_n_modes(n_modes) -> None:
    if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) \
            or not 1 <= n_modes <= MAX_MODES:
        raise ParameterError(f"n_modes must be an integer in 1..{MAX_MODES}, got {n_modes!r}")


# --------------------------------------------------------------------------------------------
# mode shapes
# --------------------------------------------------------------------------------------------
def _basis(lam: float, xi: np.ndarray, order: int) -> np.ndarray:
    """d^order/dxi^order of [sin(lam xi), cos(lam xi), exp(-lam xi), exp(-lam (1 - xi))].

    The decaying exponentials replace sinh/cosh so that no term grows like exp(lam): the
    shapes stay accurate for high modes.
    """
    s, c = np.sin(lam * xi), np.cos(lam * xi)
    e0, e1 = np.exp(-lam * xi), np.exp(-lam * (1.0 - xi))
    trig = [(s, c), (c, -s), (-s, -c), (-c, s)][order % 4]
    return lam**order * np.array([trig[0], trig[1], (-1) ** order * e0, e1])


def _shape_coefficients(lam: float, ratio: float) -> np.ndarray:
    """Null vector of the four boundary conditions in the stable basis (unit norm)."""
    zero, one = np.array([0.0]), np.array([1.0])
    rl3 = ratio * lam**3
    rows = np.array([
        _basis(lam, zero, 0)[:, 0],                                           # phi(0) = 0
        (_basis(lam, zero, 2)[:, 0] / lam**2 + rl3 * _basis(lam, zero, 1)[:, 0] / lam)
        / (1.0 + rl3),                                                          # hub moment
        _basis(lam, one, 2)[:, 0] / lam**2,                                     # phi''(l) = 0
        _basis(lam, one, 3)[:, 0] / lam**3,                                     # phi'''(l) = 0
    ])
    _, _, vt = np.linalg.svd(rows)
    return vt[-1]


def _slope_at_hub(a: np.ndarray, lam: float, ratio: float, length: float) -> float:
    """phi'(0) [1/m] from the shape coefficients, by the better-conditioned of two exact forms.

    Directly, phi'(0) = a . basis'(0) / l. For a heavy hub (r lambda^3 > 1) the hub barely turns
    and that is a small difference of O(1) coefficients; the hub moment balance
    EI phi''(0) = -omega^2 I_h phi'(0) gives it instead as -phi_xi''(0) / (r lambda^4 l), with
    no cancellation.
    """
    zero = np.array([0.0])
    if ratio * lam**3 <= 1.0:
        return float(a @ _basis(lam, zero, 1)[:, 0] / length)
    return float(-(a @ _basis(lam, zero, 2)[:, 0]) / (ratio * lam**4 * length))


@dataclasses.dataclass(frozen=True)
class ModeSet:
    """Flexible modes of the hub-beam arm, mass-normalised to I_t.

    Attributes
    ----------
    params : ArmParameters
        The arm the modes belong to.
    beta_l : ndarray, shape (n,)
        Roots lambda_i = beta_i l of the characteristic equation [-].
    omega : ndarray, shape (n,)
        Natural frequencies omega_i = lambda_i^2 sqrt(EI / (rho A l^4)) [rad/s].
    slope_at_hub : ndarray, shape (n,)
        phi_i'(0) [1/m times the modal coordinate scale], > 0 by convention; enters B of (2).
    tip_deflection : ndarray, shape (n,)
        phi_i(l); enters the tip row of C in (2).
    tip_slope : ndarray, shape (n,)
        phi_i'(l).
    total_inertia : float
        I_t = I_h + rho A l^3 / 3 [kg m^2], the normalisation constant.
    coefficients : ndarray, shape (n, 4)
        Coefficients of each shape in the basis of :func:`_basis`, already normalised.
    """

    params: ArmParameters
    beta_l: np.ndarray
    omega: np.ndarray
    slope_at_hub: np.ndarray
    tip_deflection: np.ndarray
    tip_slope: np.ndarray
    total_inertia: float
    coefficients: np.ndarray

    def __post_init__(self):
        freeze_arrays(self)        # shared through the models of the scenarios' cache

    @property
    def n_modes(self) -> int:
        return len(self.beta_l)

    @property
    def frequency_hz(self) -> np.ndarray:
        """omega_i / (2 pi) [Hz]."""
        return self.omega / (2 * math.pi)

    def _eval(self, x, order: int) -> np.ndarray:
        x = np.atleast_1d(real_array("x", x, ParameterError, unit="m"))
        l = self.params.length
        if np.any(x < -1e-12 * l) or np.any(x > l * (1 + 1e-12)):
            raise ParameterError(f"x must lie in [0, l] = [0, {l}] m")
        xi = x / l
        out = np.empty((self.n_modes, len(x)))
        for i, (lam, a) in enumerate(zip(self.beta_l, self.coefficients)):
            out[i] = a @ _basis(lam, xi, order) / l**order
        return out

    def derivative(self, x, order: int) -> np.ndarray:
        """d^order phi_i / dx^order at x [m], shape (n, len(x)); order 0..3."""
        if isinstance(order, bool) or order not in (0, 1, 2, 3):
            raise ParameterError(f"order must be 0, 1, 2 or 3, got {order!r}")
        return self._eval(x, order)

    def shape(self, x) -> np.ndarray:
        """phi_i(x), shape (n, len(x)); x in metres from the hub."""
        return self._eval(x, 0)

    def slope(self, x) -> np.ndarray:
        """phi_i'(x) [1/m], shape (n, len(x))."""
        return self._eval(x, 1)

    def curvature(self, x) -> np.ndarray:
        """phi_i''(x) [1/m^2], shape (n, len(x)); bending strain is -(h/2) phi''."""
        return self._eval(x, 2)

    def modal_masses(self, n_quad: int = 160) -> np.ndarray:
        """Matrix integral(rho A phi_i phi_j) + I_h phi_i'(0) phi_j'(0) (should equal I_t * eye)."""
        x, w = _gauss(self.params.length, n_quad)
        phi = self.shape(x)
        p = self.params
        return (phi * w) @ phi.T * p.mass_per_length \
            + p.hub_inertia * np.outer(self.slope_at_hub, self.slope_at_hub)


def _gauss(length: float, n: int = 160) -> tuple[np.ndarray, np.ndarray]:
    if n == len(_QUAD_NODES):
        nodes, weights = _QUAD_NODES, _QUAD_WEIGHTS
    else:
        nodes, weights = np.polynomial.legendre.leggauss(n)
    return 0.5 * length * (nodes + 1.0), 0.5 * length * weights


def hub_beam_modes(params: ArmParameters, n_modes: int = 3) -> ModeSet:
    """Solve the hub-beam eigenproblem and return the first n_modes flexible modes.

    Parameters
    ----------
    params : ArmParameters
        The arm (EI, rho A, l, I_h are used; omega1 and zeta1 are not).
    n_modes : int
        Number of flexible modes, 1..50.

    Returns
    -------
    ModeSet
        Roots, frequencies [rad/s], phi_i'(0) > 0, phi_i(l), phi_i'(l) and the shape callables,
        normalised so that integral(rho A phi_i^2) + I_h phi_i'(0)^2 = I_t (see (2)).

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> modes = fl.hub_beam_modes(fl.load_parameters("table1_calibrated"), n_modes=3)
    >>> modes.omega.round(2)                  # [rad/s]: the first is the identified 26.06
    array([ 26.06,  77.51, 205.83])
    """
    _check_n_modes(n_modes)
    if not isinstance(params, ArmParameters):
        raise ParameterError(f"params must be an ArmParameters (see load_parameters), got {params!r}")
    ratio = params.inertia_ratio
    lam = characteristic_roots(ratio, n_modes)
    l = params.length
    coeffs = np.array([_shape_coefficients(li, ratio) for li in lam])
    x, w = _gauss(l)
    xi = x / l
    It = params.total_inertia
    for i, li in enumerate(lam):
        phi = coeffs[i] @ _basis(li, xi, 0)
        slope0 = _slope_at_hub(coeffs[i], li, ratio, l)
        mass = params.mass_per_length * np.sum(w * phi**2) + params.hub_inertia * slope0**2
        scale = math.sqrt(It / mass)
        coeffs[i] *= scale if slope0 > 0 else -scale
    one = np.array([1.0])
    slope_hub = np.array([_slope_at_hub(c, li, ratio, l) for c, li in zip(coeffs, lam)])
    tip = np.array([c @ _basis(li, one, 0)[:, 0] for c, li in zip(coeffs, lam)])
    tip_slope = np.array([c @ _basis(li, one, 1)[:, 0] / l for c, li in zip(coeffs, lam)])
    omega = lam**2 * params.frequency_scale
    return ModeSet(params=params, beta_l=lam, omega=omega, slope_at_hub=slope_hub,
                   tip_deflection=tip, tip_slope=tip_slope, total_inertia=It,
                   coefficients=coeffs)


def rayleigh_quotient(modes: ModeSet, n_quad: int = 160) -> np.ndarray:
    """integral(EI phi_i''^2) / (integral(rho A phi_i^2) + I_h phi_i'(0)^2) for each mode.

    Equals omega_i^2 for an exact eigenfunction: an energy check independent of the root.
    """
    p = modes.params
    x, w = _gauss(p.length, n_quad)
    strain = p.flexural_rigidity * np.sum(w * modes.curvature(x) ** 2, axis=1)
    return strain / np.diag(modes.modal_masses(n_quad))


# --------------------------------------------------------------------------------------------
# an independent second method: finite elements
# --------------------------------------------------------------------------------------------
def fem_frequencies(params: ArmParameters, n_modes: int = 3, n_elements: int = 60) -> np.ndarray:
    """Flexible natural frequencies [rad/s] from a finite-element model of the hub-beam.

    Hermite cubic Euler-Bernoulli elements (consistent mass), deflection w = 0 at the hub node
    and the hub inertia added to the hub's rotation. The rigid mode (omega = 0) is dropped.
    A second method, independent of the characteristic equation, used to check it.
    """
    _check_n_modes(n_modes)
    integer("n_elements", n_elements, 2 * n_modes, 2000, ParameterError)
    h = params.length / n_elements
    EI, rhoA = params.flexural_rigidity, params.mass_per_length
    ke = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = rhoA * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                    [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    ndof = 2 * (n_elements + 1)
    K, M = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    for e in range(n_elements):
        idx = slice(2 * e, 2 * e + 4)
        K[idx, idx] += ke
        M[idx, idx] += me
    M[1, 1] += params.hub_inertia
    keep = np.arange(1, ndof)            # w(0) = 0
    vals = eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True,
                subset_by_index=[0, n_modes])
    return np.sqrt(np.clip(vals[1:], 0, None))


# --------------------------------------------------------------------------------------------
# calibration
# --------------------------------------------------------------------------------------------
def calibrate_hub_inertia(params: ArmParameters, omega1: float | None = None) -> ArmParameters:
    """Return a copy of ``params`` whose hub inertia makes the first hub-beam frequency omega1.

    Given the target lambda_1 = sqrt(omega1 / sqrt(EI / (rho A l^4))), the characteristic
    equation is linear in r, so r = (cos sinh - sin cosh) / (lambda^3 (1 + cos cosh)) in closed
    form. omega1 must lie strictly between the clamped-free and the pinned-free first
    frequencies of the beam, which the hub inertia can reach.

    Parameters
    ----------
    params : ArmParameters
    omega1 : float, optional
        Target first frequency [rad/s]; defaults to the identified ``params.omega1``.
    """
    if not isinstance(params, ArmParameters):
        raise ParameterError(f"params must be an ArmParameters (see load_parameters), got {params!r}")
    target = params.omega1 if omega1 is None else finite_number("omega1", omega1, ParameterError,
                                                                positive=True, unit="rad/s")
    lam_c, lam_p = clamped_free_roots(1)[0], pinned_free_roots(1)[0]
    w_lo, w_hi = lam_c**2 * params.frequency_scale, lam_p**2 * params.frequency_scale
    if not (math.isfinite(target) and w_lo < target <= w_hi):
        raise ParameterError(
            f"omega1 = {target!r} rad/s cannot be reached by any hub inertia for this beam: "
            f"it must lie in ({w_lo:.4g}, {w_hi:.4g}] rad/s (clamped-free, pinned-free)")
    lam = math.sqrt(target / params.frequency_scale)
    num = math.cos(lam) * math.sinh(lam) - math.sin(lam) * math.cosh(lam)
    den = lam**3 * (1.0 + math.cos(lam) * math.cosh(lam))
    ratio = max(num / den, 0.0)
    hub = ratio * params.mass_per_length * params.length**3
    return dataclasses.replace(params, hub_inertia=hub, name=f"{params.name}_calibrated")


def frequencies_vs_hub_inertia(params: ArmParameters, hub_inertias, n_modes: int = 3) -> np.ndarray:
    """omega_i [rad/s] for each hub inertia in ``hub_inertias`` [kg m^2]; shape (len, n_modes)."""
    hub = np.atleast_1d(real_array("hub_inertias", hub_inertias, ParameterError, nonnegative=True,
                                   unit="kg m^2", ndim=1, nonempty=True))
    scale = params.mass_per_length * params.length**3
    return np.array([characteristic_roots(h / scale, n_modes) for h in hub]) ** 2 \
        * params.frequency_scale
