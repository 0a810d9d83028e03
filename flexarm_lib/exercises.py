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
check_smcde_step               4.5                     a class: SMCDE's ``step`` (4), (6), (13)-(15)
check_surface_design           6.1                     ``f(model, poles, c2) -> c``
check_one_mode_observer        7.3                     a class: the one-mode observer, a ``measure``
check_eso_gains                7.5                     ``f(p, g_delta) -> (l1, l2)``
=============================  ======================  ===========================================

Every checker runs the student's code with copies of what it hands over, within a time limit
(TIME_LIMIT s for all calls together), a call budget (CALL_LIMIT) and an output cap
(OUTPUT_LIMIT characters shown); an exception is reported with the student's line, and no
answer makes a checker raise.
"""
from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import html
import io
import math
import numbers
import os
import signal
import sys
import sysconfig
import threading
import time
import traceback
import warnings

import numpy as np
import scipy.optimize

from .controllers import SMCDE, SlidingSurface, extrapolation_weights
from .errorlaw import estimation_error_law
from .exceptions import FlexarmError
from .models import arm_model, control_model
from .modes import characteristic_roots
from .parameters import load_parameters

__all__ = ["Feedback", "check_characteristic_function", "check_state_space",
           "check_sliding_poles", "check_disturbance_average", "check_extrapolation",
           "check_error_law", "check_surface_design", "check_eso_gains", "check_smcde_step",
           "check_one_mode_observer"]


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


# --------------------------------------------------------------------------------------------
# running the student's code: copies, limits, the student's line
# --------------------------------------------------------------------------------------------
#: limits of one check: wall time [s] for all the calls of the student's function together,
#: number of calls, and characters of the student's printed output shown
TIME_LIMIT = 30.0
CALL_LIMIT = 5000
OUTPUT_LIMIT = 2000

_LIBRARY_DIRS = tuple(os.path.realpath(d) for d in
                      {os.path.dirname(os.path.abspath(__file__)), sysconfig.get_paths()["purelib"],
                       sysconfig.get_paths()["platlib"], sysconfig.get_paths()["stdlib"]})


class _Stop(BaseException):
    """Ends a check early (a limit reached, or the student's function failed); carries the
    message. A BaseException, so that a student's ``except Exception`` cannot swallow it."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


class _CappedOutput(io.TextIOBase):
    """Keeps the first OUTPUT_LIMIT characters written, counts the rest."""

    def __init__(self):
        self.kept, self.dropped = [], 0
        self.size = 0

    def writable(self):
        return True

    def write(self, text):
        text = str(text)
        room = OUTPUT_LIMIT - self.size
        if room > 0:
            self.kept.append(text[:room])
            self.size += min(room, len(text))
        self.dropped += max(len(text) - max(room, 0), 0)
        return len(text)


class _Session:
    """The state of one check: calls made, time spent, the limits."""

    current: "_Session | None" = None

    def __init__(self, exercise: str):
        self.exercise, self.calls, self.seconds = exercise, 0, 0.0



def _not_an_answer(ex: str, answer, kind: str = "function", name: str | None = None):
    """The first check of every checker: None when ``answer`` is a callable to run, else the
    feedback (not written yet; or a value where the function or class itself was wanted)."""
    if answer is None:
        return _not_implemented(ex, f"the {kind}")
    if callable(answer):
        return None
    which = f" ({name}, without brackets)" if name else ""
    what = f"a {type(answer).__name__}" if kind == "function" else _a(type(answer).__name__)
    return Feedback(False, f"give the {kind} itself{which}, not {what}.", ex)

def _student_frame(exc: BaseException):
    """The deepest traceback frame outside the library, numpy/scipy and the standard library:
    the line of the student's code that raised (None if there is none)."""
    frames = traceback.extract_tb(exc.__traceback__)
    mine = [fr for fr in frames
            if not os.path.realpath(fr.filename).startswith(_LIBRARY_DIRS)]
    return mine[-1] if mine else None


def _describe(exc: BaseException) -> str:
    """'ZeroDivisionError: division by zero, at line 3 of your code: return 1 / x'."""
    text = f"{type(exc).__name__}: {exc}"
    frame = _student_frame(exc)
    if frame is not None:
        where = f" (line {frame.lineno} of your code"
        if frame.line:
            where += f": {frame.line.strip()}"
        text += where + ")"
    return text


def _alarm(signum, frame):
    raise _Stop("")


def _call(f, args):
    """f(*copies of args), or the exception it raised as a one-line description naming the
    student's line; the call and time budgets of the session apply (the check stops with a
    message when they run out)."""
    session = _Session.current
    if session is not None:
        session.calls += 1
        if session.calls > CALL_LIMIT or session.seconds > TIME_LIMIT:
            raise _Stop(f"your function needed {session.seconds:.1f} s for {session.calls - 1} calls, "
                        f"more than the check allows ({TIME_LIMIT:g} s, {CALL_LIMIT} calls): make it "
                        "faster (no printing, plotting or loops over big arrays inside it) and run "
                        "this cell again.")
    args = copy.deepcopy(args)          # the student gets copies: nothing they change leaks back
    t0 = time.perf_counter()
    timer = _start_timer(session)
    try:
        return f(*args), None
    except _Stop:
        raise _Stop(f"one call of your function ran for more than {TIME_LIMIT:g} s (the check's "
                    "time limit); does it loop forever?") from None
    except Exception as exc:  # the student's code may raise anything
        return None, _describe(exc)
    finally:
        _stop_timer(timer)
        if session is not None:
            session.seconds += time.perf_counter() - t0


def _start_timer(session):
    """A SIGALRM for the time left, when the check runs in the main thread (a notebook)."""
    if session is None or not hasattr(signal, "setitimer") or \
            threading.current_thread() is not threading.main_thread():
        return None
    left = max(TIME_LIMIT - session.seconds, 0.01)
    try:
        old = signal.signal(signal.SIGALRM, _alarm)
    except ValueError:
        return None
    signal.setitimer(signal.ITIMER_REAL, left)
    return old


def _stop_timer(old):
    if old is None:
        return
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGALRM, old)


def _checker(exercise: str):
    """Runs a checker in a session: copies and limits for the student's calls, the student's
    printed output capped, and no exception ever escapes (each becomes feedback)."""
    def decorate(check):
        @functools.wraps(check)
        def run(*args, **kwargs):
            session, previous = _Session(exercise), _Session.current
            _Session.current = session
            out = _CappedOutput()
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out), \
                        warnings.catch_warnings(), np.errstate(all="ignore"):
                    warnings.simplefilter("ignore")     # overflow on a huge answer is judged, not shown
                    feedback = check(*args, **kwargs)
            except _Stop as stop:
                feedback = Feedback(False, stop.message, exercise)
            except Exception as exc:     # a checker's own step failing on a strange answer
                feedback = Feedback(False, f"the checker could not evaluate your answer "
                                           f"({_describe(exc)}); check that it has the type and "
                                           "shape the exercise asks for.", exercise)
            finally:
                _Session.current = previous
            if out.size:
                shown = "".join(out.kept)
                sys.stdout.write(shown if shown.endswith("\n") else shown + "\n")
                if out.dropped:
                    sys.stdout.write(f"[... {out.dropped} more characters printed by your function "
                                     f"not shown (at most {OUTPUT_LIMIT})]\n")
            return feedback
        return run
    return decorate


def _type_problem(value, what: str = "a number") -> str | None:
    """Why ``value`` is not one real finite number (None if it is)."""
    if isinstance(value, str):
        return (f"you return the string {value!r}; return {what} (a float such as 0.5, not text "
                "in quotes)")
    if isinstance(value, (bool, np.bool_)):
        return f"you return the boolean {value!r}; return {what} (a float)"
    if isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim > 0):
        shape = np.shape(value) if not isinstance(value, (list, tuple)) else f"a {type(value).__name__} of {len(value)}"
        return f"you return {shape} values; return {what} (one float: index it or use float(...))"
    if isinstance(value, (complex, np.complexfloating)) or \
            (isinstance(value, np.ndarray) and np.iscomplexobj(value)):
        return f"you return the complex number {value!r}; return {what} (a real float)"
    if not isinstance(value, (numbers.Real, np.ndarray)):
        return f"you return {_a(type(value).__name__)} ({value!r:.60}); return {what} (a float)"
    v = float(value)
    if not math.isfinite(v):
        return f"you return {v!r}; return {what}, finite"
    return None


def _a(noun: str) -> str:
    return ("an " if noun[:1].lower() in "aeiou" else "a ") + noun


def _as_float(value) -> float | None:
    return None if _type_problem(value) else float(value)


def _close(a: float, b: float, rtol: float = 1e-9, atol: float = 1e-12) -> bool:
    return abs(a - b) <= atol + rtol * abs(b)


def _fmt(v: float, rtol: float) -> str:
    """v with the digits the tolerance rtol resolves (two more than -log10 rtol)."""
    digits = max(3, int(math.ceil(-math.log10(rtol))) + 2)
    return f"{v:.{digits}g}"


def _rounding_hint(got: float, expected: float) -> str:
    """A sentence when got is off by a tiny relative amount (a rounded constant), else ''."""
    rel = abs(got - expected) / max(abs(expected), 1e-300)
    if 0 < rel < 1e-4:
        return (f" It is off by a relative {rel:.1e} only: a constant rounded somewhere, or a "
                "number typed from a printout; compute every input from the arguments unrounded.")
    return ""


def _array_problem(value, label: str, shape: tuple) -> tuple[np.ndarray | None, str | None]:
    """value as a real float array of ``shape``, or the reason it is not one."""
    if isinstance(value, (list, tuple)):
        return None, (f"{label} is a Python {type(value).__name__}; return it as a numpy array "
                      f"(np.array(...)) of shape {shape}")
    if not isinstance(value, np.ndarray):
        return None, f"{label} is a {type(value).__name__}; return a numpy array of shape {shape}"
    if np.iscomplexobj(value):
        return None, (f"{label} has complex entries (dtype {value.dtype}); the model is real: "
                      "build it from real numbers (a float array)")
    if value.dtype.kind not in "fiu":
        return None, f"{label} has dtype {value.dtype}; return an array of floats"
    if value.shape != shape:
        hint = " (a column: B.reshape(-1, 1))" if label == "B" and value.shape == (shape[0],) else ""
        return None, f"{label} has shape {value.shape}, expected {shape}{hint}"
    v = value.astype(float)
    if not np.all(np.isfinite(v)):
        return None, f"{label} has entries that are not finite numbers (NaN or inf)"
    return v, None


# --------------------------------------------------------------------------------------------
# 1.2  the characteristic equation
# --------------------------------------------------------------------------------------------
_CHAR_RATIOS = (0.0, 1e-4, 7.795e-4, 1e-2, 0.0697, 0.3, 1.0, 10.0, 1e2, 1e4)
_LAM_MAX = 14.0
#: roots to this relative accuracy: what the exercise teaches is the equation, and a right
#: equation evaluated as the numerical 2 x 2 determinant loses ~1e-5 to cancellation at r = 1e4
_CHAR_RTOL = 1e-4


def _beam(lam):
    return math.cos(lam) * math.sinh(lam) - math.sin(lam) * math.cosh(lam)


#: the usual wrong equations, each with what to say when the student's roots are its roots
_CHAR_MISTAKES = (
    (lambda lam, r: _beam(lam) + r * lam**3 * (1 + math.cos(lam) * math.cosh(lam)),
     "the hub term has the wrong sign: a heavier hub must lower every root, towards the "
     "clamped-free roots of 1 + cos(lambda) cosh(lambda) = 0."),
    (lambda lam, r: _beam(lam) - r * lam**2 * (1 + math.cos(lam) * math.cosh(lam)),
     "the hub term has lambda^2 where the equation has lambda^3: mu = r lambda^3 / 2 comes from "
     "omega^2 = beta^4 EI / (rho A) in the hub condition."),
    (lambda lam, r: _beam(lam) - r * lam**3 * math.cos(lam) * math.cosh(lam),
     "the '1 +' of the hub term is missing: (sin - sinh)(sin + sinh) + (cos + cosh)^2 = "
     "2 (1 + cos(lambda) cosh(lambda))."),
    (lambda lam, r: _beam(lam),
     "your function does not depend on r: that is the pinned-free beam, with no hub."),
    (lambda lam, r: math.cos(lam) * math.sinh(lam) + math.sin(lam) * math.cosh(lam)
     - r * lam**3 * (1 + math.cos(lam) * math.cosh(lam)),
     "the beam part has a wrong sign: with no hub (r = 0) it must give tan(lambda) = "
     "tanh(lambda), cos(lambda) sinh(lambda) - sin(lambda) cosh(lambda)."),
)


class _Failed(Exception):
    """The student's function failed inside a root search; carries the description."""


def _roots(f, r: float, student: bool = True) -> np.ndarray:
    """The roots of lam -> f(lam, r) on (0.05, _LAM_MAX): a scan on a 0.05 grid (roots of the
    equation are about pi apart), then Brent's method on each sign change."""
    def value(lam):
        if not student:
            return f(lam, r)
        out, err = _call(f, (float(lam), float(r)))
        if err:
            raise _Failed(f"your function raised {err} at lambda = {lam:.6g}, r = {r:g}.")
        if out is None:
            raise _Failed("None")
        problem = _type_problem(out)
        if problem:
            raise _Failed(f"at lambda = {lam:.6g}, r = {r:g} {problem}.")
        return float(out)
    grid = np.linspace(0.05, _LAM_MAX, 280)
    vals = [value(lam) for lam in grid]
    roots = []
    for i in range(len(grid) - 1):
        if vals[i] == 0.0:
            roots.append(float(grid[i]))
        elif vals[i] * vals[i + 1] < 0:
            roots.append(float(scipy.optimize.brentq(value, grid[i], grid[i + 1], xtol=1e-13,
                                                     rtol=1e-13)))
    return np.array(roots)


def _same_roots(got, expected) -> bool:
    return len(got) == len(expected) and np.allclose(got, expected, rtol=_CHAR_RTOL, atol=0.0)


@_checker("1.2")
def check_characteristic_function(f) -> Feedback:
    """Exercise 1.2: ``f(lam, r) -> float``, the hub-beam characteristic function.

    Any nonzero multiple of the library's equation is right (a root is a root), so the roots
    of ``f`` in lambda in (0, 14) are compared with :func:`~flexarm_lib.modes.characteristic_roots`
    for r = I_h / (rho A l^3) from 0 (pinned-free) to 1e4 (almost clamped-free), including the
    printed and calibrated Table 1 hubs, to 1e-4 relative. A wrong equation that matches one
    of the usual mistakes at every r is named.
    """
    ex = "1.2"
    problem = _not_an_answer(ex, f, name="my_characteristic")
    if problem:
        return problem
    for r in _CHAR_RATIOS:
        expected = characteristic_roots(r, 4)
        try:
            got = _roots(f, r)
        except _Failed as fail:
            if str(fail) == "None":
                return _not_implemented(ex, "your function")
            return Feedback(False, str(fail), ex)
        if _same_roots(got, expected):
            continue
        shown = ", ".join(_fmt(v, _CHAR_RTOL) for v in got[:5]) or "none"
        msg = (f"for r = {r:g} the roots of your function in 0 < lambda < {_LAM_MAX:g} are [{shown}], "
               f"expected [{', '.join(_fmt(v, _CHAR_RTOL) for v in expected)}] (to {_CHAR_RTOL:g} relative).")
        for wrong, hint in _CHAR_MISTAKES:
            if _same_roots(got, _roots(wrong, r, student=False)):
                return Feedback(False, msg + " It looks as if " + hint, ex)
        if r == 0.0:
            hint = (" With no hub (r = 0) the roots must be those of tan(lambda) = tanh(lambda), the "
                    "pinned-free beam: check the beam part, cos(lambda) sinh(lambda) - "
                    "sin(lambda) cosh(lambda).")
        else:
            hint = (" Your roots at r = 0 (no hub) are right, so the beam part is; check the hub "
                    "term r lambda^3 (1 + cos(lambda) cosh(lambda)) and its sign.")
        return Feedback(False, msg + hint, ex)
    return Feedback(True, f"the roots of your function agree with the library's to {_CHAR_RTOL:g} "
                          f"for {len(_CHAR_RATIOS)} hub inertias from r = 0 (pinned-free) to r = 1e4 "
                          "(almost clamped-free).", ex)


# --------------------------------------------------------------------------------------------
# 2.1  the state-space model (1)-(2)
# --------------------------------------------------------------------------------------------
_SS_RTOL = 1e-9


@_checker("2.1")
def check_state_space(f) -> Feedback:
    """Exercise 2.1: ``f(params, n_modes) -> (A, B, C)``, the n-mode model (1)-(2), errata fixed.

    Compared with :func:`~flexarm_lib.models.arm_model` for both parameter sets and n = 1, 2, 3
    (A, B, C real float arrays of shapes (2n+2, 2n+2), (2n+2, 1), (2, 2n+2), to 1e-9
    relative); the shapes and frequencies come from ``hub_beam_modes(params, n_modes)``.
    """
    ex = "2.1"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem
    for name in ("table1_calibrated", "table1"):
        params = load_parameters(name)
        for n in (1, 2, 3):
            out, err = _call(f, (params, n))
            if err:
                return Feedback(False, f"for {name}, n_modes = {n} your function raised {err}.", ex)
            if out is None:
                return _not_implemented(ex, "your function")
            if all(hasattr(out, m) for m in ("A", "B", "C")) and not isinstance(out, tuple):
                return Feedback(False, f"you return {_a(type(out).__name__)} object; the exercise asks "
                                       "for the tuple (A, B, C) of numpy arrays (for a python-control "
                                       "system: return sys.A, sys.B, sys.C).", ex)
            if not isinstance(out, (tuple, list)) or len(out) != 3:
                return Feedback(False, f"return the three matrices as a tuple (A, B, C); you return "
                                       f"{_a(type(out).__name__)}.", ex)
            ref = arm_model(params, n)
            mats = {}
            for label, value, exp in zip("ABC", out, (ref.A, ref.B, ref.C)):
                arr, problem = _array_problem(value, label, exp.shape)
                if problem:
                    return Feedback(False, f"for n_modes = {n}: {problem} (the state has 2n + 2 = "
                                           f"{2 * n + 2} entries).", ex)
                mats[label] = arr
            for label, exp in zip("ABC", (ref.A, ref.B, ref.C)):
                got = mats[label]
                scale = np.abs(exp).max()
                err = np.abs(got - exp) - _SS_RTOL * np.abs(exp) - 1e-12 * scale
                if np.all(err <= 0):
                    continue
                i, j = np.unravel_index(np.argmax(err), exp.shape)
                rel = abs(got[i, j] - exp[i, j]) / max(abs(exp[i, j]), 1e-300)
                msg = (f"for {name}, n_modes = {n}: {label}[{i}, {j}] = {_fmt(got[i, j], _SS_RTOL)}, "
                       f"expected {_fmt(exp[i, j], _SS_RTOL)} (the check is to {_SS_RTOL:g} relative).")
                hint = ""
                if label == "C" and i == 1:
                    hint = (" The hub angle is the slope of the deflection at the hub, "
                            "phi_i'(0): the printed phi_1'(l), phi_n(l) are the erratum.")
                elif label == "B" and np.allclose(got * ref.total_inertia, exp * ref.total_inertia ** 2,
                                                  rtol=1e-9):
                    hint = " B carries the factor 1/I_t."
                elif exp[i, j] != 0 and _close(got[i, j], -exp[i, j], 1e-9, 0.0):
                    hint = (" That entry has the wrong sign: each mode's block is "
                            "[0 1; -omega_i^2, -2 zeta_i omega_i].")
                elif exp[i, j] != 0 and rel < 1e-4:
                    hint = (f" It is off by a relative {rel:.1e} only: a rounded constant or a "
                            "frequency computed another way; take omega_i and the shapes from "
                            "hub_beam_modes and the parameters unrounded.")
                elif label == "A" and i == 1:
                    hint = " The rigid mode is a double integrator: its block is [0 1; 0 0]."
                return Feedback(False, msg + hint, ex)
    return Feedback(True, "A, B and C agree with arm_model for both parameter sets and 1 to 3 modes.", ex)


# --------------------------------------------------------------------------------------------
# 3.2  the sliding poles of the paper's surface
# --------------------------------------------------------------------------------------------
#: what the exercise teaches: the real pole and the pair's natural frequency to 1e-3, and the
#: pair's damping ratio (about 0.003, the point of the exercise) to 1 % of itself
_POLE_RTOL, _ZETA_RTOL = 1e-3, 1e-2


def _match(got: np.ndarray, expected: np.ndarray, rtol: float) -> bool:
    left = list(got)
    for e in expected:
        j = int(np.argmin([abs(g - e) for g in left]))
        if abs(left[j] - e) > rtol * max(abs(e), 1e-12):
            return False
        left.pop(j)
    return True


def _pole_parts(p: np.ndarray):
    """(real pole, natural frequency, damping ratio) of one real pole and a complex pair, or
    None for another pattern."""
    real = p[np.abs(p.imag) <= 1e-12 * np.maximum(np.abs(p), 1.0)]
    pair = p[np.abs(p.imag) > 1e-12 * np.maximum(np.abs(p), 1.0)]
    if len(real) != 1 or len(pair) != 2:
        return None
    wn = float(np.abs(pair[0]))
    return float(real[0].real), wn, float(-pair[0].real / wn)


@_checker("3.2")
def check_sliding_poles(poles) -> Feedback:
    """Exercise 3.2: the three sliding poles [1/s] of the paper's surface (all c_i = 0.8931)
    on the calibrated set's control model, in any order, a complex pole with its conjugate.

    Judged on what the exercise teaches: the real pole and the pair's natural frequency to
    1e-3 relative, the pair's damping ratio to 1 % of itself (it is about 0.003: a pole pair
    within 1e-3 of |p| can still have a damping 30 % off).
    """
    ex = "3.2"
    if poles is None:
        return Feedback(False, "Not yet implemented: the poles are still None. Compute them, then "
                               "run this cell again.", ex)
    if isinstance(poles, str) or (isinstance(poles, (list, tuple, np.ndarray)) and
                                  any(isinstance(v, str) for v in np.ravel(np.asarray(poles, dtype=object)))):
        return Feedback(False, f"give the poles as numbers (complex numbers such as -0.05+15j), not "
                               f"text: got {poles!r}.", ex)
    try:
        p = np.asarray(poles, dtype=complex).reshape(-1)
    except (TypeError, ValueError):
        return Feedback(False, f"give the poles as a list or array of three numbers, got {poles!r:.80}.", ex)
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
    want = _pole_parts(expected)
    have = _pole_parts(p)
    if have is not None and _close(have[0], want[0], _POLE_RTOL, 0.0) and \
            _close(have[1], want[1], _POLE_RTOL, 0.0) and _close(have[2], want[2], _ZETA_RTOL, 0.0):
        return Feedback(True, f"the sliding poles are {want[0]:.4f} and a pair of natural frequency "
                              f"{want[1]:.4f} rad/s and damping ratio {want[2]:.4f}: a real pole at "
                              "-c1/c2 and a pair far less damped than the open-loop mode.", ex)
    shown = ", ".join(f"{complex(v):.5g}" for v in p)
    if have is None:
        return Feedback(False, f"got [{shown}]: expected one real pole and a complex pair (the "
                               "quadratic factor of the numerator has complex roots).", ex)
    msg = (f"got a real pole {have[0]:.5g} and a pair with natural frequency {have[1]:.5g} rad/s "
           f"and damping ratio {have[2]:.4g}; the check wants the real pole and the natural "
           f"frequency to {_POLE_RTOL:g} relative and the damping ratio to {_ZETA_RTOL:.0%} of itself.")
    w, z, phi = cm.omega[0], cm.zeta[0], cm.slope_at_hub[0]
    open_loop = _pole_parts(np.r_[-1.0, np.roots([1.0, 2 * z * w, w * w])])
    if have[0] > 0 and have[2] < 0:
        hint = " Every sign is flipped: the poles of a stable motion have negative real parts."
    elif _close(have[1], open_loop[1], _POLE_RTOL, 0.0) and _close(have[2], open_loop[2], _ZETA_RTOL, 0.0):
        hint = (" Your pair is the open-loop first mode: on the surface the rigid and flexible "
                f"accelerations are coupled, which adds phi_1'(0) s^2 = {phi:.4f} s^2 to the quadratic.")
    elif _close(have[0], want[0], _POLE_RTOL, 0.0) and _close(have[1], want[1], _POLE_RTOL, 0.0):
        hint = (" The real pole and the pair's frequency are right but its damping is not: the "
                "damping is the small number the exercise is about; compute the pair from the "
                "quadratic (1 + phi_1'(0)) s^2 + 2 zeta w s + w^2 without rounding its coefficients.")
    elif _close(have[0], want[0], _POLE_RTOL, 0.0):
        hint = " The real pole is right; check the quadratic factor (1 + phi_1'(0)) s^2 + 2 zeta w s + w^2."
    else:
        hint = " Factor the numerator of c (sI - A)^-1 B with equal c_i: (1 + s) times a quadratic."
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
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + (ue + uep),
     "the 1/2 of the trapezoid is missing: (1/delta) integral u_eq dt = (u_eq(T) + u_eq(T - delta)) / 2."),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + 1.5 * uep - 0.5 * ue,
     "X_c has the wrong sign: X_c(T) = -(u_eq(T) - u_eq(T - delta)) / 2 is subtracted, "
     "u_eq(T - delta) - X_c(T) = (u_eq(T) + u_eq(T - delta)) / 2."),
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
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - ue + 0.5 * (ue + uep),
     "you subtracted u_eq(T) where the held torque u(T - delta) belongs: the torque applied over "
     "the last period is the one computed at its start."),
)
_AVG_RTOL = 1e-9


@_checker("4.2")
def check_disturbance_average(f) -> Feedback:
    """Exercise 4.2: ``f(s, s_prev, u_prev, u_eq, u_eq_prev, g, delta) -> float``, the average
    of d over the last period, (13), written with the torque u(T - delta) held over it.

    Cases come from the library's :class:`~flexarm_lib.controllers.SMCDE` itself (its
    ``d_avg`` after a step), with boundary layer and signum, three periods, and edge cases;
    to 1e-9 relative.
    """
    ex = "4.2"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem
    names = "(s, s_prev, u_prev, u_eq, u_eq_prev, g, delta)"
    for case in _average_cases():
        args, expected = case[:7], case[7]
        out, err = _call(f, args)
        shown_args = ", ".join(_fmt(a, _AVG_RTOL) for a in args)
        if err:
            return Feedback(False, f"your function raised {err} for {names} = ({shown_args}).", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        problem = _type_problem(out, "the average in N m")
        if problem:
            return Feedback(False, f"for {names} = ({shown_args}) {problem}.", ex)
        got = float(out)
        if _close(got, expected, _AVG_RTOL, 1e-12):
            continue
        msg = (f"for {names} = ({shown_args}) you return {_fmt(got, _AVG_RTOL)}, expected "
               f"{_fmt(expected, _AVG_RTOL)} N m (to {_AVG_RTOL:g} relative).")
        outs = [_as_float(_call(f, c[:7])[0]) for c in _average_cases()]
        for wrong, hint in _AVERAGE_MISTAKES:
            if all(o is not None and _close(o, wrong(*c[:7]), 1e-9, 1e-12)
                   for o, c in zip(outs, _average_cases())):
                return Feedback(False, msg + " It looks as if " + hint, ex)
        return Feedback(False, msg + (_rounding_hint(got, expected) or
                                      " Start from s' = g (u + d - u_eq) integrated over one period."), ex)
    return Feedback(True, "your d_average agrees with the library's SMCDE to 1e-9 on 15 cases "
                          "(signum and boundary layer, delta from 0.1 to 20 ms, constant s and u_eq).", ex)


# --------------------------------------------------------------------------------------------
# 4.3  the Taylor extrapolation (14)
# --------------------------------------------------------------------------------------------
_EXT_RTOL = 1e-9


def _extrapolation_cases(order: int) -> list[list[float]]:
    """Histories (newest first) of length order + 1: constant, ramp, parabola, cubic, a sampled
    sine and random values."""
    j = np.arange(order + 1, dtype=float)              # j periods back
    rng = np.random.default_rng(14 + order)
    return [list(0.3 + 0 * j), list(0.1 - 0.02 * j), list(0.2 + 0.01 * j - 0.003 * j**2),
            list(0.05 * j**3 - 0.1 * j), list(0.5 * np.sin(2 * np.pi * 4.15 * 1e-3 * (10 - j))),
            list(rng.normal(size=order + 1))]


def _student_weights(f, order: int):
    """The weights w with f(h, order) = w . h, read from unit histories, if f is linear on the
    checker's cases (else None)."""
    w = []
    for j in range(order + 1):
        out, err = _call(f, ([1.0 if i == j else 0.0 for i in range(order + 1)], order))
        v = None if err else _as_float(out)
        if v is None:
            return None
        w.append(v)
    w = np.array(w)
    for hist in _extrapolation_cases(order):
        out, err = _call(f, (list(hist), order))
        v = None if err else _as_float(out)
        if v is None or not _close(v, float(np.dot(w, hist)), 1e-9, 1e-12):
            return None
    return w


def _nabla_weights(order: int, sign: float) -> np.ndarray:
    """sum_i (sign)^i nabla^i d(T) as weights on the history (newest first)."""
    w = np.zeros(order + 1)
    for i in range(order + 1):
        for j in range(i + 1):
            w[j] += sign**i * (-1) ** j * math.comb(i, j)
    return w


@_checker("4.3")
def check_extrapolation(f) -> Feedback:
    """Exercise 4.3: ``f(history, order) -> float``, d_estimated of (14) from the past averages
    ``history`` = [d_average(T), d_average(T - delta), ...] (newest first, order + 1 values),
    for order 0 to 3.

    Expected: the library's polynomial extrapolation (:func:`extrapolation_weights`), exact
    for a polynomial of degree ``order`` in the averages. Each order is judged separately; the
    student gets a copy of each history (a function that changes it in place changes nothing).
    """
    ex = "4.3"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem
    results, first_fail = {}, None
    for order in range(4):
        w = extrapolation_weights(order)
        ok = True
        for hist in _extrapolation_cases(order):
            out, err = _call(f, (list(hist), order))
            shown_hist = "[" + ", ".join(_fmt(v, _EXT_RTOL) for v in hist) + "]"
            if err:
                return Feedback(False, f"for order {order} and history {shown_hist} your "
                                       f"function raised {err}.", ex)
            if out is None:
                return _not_implemented(ex, "your function")
            problem = _type_problem(out, "the estimate in N m")
            if problem:
                return Feedback(False, f"for order {order} and history {shown_hist} {problem}.", ex)
            got, expected = float(out), float(np.dot(w, hist))
            if not _close(got, expected, _EXT_RTOL, 1e-12):
                ok = False
                if first_fail is None:
                    first_fail = (order, shown_hist, got, expected)
                break
        results[order] = ok
    if all(results.values()):
        return Feedback(True, "orders 0 to 3 all extrapolate like the library (exact for a polynomial "
                              "of the order's degree).", ex)
    order, shown_hist, got, expected = first_fail
    right = [o for o, ok in results.items() if ok]
    summary = (f"Right for order{'s' if len(right) > 1 else ''} {', '.join(map(str, right))}; "
               if right else "Wrong for every order; ")
    msg = (summary + f"for order {order} and history {shown_hist} (newest first) "
           f"you return {_fmt(got, _EXT_RTOL)}, expected {_fmt(expected, _EXT_RTOL)}.")
    ws = _student_weights(f, order)
    w = extrapolation_weights(order)
    if _rounding_hint(got, expected):
        return Feedback(False, msg + _rounding_hint(got, expected), ex)
    same = lambda a, b: a is not None and np.allclose(a, b, rtol=1e-9, atol=1e-12)
    if ws is None:
        hint = (" Your function is not a fixed weighted sum of the history, as (14) is: "
                "d_est = sum_i delta^i d^(i)(T) / i!, with each derivative a combination of the averages.")
    elif same(ws, extrapolation_weights(order, "backward")) and order >= 2:
        hint = (" You took the derivatives literally as backward differences, "
                "d^(i) = nabla^i d / delta^i. For orders 0 and 1 that is exact, but for order 2 the "
                "curve through three averages is a quadratic, whose nabla^2 / delta^2 is exact while "
                "nabla / delta is its slope at T - delta/2, not at T (the table: nabla^i / delta^i "
                "is the i-th derivative at T - i delta / 2). Use the derivatives at T of that "
                "polynomial: then (14) becomes Newton's backward formula, d_est = sum_i nabla^i d_average(T).")
    elif same(ws[::-1], w):
        hint = (" You read the history oldest first: history[0] is the newest average d_average(T), "
                "history[-1] the oldest.")
    elif same(ws, _nabla_weights(order, -1.0)):
        hint = (" The differences have the wrong sign: nabla d(T) = d(T) - d(T - delta), the newest "
                "minus the one before.")
    elif order >= 1 and same(ws, np.eye(order + 1)[0]):
        hint = (" You return the newest average for every order: that is order 0, which leaves the "
                "lag of the average. Order n adds the terms delta^i d^(i)(T) / i! up to i = n.")
    elif not _close(float(np.sum(ws)), 1.0, 1e-9, 1e-12):
        hint = (f" A constant history must return the constant, but your weights on the history add "
                f"up to {np.sum(ws):.6g}, not 1: check the sign and the factorial of each term.")
    else:
        hint = (" A ramp must continue the ramp by one step, a parabola the parabola: write the "
                "polynomial through the last order + 1 averages and evaluate it one period ahead.")
    return Feedback(False, msg + hint, ex)


# --------------------------------------------------------------------------------------------
# 5.2  the estimation-error law
# --------------------------------------------------------------------------------------------
_LAW_CASES = ((0.5, 2 * np.pi * 4.15, 1e-3, 1), (0.5, 2 * np.pi * 10.0, 1e-3, 1),
              (0.5, 2 * np.pi * 4.15, 1e-3, 0), (1.0, 2 * np.pi * 10.0, 5e-3, 2),
              (0.2, 2 * np.pi * 40.0, 2e-3, 1), (0.5, 2 * np.pi * 1.0, 1e-4, 3),
              (0.5, 2 * np.pi * 25.0, 1e-2, 0))
_LAW_RTOL = 1e-6


def _law(A, w, delta, n, sinc):
    x = w * delta
    sc = sinc(x)
    return math.sqrt(0.5 * A * A * (1 - sc * sc) + 0.5 * A * A * sc * sc * (2 * math.sin(x / 2)) ** (2 * n + 2))


_LAW_MISTAKES = (
    (lambda A, w, d, n: A * math.sqrt(0.5 * (1 - (math.sin(w * d / 2) / (w * d / 2)) ** 2)),
     "that is the hold part alone: add the prediction part in quadrature (it dominates for order 0)."),
    (lambda A, w, d, n: A * w * d / math.sqrt(24),
     "that is the small-angle limit A omega delta / sqrt(24) of the hold part; use the exact sinc."),
    (lambda A, w, d, n: _law(A, w, d, n, lambda x: float(np.sinc(x / 2))),
     "numpy's sinc(t) is sin(pi t) / (pi t): np.sinc(x / 2) is sin(pi x / 2) / (pi x / 2). Call it "
     "with x / (2 pi), or write sin(x/2) / (x/2)."),
    (lambda A, w, d, n: _law(A, w, d, n, lambda x: float(np.sinc(x))),
     "numpy's sinc(t) is sin(pi t) / (pi t): call it with x / (2 pi), or write sin(x/2) / (x/2)."),
    (lambda A, w, d, n: _law(A, w, d, n, lambda x: math.sin(x) / x),
     "the sinc of the hold is sin(x/2) / (x/2), the mean of e^{j omega t} over one period, not sin(x) / x."),
    (lambda A, w, d, n: math.sqrt(2) * _law(A, w, d, n, lambda x: math.sin(x / 2) / (x / 2)),
     "off by sqrt 2: the RMS of A sin is A / sqrt 2."),
    (lambda A, w, d, n: _law(A, w, d, n, lambda x: math.sin(x / 2) / (x / 2)) ** 2,
     "that is the mean square: the law gives the RMS, its square root."),
    (lambda A, w, d, n: _law(A, w, d, n - 1, lambda x: math.sin(x / 2) / (x / 2)) if n > 0 else
     _law(A, w, d, -1, lambda x: math.sin(x / 2) / (x / 2)),
     "the power of the prediction error is one short: order n leaves |2 sin(x/2)|^(n+1), so its "
     "square has the power 2n + 2."),
)


@_checker("5.2")
def check_error_law(f) -> Feedback:
    """Exercise 5.2: ``f(amplitude, omega, delta, order) -> float``, the predicted RMS of the
    continuous estimation error d - d_est [N m] for d = amplitude sin(omega t) and Taylor order
    ``order`` (hold and prediction parts together), against
    :func:`~flexarm_lib.errorlaw.estimation_error_law` to 1e-6 relative, for omega delta from
    6e-4 to 1.6 rad and orders 0 to 3."""
    ex = "5.2"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem
    for A, w, d, n in _LAW_CASES:
        out, err = _call(f, (A, w, d, n))
        where = f"A = {A} N m, omega = {w:.6g} rad/s, delta = {d * 1e3:g} ms, order {n}"
        if err:
            return Feedback(False, f"your function raised {err} for {where}.", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        problem = _type_problem(out, "the RMS error in N m")
        if problem:
            return Feedback(False, f"for {where} {problem}.", ex)
        got = float(out)
        expected = float(estimation_error_law(A, w, d, n)["total"])
        if _close(got, expected, _LAW_RTOL):
            continue
        msg = (f"for {where} (omega delta = {w * d:.4f} rad) you return {_fmt(got, _LAW_RTOL)}, "
               f"expected {_fmt(expected, _LAW_RTOL)} N m (to {_LAW_RTOL:g} relative).")
        for wrong, hint in _LAW_MISTAKES:
            try:
                if _close(got, float(wrong(A, w, d, n)), _LAW_RTOL):
                    return Feedback(False, msg + " It looks as if " + hint, ex)
            except (ValueError, ZeroDivisionError, OverflowError):
                continue
        hint = _rounding_hint(got, expected) or (
            " The mean square is (A^2/2)(1 - sinc^2) + (A^2/2) sinc^2 (2 sin(x/2))^(2n+2), "
            "with x = omega delta and sinc = sin(x/2)/(x/2).")
        return Feedback(False, msg + hint, ex)
    return Feedback(True, f"your law agrees with estimation_error_law to 1e-6 on {len(_LAW_CASES)} cases "
                          "(omega delta from 6e-4 to 1.6 rad, orders 0 to 3).", ex)


# --------------------------------------------------------------------------------------------
# 6.1  a designed sliding surface
# --------------------------------------------------------------------------------------------
_DESIGN_RTOL = 1e-6


def _design_cases():
    cal = control_model(load_parameters("table1_calibrated"))
    prn = control_model(load_parameters("table1"))
    return ((cal, (-2.0, complex(-10.556, 10.77), complex(-10.556, -10.77)), 0.8931),
            (cal, (-1.0, -5.0, -20.0), 1.0),
            (prn, (-3.0, complex(-8.0, 6.0), complex(-8.0, -6.0)), 0.5),
            (cal, (-0.5, complex(-2.0, 14.9), complex(-2.0, -14.9)), 2.0))


def _poles_text(poles) -> str:
    fmt = lambda v: f"{v.real:.7g}{v.imag:+.7g}j" if v.imag else f"{v.real:.7g}"
    return "[" + ", ".join(fmt(complex(v)) for v in poles) + "]"


def _c_text(c) -> str:
    return "[" + ", ".join(f"{v:.7g}" for v in c) + "]"


@_checker("6.1")
def check_surface_design(f) -> Feedback:
    """Exercise 6.1: ``f(model, poles, c2) -> [c1, c2, c3, c4]``, the gradients whose sliding
    poles (the zeros of c (sI - A)^-1 B on the control model) are ``poles``, with c2 as given.

    The student gets copies of the model and of the pole list; the sliding poles of the
    student's surface are computed by :meth:`SlidingSurface.sliding_poles` (an eigenvalue
    problem, independent of the linear equations the student solves) and compared with the
    checker's own copy of the requested poles to 1e-6 relative.
    """
    ex = "6.1"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem
    for model, poles, c2 in _design_cases():
        out, err = _call(f, (model, list(poles), c2))
        if err:
            return Feedback(False, f"your function raised {err} for poles {_poles_text(poles)}, c2 = {c2}.", ex)
        if out is None:
            return _not_implemented(ex, "your function")
        if isinstance(out, str) or (isinstance(out, (list, tuple)) and any(isinstance(v, str) for v in out)):
            return Feedback(False, f"return the four gradients as numbers, not text: got {out!r:.80}.", ex)
        try:
            arr = np.asarray(out)
            if np.iscomplexobj(arr):
                return Feedback(False, f"your gradients are complex ({arr.dtype}); they must be real: "
                                       "solve the equations with real coefficients (the pole pair's "
                                       "product and sum are real).", ex)
            c = arr.astype(float).reshape(-1)
        except (TypeError, ValueError):
            return Feedback(False, f"return the four gradients [c1, c2, c3, c4] as numbers, got "
                                   f"{out!r:.80}.", ex)
        if c.size != 4 or not np.all(np.isfinite(c)):
            return Feedback(False, f"return four finite gradients [c1, c2, c3, c4], got {out!r:.80}.", ex)
        if not _close(c[1], c2, 1e-12):
            return Feedback(False, f"c2 = {c[1]:.6g}, but it must stay as given ({c2}): s is defined "
                                   "up to a factor, and c2 fixes that factor.", ex)
        want = np.asarray(poles, dtype=complex)
        try:
            surf = SlidingSurface(c)
            with np.errstate(all="ignore"):
                got = np.linalg.eigvals(surf.sliding_dynamics(model))
        except FlexarmError as exc:
            return Feedback(False, f"for poles {_poles_text(poles)} your c = {_c_text(c)} gives "
                                   f"no sliding dynamics ({exc}).", ex)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError, OverflowError):
            got = np.array([np.nan])
        if not np.all(np.isfinite(got)):
            return Feedback(False, f"for poles {_poles_text(poles)} your c = {_c_text(c)} gives no finite "
                                   "sliding poles: the gradients are far too large.", ex)
        if _match(got, want, _DESIGN_RTOL):
            try:                                           # g > 0 is required for the reaching law
                surf.input_gain(model)
            except ValueError:
                return Feedback(False, f"the poles are right but c2 + c4 phi_1'(0) <= 0 for c = "
                                       f"{_c_text(c)}: no k > 0 can reach that surface.", ex)
            continue
        msg = (f"for poles {_poles_text(want)} your c = {_c_text(c)} gives sliding poles "
               f"{_poles_text(np.sort_complex(got))} (to {_DESIGN_RTOL:g} relative).")
        hint = (" Match the cubic b1 (c1 + c2 s)(s^2 + 2 zeta w s + w^2) + b2 s^2 (c3 + c4 s) to "
                "K (s - p1)(s - p2)(s - p3): four linear equations in c1, c3, c4 and K.")
        if _match(-got, want, _DESIGN_RTOL):
            hint = " Every pole has the wrong sign: (s - p) has the root p, not -p."
        elif np.all(got.real > 0):
            hint = (" Your poles are unstable: check the sign of the right-hand side of your linear "
                    "equations, K times the coefficients of (s - p1)(s - p2)(s - p3).")
        return Feedback(False, msg + hint, ex)
    return Feedback(True, "your gradients place the sliding poles where asked, to 1e-6, on four cases "
                          "(both parameter sets, real and complex poles, four values of c2).", ex)


# --------------------------------------------------------------------------------------------
# 7.5  the ESO's gains
# --------------------------------------------------------------------------------------------
def _eso_cases():
    """Six fixed cases and four drawn afresh at every check (a table of the fixed cases is not
    an answer)."""
    rng = np.random.default_rng()
    fresh = [(float(rng.uniform(0.05, 0.95)), float(rng.uniform(0.02, 0.5))) for _ in range(4)]
    return [(p, gd) for p in (0.0, 0.5, 0.9) for gd in (0.075, 0.2)] + fresh


@_checker("7.5")
def check_eso_gains(f) -> Feedback:
    """Exercise 7.5: ``f(z_o, g_delta) -> (l1, l2)``, the gains of the ESO on the sliding variable
    whose error dynamics e(T + delta) = (I - L H) F e(T), A = [[1, g delta], [0, 1]], C = [1, 0],
    L = [l1, l2], have the double pole z_o.

    The student's gains are put into that matrix and its characteristic polynomial (trace and
    determinant) compared with (z - z_o)^2, on six fixed cases and four drawn at random; then
    the gains drive the library's ESO update on a constant disturbance, which must converge.
    """
    ex = "7.5"
    problem = _not_an_answer(ex, f)
    if problem:
        return problem

    def gains(p, gd):
        out, err = _call(f, (p, gd))
        if err:
            raise _Stop(f"your function raised {err} for z_o = {p:.6g}, g delta = {gd:.6g}.")
        if out is None:
            return None
        if isinstance(out, (str, bytes)) or not hasattr(out, "__len__") or len(out) != 2:
            raise _Stop(f"return the two gains (l1, l2) as a tuple of two numbers, got {out!r:.80} "
                        f"for z_o = {p:.6g}, g delta = {gd:.6g}.")
        vals = []
        for name, v in zip(("l1", "l2"), out):
            problem = _type_problem(v, f"{name} as a number")
            if problem:
                raise _Stop(f"for z_o = {p:.6g}, g delta = {gd:.6g}: {problem.replace('you return', name + ' is')}.")
            vals.append(float(v))
        return vals

    for p, gd in _eso_cases():
        out = gains(p, gd)
        if out is None:
            return _not_implemented(ex, "your function")
        l1, l2 = out
        M = (np.eye(2) - np.outer([l1, l2], [1.0, 0.0])) @ np.array([[1.0, gd], [0.0, 1.0]])
        tr, det = float(np.trace(M)), float(np.linalg.det(M))
        if not (_close(tr, 2 * p, 1e-9, 1e-12) and _close(det, p * p, 1e-9, 1e-12)):
            poles = np.roots([1.0, -tr, det])
            shown = ", ".join(f"{complex(z):.6g}" if abs(complex(z).imag) > 0 else f"{complex(z).real:.6g}"
                              for z in poles)
            return Feedback(False, f"for z_o = {p:.6g}, g delta = {gd:.6g} your gains ({l1:.6g}, {l2:.6g}) "
                                   f"put the error poles at [{shown}], not a double pole at z_o = {p:.6g}. "
                                   "Write (I - L H) F out as a 2 x 2 matrix; its characteristic "
                                   "polynomial z^2 - trace z + det must equal (z - z_o)^2.", ex)
    # the gains at work: a constant disturbance seen through s' = g (v + d)
    p, gd, d = 0.6, 0.075, 0.3
    out = gains(p, gd)
    if out is None:
        return _not_implemented(ex, "your function")
    l1, l2 = out
    s = s_hat = d_hat = 0.0
    for _ in range(200):
        s += gd * d                                       # v = 0: the increment of s is g delta d
        e = s - (s_hat + gd * d_hat)
        s_hat, d_hat = s_hat + gd * d_hat + l1 * e, d_hat + l2 * e
    if not _close(d_hat, d, 1e-9, 1e-12):
        return Feedback(False, f"the poles are right, but with your gains the estimate of a constant "
                               f"{d} N m ends at {d_hat:.10g}.", ex)
    return Feedback(True, "your gains place both error poles at z_o on ten cases (four of them drawn at "
                          "random), and the observer they make estimates a constant disturbance exactly.", ex)


# --------------------------------------------------------------------------------------------
# 4.5  SMCDE's step as a controller class
# --------------------------------------------------------------------------------------------
#: (k [N m], boundary, delta [s], taylor_order, torque limit [N m]) of the cases; a run of the
#: Fig. 5 experiment each
_STEP_CASES = ((0.45, 0.05, 1e-3, 1, None), (0.45, None, 1e-3, 0, None), (0.3, 0.1, 2e-3, 2, None),
               (0.45, 0.05, 5e-4, 3, None), (0.45, 0.05, 1e-3, 1, 0.4))
#: per sample, relative: the estimator's own recursion (u feeds the next average) amplifies
#: rounding, by ~1e-9 over a few hundred samples at order 3; a wrong formula is off by % at once
_STEP_RTOL = 1e-6
_STEP_T = 0.4                      # [s] of each run: the initial move and the disturbance


def _reference_run(k, boundary, delta, order, limit):
    """The library's SMCDE on the Fig. 5 experiment for _STEP_T s (a SimulationResult), and what
    it was built from."""
    from .scenarios import get_scenario
    from .simulator import simulate
    sc = get_scenario("fig5", k=k, boundary=boundary, delta=delta, taylor_order=order, t_final=_STEP_T)
    plant, _, x0, dist = sc.build()
    cm = control_model(load_parameters("table1_calibrated"))
    ref = SMCDE(cm, k=k, boundary=boundary, delta=delta, taylor_order=order)
    return cm, plant, x0, dist, simulate(plant, ref, sc.t_final, x0, dist, substeps=1, torque_limit=limit)


@_checker("4.5")
def check_smcde_step(cls) -> Feedback:
    """Exercise 4.5: a class ``cls(model, k, boundary, delta, taylor_order)`` whose ``step(x)``
    is SMCDE's: the surface (4), u_eq (6), the average (13), the extrapolation (14), the
    boundary layer and (15); with ``reset()``, ``applied(u)``, ``describe()``, ``delta``,
    ``surface`` and the recorded ``s``, ``d_est``, ``d_avg`` that :func:`fl.simulate` reads.

    The student's controller runs twice in ``fl.simulate`` (the second run is judged: reset()
    must forget the first) on the Fig. 5 experiment (0.4 s: the
    initial move and the disturbance) for five settings (signum and layer, orders 0 to 3,
    three periods, a torque limit), beside the library's :class:`SMCDE`; at each sample the
    recorded s, d_average, d_estimated and torque are compared to 1e-6 relative (closed loop,
    where rounding does not accumulate), and the first sample and quantity where the two part
    are named.
    """
    ex = "4.5"
    problem = _not_an_answer(ex, cls, kind="class", name="MySMCDE")
    if problem:
        return problem
    for k, boundary, delta, order, limit in _STEP_CASES:
        setting = (f"k = {k} N m, boundary = {boundary}, delta = {delta * 1e3:g} ms, taylor_order = "
                   f"{order}" + ("" if limit is None else f", torque limit {limit} N m"))
        cm, plant, x0, dist, ref = _reference_run(k, boundary, delta, order, limit)
        ctl, err = _call(cls, (cm, k, boundary, delta, order))
        if err:
            return Feedback(False, f"creating your controller with {setting} raised {err}.", ex)
        missing = [m for m in ("reset", "step", "applied", "describe") if not callable(getattr(ctl, m, None))]
        missing += [m for m in ("delta", "surface") if not hasattr(ctl, m)]
        if missing:
            return Feedback(False, f"your controller lacks {', '.join(missing)}, which fl.simulate "
                                   "uses (see fl.controllers.DigitalController).", ex)
        probe, err = _call(_first_step, (ctl, tuple(float(v) for v in ref.x_k[0, :4])))
        if err:
            return Feedback(False, f"with {setting}, reset() or step raised {err} at the first sample.", ex)
        if probe is None:
            return _not_implemented(ex, "your step")
        problem = _type_problem(probe, "the torque in N m")
        if problem:
            return Feedback(False, f"with {setting}, at the first sample step: {problem}.", ex)
        run, err = _call(_run_twice, (plant, ctl, x0, dist, limit))
        if err:
            return Feedback(False, f"with {setting}, fl.simulate with your controller stopped: {err}.", ex)
        for m in range(len(ref.t_k)):
            t = f"sample m = {m} (t = {m * delta:.4g} s)"
            for name, mine, lib in (("s", run.s_k, ref.s_k), ("d_avg", run.d_avg_k, ref.d_avg_k),
                                    ("d_est", run.d_est_k, ref.d_est_k), ("u", run.u_k, ref.u_k)):
                a, b = float(mine[m]), float(lib[m])
                if math.isnan(a) and math.isnan(b):
                    continue
                if math.isnan(a) != math.isnan(b) or not _close(a, b, _STEP_RTOL, 1e-10):
                    return Feedback(False, f"with {setting}, your controller and the library's part at "
                                           f"{t}: {name} = {_fmt(a, _STEP_RTOL)}, expected "
                                           f"{_fmt(b, _STEP_RTOL)} (everything before agrees).{_STEP_HINTS[name]}",
                                    ex)
    return Feedback(True, f"your controller runs in fl.simulate like the library's SMCDE, sample by "
                          f"sample, on {len(_STEP_CASES)} settings (signum and boundary layer, orders 0 "
                          "to 3, three periods, a torque limit).", ex)


def _first_step(ctl, x):
    ctl.reset()
    return ctl.step(x)


def _run_twice(plant, ctl, x0, dist, limit):
    """Two runs of fl.simulate with one controller object: the second is judged (reset() must
    forget the first)."""
    from .simulator import simulate
    simulate(plant, ctl, _STEP_T, x0, dist, substeps=1, torque_limit=limit)
    return simulate(plant, ctl, _STEP_T, x0, dist, substeps=1, torque_limit=limit)


_STEP_HINTS = {
    "s": " s = c . x with the four gradients of the surface (4), on the state step receives.",
    "d_avg": (" (13): (s - s_prev) / (g delta) - u_prev + (u_eq + u_eq_prev) / 2, with the "
              "previous sample's s, u_eq and the torque u_prev applied over the last period "
              "(stored before you overwrite them; under a torque limit applied(u) gives it); "
              "NaN at the first sample, where there is no average yet."),
    "d_est": (" (14): the weights of fl.extrapolation_weights on the averages, newest first; d_est "
              "is 0 at the first sample, and while fewer than order + 1 averages exist use the "
              "order the history allows."),
    "u": (" (15): u = u_eq - k switch(s) - d_est, u_eq = K . x with K = "
          "surface.equivalent_control_gains(model) (6), switch = sat(s / boundary) for a layer "
          "and sgn(s) for boundary None (fl.controllers.switching)."),
}


# --------------------------------------------------------------------------------------------
# 7.3  the one-mode observer, written by the student, in the loop
# --------------------------------------------------------------------------------------------
#: (flexible modes of the plant, SensorSpec fields, delta [s], disturbance_intensity
#: [N^2 m^2 / s], torque limit [N m]) of the cases, a run of SMCDE from 0.1 rad under
#: 0.5 sin(2 pi 4.15 t) N m each. The angle is not quantised (its noise stands for the
#: encoder's): with a rounding encoder a last-bit difference between two right observers moves
#: the angle across a count, and the two loops would part for no fault of the student's.
_OBS_CASES = (
    (3, dict(encoder_counts=0, angle_noise=5e-5, strain_noise=1e-7), 1e-3, 0.1, None),
    (1, dict(encoder_counts=0, angle_noise=2e-4, filter_cutoff_hz=None, strain_noise=5e-7, seed=3),
     2e-3, 10.0, None),
    (3, dict(encoder_counts=0, angle_noise=1e-5, filter_cutoff_hz=200.0, strain_noise=2e-8, seed=7),
     5e-4, 0.01, 0.4),
)
#: per sample and per entry of the gain, relative: a right observer written another way (the
#: gain from control.dlqe or from scipy's Riccati solver, another order of the products)
#: agrees to ~1e-12; a wrong formula is off by per cent at once
_OBS_RTOL = 1e-6
_OBS_T = 0.3                       # [s] of each run
_OBS_STATES = ("q0", "q0'", "q1", "q1'")


class _Recorder:
    """A ``measure`` for fl.simulate that passes the observer's four states on and keeps a copy
    of each (and, for the library's chain, the sensor readings it took)."""

    def __init__(self, obs, capture_reads: bool = False):
        self.obs, self.states, self.u_in, self.reads, self.problems = obs, [], [], [], []
        if capture_reads:
            read = obs.read

            def recording_read(x):
                out = read(x)
                self.reads.append(out)
                return out
            obs.read = recording_read

    def reset(self):
        self.states, self.u_in, self.reads, self.problems = [], [], [], []
        if callable(getattr(self.obs, "reset", None)):
            self.obs.reset()

    def __call__(self, k, x, u_applied=0.0):
        out = self.obs(k, x, u_applied)
        problem = _states_problem(out)
        self.problems.append(problem)
        self.states.append(np.array(out, dtype=float).ravel() if problem is None else None)
        self.u_in.append(float(u_applied))
        return out


def _states_problem(value) -> str | None:
    """Why ``value`` is not the four states (None if it is)."""
    want = "the four estimated states (q0, q0', q1, q1') as a numpy array or a tuple of 4 floats"
    if isinstance(value, (str, bytes, dict, set)) or value is None:
        return f"it returns {_a(type(value).__name__)}; return {want}"
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return f"it returns {_a(type(value).__name__)} that is not a list of numbers; return {want}"
    if np.iscomplexobj(arr):
        return f"it returns complex numbers; return {want} (real)"
    if arr.dtype.kind not in "fiu":
        return f"it returns values of dtype {arr.dtype}; return {want}"
    if arr.size != 4 or arr.ndim > 2:
        return f"it returns shape {arr.shape}; return {want}"
    if not np.all(np.isfinite(arr)):
        return "it returns entries that are not finite (NaN or inf)"
    return None


def _observer_case(modes, spec_fields, delta, qd):
    """The plant, control model, sensors, the library's one-mode observer and x0 of a case."""
    from .sensors import SensorChain, SensorSpec
    params = load_parameters("table1_calibrated")
    cm, plant = control_model(params), arm_model(params, modes)
    spec = SensorSpec(**spec_fields)
    ref = SensorChain(plant, cm, spec, delta, velocity="observer", disturbance_intensity=qd)
    x0 = np.zeros(plant.n_states)
    x0[0] = 0.1
    return plant, cm, spec, ref, x0


def _observer_run(plant, cm, obs, x0, delta, limit, twice: bool, capture: bool = False):
    """SMCDE (Fig. 5 gains, layer 0.05) with ``obs`` as its sensors in fl.simulate, run twice
    when ``twice`` (the second is judged: reset() must forget the first). Returns the recorder
    and the result, or the recorder and the text of the divergence (what was recorded up to it
    is compared)."""
    from .disturbances import sine_disturbance
    from .simulator import SimulationError, simulate
    rec = _Recorder(obs, capture)
    for _ in range(2 if twice else 1):
        ctl = SMCDE(cm, boundary=0.05, delta=delta)
        try:
            result = simulate(plant, ctl, _OBS_T, x0, sine_disturbance(0.5, 4.15), substeps=1,
                              measure=rec, torque_limit=limit)
        except SimulationError as exc:
            return rec, str(exc)
    return rec, result


def _dominant(plant, cm, obs, delta):
    from .loop import dominant_eigenvalue
    return dominant_eigenvalue(plant, SMCDE(cm, boundary=0.05, delta=delta), obs)


def _gain_close(M, ref) -> bool:
    """Entrywise, relative to each entry and to the size of its column (the two columns of the
    gain differ by five orders of magnitude)."""
    scale = np.abs(ref).max(axis=0, keepdims=True)
    return bool(np.all(np.abs(M - ref) <= _OBS_RTOL * np.abs(ref) + 1e-12 * scale))


def _slowest(F) -> float:
    return float(np.abs(np.linalg.eigvals(F)).max())


def _noise_model(chain, qd):
    """(Q, R) of the library's one-mode observer (SensorChain._design_observer), as the
    exercise's cell writes them."""
    Phi, Gam, C, _ = chain.obs
    r_angle = max(chain.resolution**2 / 12 + chain.spec.angle_noise**2, 1e-14)
    r_q1 = max((chain.spec.strain_noise / chain.strain_per_q1) ** 2, 1e-14)
    R = np.diag([r_angle + chain.slope1**2 * r_q1, r_q1])
    return qd * chain.delta * np.outer(Gam, Gam) + 1e-14 * np.eye(4), R


def _gain_feedback(M, ref_chain, setting, A, qd) -> str | None:
    """None when M is the library's Kalman gain; else what is wrong with it, with the usual
    mistakes named."""
    Phi, Gam, C, Mref = ref_chain.obs
    if _gain_close(M, Mref):
        return None
    from .sensors import _kalman_gain
    Q, R = _noise_model(ref_chain, qd)
    if _gain_close(M, _kalman_gain(Phi, C, Q - 1e-14 * np.eye(4), R)):
        return (f"with {setting}, your self.L is the Kalman gain of W without its small 1e-14 I (as "
                "control.dlqe(F, G, H, q_d delta, V) builds it): the disturbance alone leaves the "
                "Riccati equation nearly singular, and the small term moves the gain by per cent. Use "
                "the cell's self.W whole, with G = np.eye(4).")
    delta = ref_chain.delta
    rho = _slowest((np.eye(4) - M @ C) @ Phi)
    rho_ref = _slowest((np.eye(4) - Mref @ C) @ Phi)
    flexible = [abs(z) for z in np.linalg.eigvals(Phi) if abs(z) < 1 - 1e-9]
    rho_plant = max(flexible) if flexible else 1.0
    tau = lambda r: "never (|z| >= 1)" if r >= 1 else f"{-delta / math.log(r):.3g} s" if r > 0 else "at once"
    head = (f"with {setting}, your gain self.L gives the error dynamics (I - L H) F a slowest pole "
            f"|z| = {rho:.6g}; the steady-state Kalman gain's is {rho_ref:.6g}.")
    if _gain_close(M, Phi @ Mref):
        return (f"with {setting}, your self.L is F times the Kalman gain: the gain F L of the predictor "
                "form x(m+1) = F x(m) + G u + F L (y(m) - H x(m)), which control.dlqe returns first. The "
                "update here corrects the prediction with the current measurement: L = Sigma H^T "
                "(H Sigma H^T + V)^-1 with dlqe's Sigma (its second result), or inv(F) times its gain.")
    if _gain_close(M, -Mref):
        return (f"with {setting}, your self.L is minus the Kalman gain: the correction adds L times the "
                "innovation y - H x_pred, with L = Sigma H^T (H Sigma H^T + V)^-1, no minus sign.")
    if rho >= 1 and np.all(np.linalg.eigvals(A - M @ C).real < 0):
        return (head + " Your gain makes the continuous error dynamics A - L H stable but the sampled "
                "ones unstable: a continuous design (control.lqe, or control.place on A). The observer "
                "runs once per sample: design it on F, G of the zero-order hold (control.dlqe, "
                "scipy.linalg.solve_discrete_are).")
    if rho >= 1:
        return (head + " The observer is unstable: its error grows from sample to sample. The gain "
                "must be the steady-state Kalman gain of the sampled model, L = Sigma H^T (H Sigma H^T + V)^-1, "
                "Sigma from the discrete Riccati equation with F, H, W and V.")
    if rho >= rho_plant:
        return (head + f" The estimate's error decays in {tau(rho)}, slower than the plant's own mode 1 "
                f"(|z| = {rho_plant:.6g}, {tau(rho_plant)}): an observer slower than the plant lags "
                "behind the arm and the controller acts on late states. Poles near 1 are not 'about "
                "right' for a sampled observer: what counts is -delta / ln|z|, the time constant.")
    if math.log(rho) > 0.5 * math.log(rho_ref):
        return (head + f" The estimate's error decays in {tau(rho)}, {math.log(rho_ref) / math.log(rho):.2g} "
                f"times slower than with the Kalman gain ({tau(rho_ref)}): your noise model trusts the "
                "model too much. Check W (the disturbance intensity times delta times G G^T, "
                "plus the small 1e-14 I) and V, as the exercise's cell gives them.")
    return (head + " Your observer is stable and faster than the plant, but it is not the Kalman "
            "gain of the exercise's W and V (a placed gain, or another noise model, is a valid "
            "observer but another loop): compute L = Sigma H^T (H Sigma H^T + V)^-1 with Sigma the "
            "solution of the discrete Riccati equation (control.dlqe(F, np.eye(4), H, W, V) returns it second).")


def _observer_hint(mine, ref_chain, rec_ref, m) -> str:
    """At the first sample m where the states part (m >= 1), which usual slip of the update the
    student's states match, computed from the library's previous estimate and the same
    reading."""
    Phi, Gam, C, M = ref_chain.obs
    if m == 0:
        return (" At the first sample there is no prediction yet: start at [q0, 0, q1, 0] with q0, q1 "
                "from the measurements. The checker runs your observer twice and judges the second "
                "run: reset() must forget the first (fl.SensorChain's reset sets xhat to None).")
    xprev = rec_ref.states[m - 1]
    angle, strain = rec_ref.reads[m]
    q1 = strain / ref_chain.strain_per_q1
    y = np.array([angle - ref_chain.slope1 * q1, q1])
    u = rec_ref.u_in[m]
    pred = Phi @ xprev + Gam * u
    candidates = (
        (pred - M @ (y - C @ pred), " Your update subtracts the correction: the innovation y - H x_pred "
                                    "enters with a plus sign, x = x_pred + L (y - H x_pred)."),
        (Phi @ xprev + M @ (y - C @ (Phi @ xprev)), " Your prediction leaves out the torque: x_pred = "
                                                    "F x + G u_applied, with the torque applied over "
                                                    "the last period (the argument u_applied)."),
        (pred + M @ (y - C @ xprev), " Your innovation compares y with the old estimate: it is y - H x_pred, "
                                     "the measurement against the prediction."),
        (xprev + M @ (y - C @ xprev), " Your update has no prediction step: first x_pred = F x + G "
                                      "u_applied, then the correction."),
    )
    for cand, hint in candidates:
        if np.all(np.abs(mine - cand) <= _OBS_RTOL * np.abs(cand) + 1e-12 * np.abs(cand).max()):
            return hint
    return (" Predict x_pred = F x + G u_applied from your last estimate, then correct "
            "x = x_pred + L (y - H x_pred) with y = [q0, q1] read at this sample.")


@_checker("7.3")
def check_one_mode_observer(cls) -> Feedback:
    """Exercise 7.3: a class ``cls(plant, control, spec, delta, disturbance_intensity)``, a
    ``measure`` for :func:`fl.simulate` (``__call__(k, x, u_applied)`` -> the four estimated
    states, ``reset()``, the class attribute ``memory`` that :func:`fl.loop_matrix` reads): the
    one-mode observer, a steady-state Kalman filter on the control model (3) over one period
    (zero-order hold) with the measurements y = [q0, q1] rebuilt from the encoder and the strain,
    its gain ``self.L`` (4 x 2, current-estimate form; F, G the zero-order hold, H the
    measurement matrix, W and V the noise covariances, as the exercise names them).

    The gain is compared entrywise with the library's :class:`~flexarm_lib.sensors.SensorChain`
    observer's (to 1e-6 relative) on three cases (one- and three-mode plants, three periods,
    disturbance intensities 0.01 to 10, with and without a filter, a torque limit); then SMCDE
    runs twice in ``fl.simulate`` with the student's observer as its sensors (the second run is
    judged) beside the same loop with the library's, and the four states and the torque are
    compared sample by sample to 1e-6 relative, naming the first sample and quantity where the
    two part; last, the largest eigenvalue of the linear loop (:func:`fl.dominant_eigenvalue`)
    with the student's observer must be the library loop's.
    """
    ex = "7.3"
    problem = _not_an_answer(ex, cls, kind="class", name="MyObserver")
    if problem:
        return problem
    first_rho = None
    for i, (modes, fields, delta, qd, limit) in enumerate(_OBS_CASES):
        plant, cm, spec, ref, x0 = _observer_case(modes, fields, delta, qd)
        setting = (f"the {modes}-mode plant, delta = {delta * 1e3:g} ms, disturbance_intensity = {qd:g}, "
                   f"filter {'none' if spec.filter_cutoff_hz is None else f'{spec.filter_cutoff_hz:g} Hz'}"
                   + ("" if limit is None else f", torque limit {limit} N m"))
        obs, err = _call(cls, (plant, cm, spec, delta, qd))
        if err:
            return Feedback(False, f"creating your observer with {setting} raised {err}.", ex)
        if not callable(obs) or not callable(getattr(obs, "reset", None)):
            return Feedback(False, "your class's objects must be callable as obs(k, x, u_applied) and "
                                   "have reset(): fl.simulate calls them as its measure (subclass "
                                   "fl.SensorChain as the exercise's cell does).", ex)
        probe, err = _call(lambda o, x: (o.reset(), o(0, x, 0.0))[1], (obs, x0))
        if err:
            return Feedback(False, f"with {setting}, reset() or your observer raised {err} at the first "
                                   "sample.", ex)
        gain = getattr(obs, "L", None)
        if probe is None and gain is None:
            return _not_implemented(ex, "your observer")
        if gain is None:
            return Feedback(False, "store your gain in self.L in __init__ (the checker judges it "
                                   "before the run): a numpy array of shape (4, 2).", ex)
        if isinstance(gain, np.ndarray) and gain.shape == (2, 4):
            return Feedback(False, "your self.L has shape (2, 4): that is the gain transposed. It maps the "
                                   "two innovations y - H x_pred to the four states: shape (4, 2), "
                                   "L = Sigma H^T (H Sigma H^T + V)^-1.", ex)
        M, problem = _array_problem(gain, "self.L", (4, 2))
        if problem:
            return Feedback(False, f"with {setting}, {problem}.", ex)
        fb = _gain_feedback(M, ref, setting, cm.A, qd)
        if fb:
            return Feedback(False, fb, ex)
        if probe is None:
            return _not_implemented(ex, "your observer")
        problem = _states_problem(probe)
        if problem:
            return Feedback(False, f"with {setting}, at the first sample your observer: {problem}.", ex)
        rec_ref, ref_run = _observer_run(plant, cm, ref, x0, delta, limit, twice=False, capture=True)
        out, err = _call(_observer_run, (plant, cm, obs, x0, delta, limit, True))
        if err:
            return Feedback(False, f"with {setting}, fl.simulate with your observer stopped: {err}.", ex)
        rec, run = out
        scales = np.abs(np.array(rec_ref.states)).max(axis=0)
        for m, lib in enumerate(rec_ref.states):
            t = f"sample m = {m} (t = {m * delta:.4g} s)"
            if m >= len(rec.states):
                return Feedback(False, f"with {setting}, the loop with your observer diverged before "
                                       f"{t} ({run}), and everything before agrees with the library's "
                                       "loop.", ex)
            mine = rec.states[m]
            if mine is None:
                return Feedback(False, f"with {setting}, at {t} your observer: {rec.problems[m]}.", ex)
            for j, name in enumerate(_OBS_STATES):
                if not _close(float(mine[j]), float(lib[j]), _OBS_RTOL, 1e-9 * scales[j]):
                    return Feedback(False, f"with {setting}, your observer and the library's part at {t}: "
                                           f"{name} = {_fmt(float(mine[j]), _OBS_RTOL)}, expected "
                                           f"{_fmt(float(lib[j]), _OBS_RTOL)} (everything before agrees)."
                                           + _observer_hint(mine, ref, rec_ref, m), ex)
            if m + 1 < len(rec.u_in) and not _close(rec.u_in[m + 1], rec_ref.u_in[m + 1], _OBS_RTOL, 1e-12):
                return Feedback(False, f"with {setting}, at {t} the states agree but the torque does not "
                                       f"(u = {_fmt(rec.u_in[m + 1], _OBS_RTOL)}, expected "
                                       f"{_fmt(rec_ref.u_in[m + 1], _OBS_RTOL)}): does your observer "
                                       "change the controller, or return an array it changes later?", ex)
        if i == 0:
            dom, err = _call(_dominant, (plant, cm, obs, delta))
            if err:
                return Feedback(False, f"the linear loop: fl.dominant_eigenvalue with your observer failed: "
                                       f"{err}. Keep the observer's state in the attributes its class lists in memory "
                                       "(fl.SensorChain's: filtered, xhat, prev).", ex)
            lib_dom = _dominant(plant, cm, _observer_case(modes, fields, delta, qd)[3], delta)
            if not _close(dom["rho"], lib_dom["rho"], 1e-6, 1e-9):
                return Feedback(False, f"your observer runs like the library's, but the linear loop built "
                                       f"from it by fl.loop_matrix has |z|max = {dom['rho']:.8f}, the "
                                       f"library's {lib_dom['rho']:.8f}: the loop cannot see all of your "
                                       "observer's state. Keep it in the attributes listed in memory "
                                       "(xhat for the estimate).", ex)
            first_rho = lib_dom
    return Feedback(True, f"your observer's gain is the steady-state Kalman gain, and SMCDE runs with it in "
                          f"fl.simulate like the library's loop, sample by sample, on {len(_OBS_CASES)} cases "
                          f"(one- and three-mode plants, three periods, a torque limit); its linear loop "
                          f"has the library's |z|max = {first_rho['rho']:.5f} at {first_rho['hz']:.2f} Hz.",
                    ex)
