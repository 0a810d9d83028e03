"""Checkers for the course's implement-and-check exercises.

Each checker takes what the student wrote (a function, or numbers), runs it against the
library's own implementation on a set of cases that include the edge cases, and returns a
:class:`Feedback`: ``passed``, and a ``message`` that names the first failing case, the expected
and the obtained value, and, where the answer matches a usual mistake (a sign, a lag of one
sample, a missing factor), a hint. A stub that returns ``None`` gets "not yet implemented", so
that the notebooks run top to bottom under nbval with the student's cell still empty.

=============================  ======================  ===========================================
checker                        exercise                what the student writes
=============================  ======================  ===========================================
check_characteristic_function  1.2                     ``f(lam, r)``: the hub-beam equation
check_state_space              2.1                     ``f(params, n_modes) -> (A, B, C)``, (1)-(2)
check_sliding_poles            3.2                     the three sliding poles (numbers)
check_disturbance_average      4.2                     ``f(s, s_prev, u_prev, u_eq, u_eq_prev, g,
                                                       delta)``, (13)
check_extrapolation            4.3                     ``f(history, order)``, (14)
check_error_law                5.2                     ``f(amplitude, omega, delta, order)``
check_surface_design           6.1                     ``f(model, poles, c2) -> c``
=============================  ======================  ===========================================
"""
from __future__ import annotations

import dataclasses
import functools
import html
import math
import traceback

import numpy as np

from .controllers import SMCDE, SlidingSurface, extrapolation_weights
from .errorlaw import estimation_error_law
from .models import arm_model, control_model
from .modes import characteristic_roots
from .parameters import load_parameters

__all__ = ["Feedback", "check_characteristic_function", "check_state_space",
           "check_sliding_poles", "check_disturbance_average", "check_extrapolation",
           "check_error_law", "check_surface_design", "check_eso_gains"]


@dataclasses.dataclass(frozen=True)
class Feedback:
    """The verdict of a checker: ``passed`` and a ``message`` saying why.

    Shown as a coloured box in a notebook (``_repr_html_``), as plain text elsewhere.
    """

    passed: bool
    message: str
    exercise: str = ""

    @property
    def status(self) -> str:
        if self.passed:
            return "Correct"
        return "Not yet implemented" if self.message.startswith("Not yet implemented") else "Not yet right"

    @property
    def _text(self) -> str:
        msg = self.message[:1].upper() + self.message[1:]
        return msg if self.status == "Not yet implemented" else f"{self.status}. {msg}"

    def __str__(self) -> str:
        head = f"Exercise {self.exercise}: " if self.exercise else ""
        return head + self._text

    def __repr__(self) -> str:
        return str(self)

    def _repr_html_(self) -> str:
        colour = "#1b7a32" if self.passed else ("#666" if self.status == "Not yet implemented" else "#b3261e")
        mark = "&#10004;" if self.passed else ("&#8230;" if self.status == "Not yet implemented" else "&#10008;")
        head = f"Exercise {self.exercise}: " if self.exercise else ""
        msg = self.message[:1].upper() + self.message[1:]
        body = msg[len("Not yet implemented: "):] if self.status == "Not yet implemented" else msg
        return (f'<div style="border-left:4px solid {colour};padding:4px 10px;margin:4px 0">'
                f'<b style="color:{colour}">{mark} {head}{self.status}.</b> '
                f'{html.escape(body)}</div>')


def _not_implemented(exercise: str, what: str) -> Feedback:
    return Feedback(False, f"Not yet implemented: {what} returned None. Write it, then run "
                           "this cell again.", exercise)


def _call(f, args):
    """f(*args), or the exception it raised turned into a one-line description."""
    try:
        return f(*args), None
    except Exception as exc:  # the student's code may raise anything
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        return None, f"{type(exc).__name__}: {exc} (line {frame.lineno})"


def _as_float(value) -> float | None:
    try:
        v = float(np.asarray(value, dtype=float).reshape(()))
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _close(a: float, b: float, rtol: float = 1e-9, atol: float = 1e-12) -> bool:
    return abs(a - b) <= atol + rtol * abs(b)


# --------------------------------------------------------------------------------------------
# 1.2  the characteristic equation
# --------------------------------------------------------------------------------------------
_CHAR_RATIOS = (0.0, 1e-4, 7.795e-4, 1e-2, 0.0697, 0.3, 1.0, 10.0, 1e2, 1e4)
_LAM_MAX = 14.0


def _sign_changes(f, r: float):
    """The roots of lam -> f(lam, r) on (0.05, _LAM_MAX): a grid scan, then bisection."""
    grid = np.linspace(0.05, _LAM_MAX, 701)
    vals = []
    for lam in grid:
        v, err = _call(f, (float(lam), float(r)))
        if err:
            return None, err
        if v is None:
            return None, "None"
        v = _as_float(v)
        if v is None:
            return None, f"a value that is not a finite number at lam = {lam:.3f}, r = {r:g}"
        vals.append(v)
    vals = np.array(vals)
    roots = []
    for i in range(len(grid) - 1):
        if vals[i] == 0.0:
            roots.append(float(grid[i]))
        elif vals[i] * vals[i + 1] < 0:
            a, b, fa = grid[i], grid[i + 1], vals[i]
            for _ in range(60):
                m = 0.5 * (a + b)
                fm = _as_float(f(float(m), float(r)))
                if fm is None or fm == 0.0:
                    break
                if (fm < 0) == (fa < 0):
                    a, fa = m, fm
                else:
                    b = m
            roots.append(float(0.5 * (a + b)))
    return np.array(roots), None


def check_characteristic_function(f) -> Feedback:
    """Exercise 1.2: ``f(lam, r) -> float``, the hub-beam characteristic function.

    Any nonzero multiple of the library's equation is right (a root is a root), so the roots
    of ``f`` in lambda in (0, 14) are compared with :func:`~flexarm_lib.modes.characteristic_roots`
    for r = I_h / (rho A l^3) from 0 (pinned-free) to 1e4 (almost clamped-free), including the
    printed and calibrated Table 1 hubs, to 1e-6 relative.
    """
    ex = "1.2"
    if f is None:
        return _not_implemented(ex, "the function")
    for r in _CHAR_RATIOS:
        expected = characteristic_roots(r, 4)
        got, err = _sign_changes(f, r)
        if err == "None":
            return _not_implemented(ex, "your function")
        if err:
            return Feedback(False, f"at r = {r:g} your function raised or returned {err}.", ex)
        ok = len(got) == len(expected) and np.allclose(got, expected, rtol=1e-6)
        if ok:
            continue
        shown = ", ".join(f"{v:.5f}" for v in got[:5]) or "none"
        msg = (f"for r = {r:g} the roots of your function in 0 < lambda < {_LAM_MAX:g} are [{shown}], "
               f"expected [{', '.join(f'{v:.5f}' for v in expected)}].")
        if r == 0.0:
            hint = (" With no hub (r = 0) the roots must be those of tan(lambda) = tanh(lambda), the "
                    "pinned-free beam: check the beam part, cos(lambda) sinh(lambda) - "
                    "sin(lambda) cosh(lambda).")
        else:
            hint = (" Your r = 0 roots are right, so the beam part is right and the hub term is "
                    "not: check its sign (a heavier hub must lower every root, towards the "
                    "clamped-free roots of 1 + cos cosh = 0), the power lambda^3 and the '1 +'.")
        return Feedback(False, msg + hint, ex)
    return Feedback(True, f"the roots of your function agree with the library's to 1e-6 for "
                          f"{len(_CHAR_RATIOS)} hub inertias from r = 0 (pinned-free) to r = 1e4 "
                          "(almost clamped-free).", ex)


# --------------------------------------------------------------------------------------------
# 2.1  the state-space model (1)-(2)
# --------------------------------------------------------------------------------------------
def check_state_space(f) -> Feedback:
    """Exercise 2.1: ``f(params, n_modes) -> (A, B, C)``, the n-mode model (1)-(2), errata fixed.

    Compared with :func:`~flexarm_lib.models.arm_model` for both parameter sets and n = 1, 2, 3
    (A, B, C to 1e-9 relative); the shapes and frequencies come from
    ``hub_beam_modes(params, n_modes)``.
    """
    ex = "2.1"
    if f is None:
        return _not_implemented(ex, "the function")
    for name in ("table1_calibrated", "table1"):
        params = load_parameters(name)
        for n in (1, 2, 3):
            out, err = _call(f, (params, n))
            if err:
                return Feedback(False, f"for {name}, n_modes = {n} your function raised {err}.", ex)
            if out is None:
                return _not_implemented(ex, "your function")
            ref = arm_model(params, n)
            try:
                A, B, C = (np.asarray(m, dtype=float) for m in out)
            except (TypeError, ValueError):
                return Feedback(False, "return the three matrices as a tuple (A, B, C).", ex)
            for label, got, exp in (("A", A, ref.A), ("B", B.reshape(-1, 1) if B.ndim == 1 else B, ref.B),
                                    ("C", C, ref.C)):
                if got.shape != exp.shape:
                    return Feedback(False, f"for n_modes = {n}, {label} has shape {got.shape}, "
                                           f"expected {exp.shape} (the state has 2n + 2 = {2 * n + 2} entries).", ex)
                if not np.allclose(got, exp, rtol=1e-9, atol=1e-12 * np.abs(exp).max()):
                    i, j = np.unravel_index(np.argmax(np.abs(got - exp)), exp.shape)
                    msg = (f"for {name}, n_modes = {n}: {label}[{i}, {j}] = {got[i, j]:.6g}, "
                           f"expected {exp[i, j]:.6g}.")
                    hint = ""
                    if label == "C" and i == 1:
                        hint = (" The hub angle is the slope of the deflection at the hub, "
                                "phi_i'(0): the printed phi_1'(l), phi_n(l) are the erratum.")
                    elif label == "B" and np.allclose(got * ref.total_inertia, exp * ref.total_inertia ** 2):
                        hint = " B carries the factor 1/I_t."
                    elif label == "A" and np.allclose(np.abs(got), np.abs(exp)):
                        hint = " A sign is off: each mode is [0 1; -omega_i^2, -2 zeta_i omega_i]."
                    elif label == "A" and i == 1:
                        hint = " The rigid mode is a double integrator: its block is [0 1; 0 0]."
                    return Feedback(False, msg + hint, ex)
    return Feedback(True, "A, B and C agree with arm_model for both parameter sets and 1 to 3 modes.", ex)


# --------------------------------------------------------------------------------------------
# 3.2  the sliding poles of the paper's surface
# --------------------------------------------------------------------------------------------
def _match(got: np.ndarray, expected: np.ndarray, rtol: float) -> bool:
    left = list(got)
    for e in expected:
        j = int(np.argmin([abs(g - e) for g in left]))
        if abs(left[j] - e) > rtol * max(abs(e), 1e-12):
            return False
        left.pop(j)
    return True


def check_sliding_poles(poles) -> Feedback:
    """Exercise 3.2: the three sliding poles [1/s] of the paper's surface (all c_i = 0.8931)
    on the calibrated set's control model, to 1e-3 relative, in any order; a complex pole
    must come with its conjugate."""
    ex = "3.2"
    if poles is None:
        return Feedback(False, "Not yet implemented: the poles are still None. Compute them, then "
                               "run this cell again.", ex)
    try:
        p = np.asarray(poles, dtype=complex).reshape(-1)
    except (TypeError, ValueError):
        return Feedback(False, f"give the poles as three numbers, got {poles!r}.", ex)
    cm = control_model(load_parameters("table1_calibrated"))
    expected = SlidingSurface(0.8931).sliding_poles(cm)
    if p.size != 3:
        return Feedback(False, f"expected three poles (the motion on s = 0 is third order), got "
                               f"{p.size}. A complex pole comes with its conjugate: give both.", ex)
    if not np.all(np.isfinite(p)):
        return Feedback(False, "the poles must be finite numbers.", ex)
    if not _match(p, np.conj(p), 1e-9):
        return Feedback(False, f"{np.round(p, 4).tolist()} is not closed under conjugation: a real "
                               "system's complex poles come in pairs a +- jb.", ex)
    if _match(p, expected, 1e-3):
        return Feedback(True, f"the sliding poles are {np.round(expected, 4).tolist()}: a real pole "
                              "at -c1/c2 and a pair far less damped than the open-loop mode.", ex)
    msg = f"got {np.round(p, 4).tolist()}, expected three poles, one of them real."
    w, z, phi = cm.omega[0], cm.zeta[0], cm.slope_at_hub[0]
    if _match(-p, expected, 1e-3):
        hint = " Every sign is flipped: the poles of a stable motion have negative real parts."
    elif _match(p, np.r_[-1.0, np.roots([1.0, 2 * z * w, w * w])], 1e-3):
        hint = (" Your pair is the open-loop first mode: on the surface the rigid and flexible "
                f"accelerations are coupled, which adds phi_1'(0) s^2 = {phi:.4f} s^2 to the quadratic.")
    elif np.any(np.isclose(p, -1.0, rtol=1e-3)):
        hint = " The real pole is right; check the quadratic factor (1 + phi_1'(0)) s^2 + 2 zeta w s + w^2."
    else:
        hint = (" Factor the numerator of c (sI - A)^-1 B with equal c_i: (1 + s) times a quadratic.")
    return Feedback(False, msg + hint, ex)


# --------------------------------------------------------------------------------------------
# 4.2  the disturbance average (13)
# --------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def _average_cases() -> tuple[tuple, ...]:
    """(s, s_prev, u_prev, u_eq, u_eq_prev, g, delta, expected) from the library's SMCDE, stepped
    on random states (the formula is algebraic: it does not need a physical trajectory), plus
    edge cases: s constant, u_eq constant, a long and a short period."""
    cm = control_model(load_parameters("table1_calibrated"))
    rng = np.random.default_rng(13)
    cases = []
    for delta, boundary in ((1e-3, 0.05), (1e-4, None), (2e-2, 0.2)):
        ctl = SMCDE(cm, delta=delta, boundary=boundary, taylor_order=1)
        x = rng.normal(size=4) * [0.1, 0.5, 0.01, 0.3]
        ctl.step(x)
        for _ in range(4):
            s_prev, u_prev, ueq_prev = ctl.s, ctl.u, ctl.u_eq
            x = x + rng.normal(size=4) * [0.01, 0.05, 0.001, 0.03]
            ctl.step(x)
            cases.append((ctl.s, s_prev, u_prev, ctl.u_eq, ueq_prev, ctl.g, delta, ctl.d_avg))
    g = cases[0][5]
    for s, sp, up, ue, uep in ((0.2, 0.2, 0.3, 0.1, 0.1), (0.0, 0.0, -0.45, 0.0, 0.0),
                               (1e-3, -1e-3, 0.0, 0.5, -0.5)):
        ctl = SMCDE(cm, delta=1e-3)
        ctl.step([0.0, 0.0, 0.0, 0.0])
        ctl.s, ctl.u, ctl.u_eq = sp, up, uep
        # the same formula SMCDE._estimate uses, evaluated through the controller itself
        ctl._estimate(None, s, ue)
        cases.append((s, sp, up, ue, uep, g, 1e-3, ctl.d_avg))
    return tuple(cases)


_AVERAGE_MISTAKES = (
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + uep,
     "you used u_eq(T - delta) for the whole period: that is (11) with the integral of u_eq "
     "lagging one sample. The trapezoid (12) takes the mean (u_eq(T) + u_eq(T - delta)) / 2."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + ue,
     "you used u_eq(T) for the whole period; the trapezoid (12) takes the mean of u_eq(T) and u_eq(T - delta)."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) + up - 0.5 * (ue + uep),
     "the signs of the torque terms are flipped: s' = g (u + d - u_eq), so d = s'/g - u + u_eq."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) + up + 0.5 * (ue + uep),
     "the sign of u(T - delta) is flipped: the held torque is subtracted, d = s'/g - u + u_eq."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / g - up + 0.5 * (ue + uep),
     "a factor 1/delta is missing: (s(T) - s(T - delta)) / delta is the mean slope of s."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) * g / d - up + 0.5 * (ue + uep),
     "g is in the numerator; (13) divides by g = (c2 + c4 phi_1'(0)) / I_t."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / d - up + 0.5 * (ue + uep),
     "the factor 1/g = I_t / (c2 + c4 phi_1'(0)) is missing."),
    (lambda s, sp, up, ue, uep, g, d: (sp - s) / (g * d) - up + 0.5 * (ue + uep),
     "s(T) - s(T - delta) has the wrong sign (newest minus oldest)."),
)


def check_disturbance_average(f) -> Feedback:
    """Exercise 4.2: ``f(s, s_prev, u_prev, u_eq, u_eq_prev, g, delta) -> float``, the average
    of d over the last period, (13), written with the torque u(T - delta) held over it.

    Cases come from the library's :class:`~flexarm_lib.controllers.SMCDE` itself (its
    ``d_avg`` after a step), with boundary layer and signum, three periods, and edge cases.
    """
    ex = "4.2"
    if f is None:
        return _not_implemented(ex, "the function")
    for case in _average_cases():
        args, expected = case[:7], case[7]
        out, err = _call(f, args)
        if err:
            return Feedback(False, f"your function raised {err} for (s, s_prev, u_prev, u_eq, u_eq_prev, "
                                   f"g, delta) = {tuple(round(a, 6) for a in args)}.", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        got = _as_float(out)
        if got is not None and _close(got, expected, 1e-9, 1e-12):
            continue
        shown = "not a finite number" if got is None else f"{got:.6g}"
        msg = (f"for (s, s_prev, u_prev, u_eq, u_eq_prev, g, delta) = "
               f"({', '.join(f'{a:.4g}' for a in args)}) you return {shown}, expected {expected:.6g} N m.")
        outs = [_as_float(_call(f, c[:7])[0]) for c in _average_cases()]
        for wrong, hint in _AVERAGE_MISTAKES:
            if all(o is not None and _close(o, wrong(*c[:7]), 1e-9, 1e-12)
                   for o, c in zip(outs, _average_cases())):
                return Feedback(False, msg + " It looks as if " + hint, ex)
        return Feedback(False, msg + " Start from s' = g (u + d - u_eq) integrated over one period.", ex)
    return Feedback(True, "your d_average agrees with the library's SMCDE to 1e-9 on 15 cases "
                          "(signum and boundary layer, delta from 0.1 to 20 ms, constant s and u_eq).", ex)


# --------------------------------------------------------------------------------------------
# 4.3  the Taylor extrapolation (14)
# --------------------------------------------------------------------------------------------
def _extrapolation_cases(order: int) -> list[list[float]]:
    """Histories (newest first) of length order + 1: constant, ramp, parabola, cubic, a sampled
    sine and random values."""
    j = np.arange(order + 1, dtype=float)              # j periods back
    rng = np.random.default_rng(14 + order)
    return [list(0.3 + 0 * j), list(0.1 - 0.02 * j), list(0.2 + 0.01 * j - 0.003 * j**2),
            list(0.05 * j**3 - 0.1 * j), list(0.5 * np.sin(2 * np.pi * 4.15 * 1e-3 * (10 - j))),
            list(rng.normal(size=order + 1))]


def check_extrapolation(f) -> Feedback:
    """Exercise 4.3: ``f(history, order) -> float``, d_estimated of (14) from the past averages
    ``history`` = [d_average(T), d_average(T - delta), ...] (newest first, order + 1 values),
    for order 0 to 3.

    Expected: the library's polynomial extrapolation (:func:`extrapolation_weights`), exact
    for a polynomial of degree ``order`` in the averages. Each order is judged separately.
    """
    ex = "4.3"
    if f is None:
        return _not_implemented(ex, "the function")
    results, first_fail = {}, None
    for order in range(4):
        w = extrapolation_weights(order)
        ok = True
        for hist in _extrapolation_cases(order):
            out, err = _call(f, (list(hist), order))
            if err:
                return Feedback(False, f"for order {order} and history {np.round(hist, 4).tolist()} your "
                                       f"function raised {err}.", ex)
            if out is None:
                return _not_implemented(ex, "your function")
            got, expected = _as_float(out), float(np.dot(w, hist))
            if got is None or not _close(got, expected, 1e-9, 1e-12):
                ok = False
                if first_fail is None:
                    first_fail = (order, hist, got, expected)
                break
        results[order] = ok
    if all(results.values()):
        return Feedback(True, "orders 0 to 3 all extrapolate like the library (exact for a polynomial "
                              "of the order's degree).", ex)
    order, hist, got, expected = first_fail
    right = [o for o, ok in results.items() if ok]
    summary = (f"Right for order{'s' if len(right) > 1 else ''} {', '.join(map(str, right))}; "
               if right else "Wrong for every order; ")
    shown = "not a finite number" if got is None else f"{got:.6g}"
    msg = (summary + f"for order {order} and history {np.round(hist, 4).tolist()} (newest first) "
           f"you return {shown}, expected {expected:.6g}.")
    backward = float(np.dot(extrapolation_weights(order, "backward"), hist))
    if got is not None and _close(got, backward, 1e-9, 1e-12) and order >= 2:
        hint = (" You took the derivatives literally as backward differences, "
                "d^(i) = nabla^i d / delta^i. That is exact for orders 0 and 1, but nabla^2 d / delta^2 "
                "is the second derivative at T - delta (the middle of the three averages), not at T, "
                "so the series is only first-order accurate. Use the derivatives at T of the "
                "polynomial through the last order + 1 averages: then (14) becomes Newton's backward "
                "formula, d_est = sum_i nabla^i d_average(T).")
    elif got is not None and _close(got, hist[0], 1e-9, 1e-12):
        hint = (" You return the newest average for every order: that is order 0, which leaves the "
                "lag of the average. Order n adds the terms delta^i d^(i)(T) / i! up to i = n.")
    elif got is not None and len(hist) > 1 and _close(got, hist[-1], 1e-9, 1e-12):
        hint = " You used the oldest average: history is newest first, history[0] = d_average(T)."
    else:
        hint = " A constant history must return the constant; a ramp must continue the ramp by one step."
    return Feedback(False, msg + hint, ex)


# --------------------------------------------------------------------------------------------
# 5.2  the estimation-error law
# --------------------------------------------------------------------------------------------
_LAW_CASES = ((0.5, 2 * np.pi * 4.15, 1e-3, 1), (0.5, 2 * np.pi * 10.0, 1e-3, 1),
              (0.5, 2 * np.pi * 4.15, 1e-3, 0), (1.0, 2 * np.pi * 10.0, 5e-3, 2),
              (0.2, 2 * np.pi * 40.0, 2e-3, 1), (0.5, 2 * np.pi * 1.0, 1e-4, 3),
              (0.5, 2 * np.pi * 25.0, 1e-2, 0))


def check_error_law(f) -> Feedback:
    """Exercise 5.2: ``f(amplitude, omega, delta, order) -> float``, the predicted RMS of the
    continuous estimation error d - d_est [N m] for d = amplitude sin(omega t) and Taylor order
    ``order`` (hold and prediction parts together), against
    :func:`~flexarm_lib.errorlaw.estimation_error_law` to 1e-6 relative, for omega delta from
    6e-4 to 1.6 rad and orders 0 to 3."""
    ex = "5.2"
    if f is None:
        return _not_implemented(ex, "the function")
    for A, w, d, n in _LAW_CASES:
        out, err = _call(f, (A, w, d, n))
        if err:
            return Feedback(False, f"your function raised {err} for A = {A}, omega = {w:.4g}, "
                                   f"delta = {d}, order {n}.", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        got = _as_float(out)
        law = estimation_error_law(A, w, d, n)
        expected = float(law["total"])
        if got is not None and _close(got, expected, 1e-6):
            continue
        shown = "not a finite number" if got is None else f"{got:.6g}"
        msg = (f"for A = {A} N m, omega = {w:.4g} rad/s, delta = {d * 1e3:g} ms, order {n} "
               f"(omega delta = {w * d:.4f} rad) you return {shown}, expected {expected:.6g} N m.")
        x = w * d
        if got is None:
            hint = ""
        elif _close(got, float(law["hold"]), 1e-6):
            hint = " That is the hold part alone: add the prediction part in quadrature (it dominates for order 0)."
        elif _close(got, A * x / math.sqrt(24), 1e-6):
            hint = " That is the small-angle limit A omega delta / sqrt(24) of the hold part; use the exact sinc."
        elif _close(got, expected * math.sqrt(2), 1e-6) or _close(got, expected ** 2, 1e-6):
            hint = " Off by sqrt 2 or squared: the RMS of A sin is A / sqrt 2, and the law gives a mean square."
        elif _close(got, float(estimation_error_law(A, w, d / (2 * np.pi), n)["total"]), 1e-6) or \
                _close(got, float(estimation_error_law(A, w * np.pi, d, n)["total"]), 1e-4):
            hint = " numpy's sinc(t) is sin(pi t)/(pi t): call it with x / (2 pi), or write sin(x/2)/(x/2)."
        else:
            hint = (" The mean square is (A^2/2)(1 - sinc^2) + (A^2/2) sinc^2 (2 sin(x/2))^(2n+2), "
                    "with x = omega delta and sinc = sin(x/2)/(x/2).")
        return Feedback(False, msg + hint, ex)
    return Feedback(True, f"your law agrees with estimation_error_law to 1e-6 on {len(_LAW_CASES)} cases "
                          "(omega delta from 6e-4 to 1.6 rad, orders 0 to 3).", ex)


# --------------------------------------------------------------------------------------------
# 6.1  a designed sliding surface
# --------------------------------------------------------------------------------------------
def _design_cases():
    cal = control_model(load_parameters("table1_calibrated"))
    prn = control_model(load_parameters("table1"))
    return ((cal, [-2.0, complex(-10.556, 10.77), complex(-10.556, -10.77)], 0.8931),
            (cal, [-1.0, -5.0, -20.0], 1.0),
            (prn, [-3.0, complex(-8.0, 6.0), complex(-8.0, -6.0)], 0.5),
            (cal, [-0.5, complex(-2.0, 14.9), complex(-2.0, -14.9)], 2.0))


def check_surface_design(f) -> Feedback:
    """Exercise 6.1: ``f(model, poles, c2) -> [c1, c2, c3, c4]``, the gradients whose sliding
    poles (the zeros of c (sI - A)^-1 B on the control model) are ``poles``, with c2 as given.

    The sliding poles of the student's surface are computed by
    :meth:`SlidingSurface.sliding_poles` (an eigenvalue problem, independent of the linear
    equations the student solves) and compared with the requested ones to 1e-6 relative.
    """
    ex = "6.1"
    if f is None:
        return _not_implemented(ex, "the function")
    for model, poles, c2 in _design_cases():
        out, err = _call(f, (model, poles, c2))
        if err:
            return Feedback(False, f"your function raised {err} for poles {poles}, c2 = {c2}.", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        try:
            c = np.asarray(out, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            return Feedback(False, "return the four gradients [c1, c2, c3, c4] as numbers.", ex)
        if c.size != 4 or not np.all(np.isfinite(c)):
            return Feedback(False, f"return four finite gradients, got {out!r}.", ex)
        if not _close(c[1], c2, 1e-12):
            return Feedback(False, f"c2 = {c[1]:.6g}, but it must stay as given ({c2}): s is defined "
                                   "up to a factor, and c2 fixes that factor.", ex)
        surf = SlidingSurface(c)
        got = np.linalg.eigvals(surf.sliding_dynamics(model))
        want = np.asarray(poles, dtype=complex)
        if _match(got, want, 1e-6):
            try:                                           # g > 0 is required for the reaching law
                surf.input_gain(model)
            except ValueError:
                return Feedback(False, f"the poles are right but c2 + c4 phi_1'(0) <= 0 for c = "
                                       f"{np.round(c, 4).tolist()}: no k > 0 can reach that surface.", ex)
            continue
        msg = (f"for poles {np.round(want, 3).tolist()} your c = {np.round(c, 4).tolist()} gives sliding "
               f"poles {np.round(np.sort_complex(got), 3).tolist()}.")
        hint = (" Match the cubic b1 (c1 + c2 s)(s^2 + 2 zeta w s + w^2) + b2 s^2 (c3 + c4 s) to "
                "K (s - p1)(s - p2)(s - p3): four linear equations in c1, c3, c4 and K.")
        if _match(-got, want, 1e-6):
            hint = " Every pole has the wrong sign: (s - p) has the root p, not -p."
        return Feedback(False, msg + hint, ex)
    return Feedback(True, "your gradients place the sliding poles where asked, to 1e-6, on four cases "
                          "(both parameter sets, real and complex poles, four values of c2).", ex)


def check_eso_gains(f) -> Feedback:
    """Exercise 7.4: ``f(p, g_delta) -> (l1, l2)``, the gains of the ESO on the sliding variable
    whose error dynamics e(T + delta) = (I - L C) A e(T), A = [[1, g delta], [0, 1]], C = [1, 0],
    L = [l1, l2], have the double pole p.

    The student's gains are put into that matrix and its characteristic polynomial (trace and
    determinant) compared with (z - p)^2, on six cases; then the gains drive the library's ESO
    update on a constant disturbance, which must converge to it.
    """
    ex = "7.4"
    if f is None:
        return _not_implemented(ex, "the function")
    for p in (0.0, 0.5, 0.9):
        for gd in (0.075, 0.2):
            out, err = _call(f, (p, gd))
            if err:
                return Feedback(False, f"your function raised {err} for p = {p}, g delta = {gd}.", ex)
            if out is None:
                return _not_implemented(ex, "your function")
            try:
                l1, l2 = (float(v) for v in out)
            except (TypeError, ValueError):
                return Feedback(False, f"return the two gains (l1, l2) as numbers, got {out!r}.", ex)
            M = (np.eye(2) - np.outer([l1, l2], [1.0, 0.0])) @ np.array([[1.0, gd], [0.0, 1.0]])
            got = (np.trace(M), np.linalg.det(M))
            if not (_close(got[0], 2 * p, 1e-9, 1e-12) and _close(got[1], p * p, 1e-9, 1e-12)):
                poles = np.round(np.linalg.eigvals(M), 4).tolist()
                return Feedback(False, f"for p = {p}, g delta = {gd} your gains ({l1:.4g}, {l2:.4g}) put the "
                                       f"error poles at {poles}, not a double pole at {p}. Hint: det "
                                       "(I - L C) A = 1 - l1 and trace = 2 - l1 - l2 g delta.", ex)
    # the gains at work: a constant disturbance seen through s' = g (v + d)
    p, gd, d = 0.6, 0.075, 0.3
    l1, l2 = (float(v) for v in f(p, gd))
    s = s_hat = d_hat = 0.0
    for _ in range(200):
        s += gd * d                                       # v = 0: the increment of s is g delta d
        e = s - (s_hat + gd * d_hat)
        s_hat, d_hat = s_hat + gd * d_hat + l1 * e, d_hat + l2 * e
    if not _close(d_hat, d, 1e-9, 1e-12):
        return Feedback(False, f"the poles are right, but with your gains the estimate of a constant "
                               f"{d} N m ends at {d_hat:.6g}.", ex)
    return Feedback(True, "your gains place both error poles at p on six cases, and the observer they "
                          "make estimates a constant disturbance exactly.", ex)
