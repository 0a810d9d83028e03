"""The exercise checkers: each accepts a right answer written independently here, and rejects
each usual wrong answer with a message that names the mistake."""
import math
from math import comb, factorial

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib import exercises as ex


# ------------------------------------------------------------------ the Feedback object
def test_feedback_shows_status_in_text_and_html():
    ok = ex.Feedback(True, "fine", "1.2")
    bad = ex.Feedback(False, "for r = 0 ...", "1.2")
    todo = ex.Feedback(False, "Not yet implemented: the function returned None.", "1.2")
    assert str(ok).startswith("Exercise 1.2: Correct.")
    assert "Not yet right" in str(bad) and "Not yet right" in bad._repr_html_()
    assert todo.status == "Not yet implemented" and "&#8230;" in todo._repr_html_()
    assert "<" not in ex.Feedback(False, "a < b", "x")._repr_html_().split("</b>")[1].split("</div>")[0]


@pytest.mark.parametrize("checker", [ex.check_characteristic_function, ex.check_state_space,
                                     ex.check_disturbance_average, ex.check_extrapolation,
                                     ex.check_error_law, ex.check_surface_design])
def test_a_stub_is_not_yet_implemented(checker):
    for stub in (None, lambda *args: None):
        fb = checker(stub)
        assert not fb.passed and fb.status == "Not yet implemented"


def test_sliding_poles_stub():
    assert ex.check_sliding_poles(None).status == "Not yet implemented"


@pytest.mark.parametrize("checker", [ex.check_characteristic_function, ex.check_disturbance_average,
                                     ex.check_extrapolation, ex.check_error_law])
def test_a_function_that_raises_is_reported_not_propagated(checker):
    def broken(*args):
        raise ZeroDivisionError("oops")
    fb = checker(broken)
    assert not fb.passed and "ZeroDivisionError" in fb.message


# ------------------------------------------------------------------ 1.2 characteristic function
def char_right(lam, r):
    """cos sinh - sin cosh - r lam^3 (1 + cos cosh), from the determinant (notebook 01)."""
    return (math.cos(lam) * math.sinh(lam) - math.sin(lam) * math.cosh(lam)
            - r * lam**3 * (1 + math.cos(lam) * math.cosh(lam)))


def test_characteristic_accepts_any_nonzero_multiple():
    assert ex.check_characteristic_function(char_right).passed
    assert ex.check_characteristic_function(lambda lam, r: -7.5 * char_right(lam, r)).passed
    # a different but equivalent form: divided by cosh (no overflow), as the library does
    assert ex.check_characteristic_function(
        lambda lam, r: char_right(lam, r) / math.cosh(lam)).passed


def test_characteristic_rejects_wrong_sign_of_hub_term():
    wrong = lambda lam, r: char_right(lam, 0) + r * lam**3 * (1 + math.cos(lam) * math.cosh(lam))
    fb = ex.check_characteristic_function(wrong)
    assert not fb.passed and "hub term" in fb.message and "sign" in fb.message


@pytest.mark.parametrize("wrong", [
    lambda lam, r: char_right(lam, 0) - r * lam**3 * math.cos(lam) * math.cosh(lam),   # no "1 +"
    lambda lam, r: char_right(lam, 0) - r * lam**2 * (1 + math.cos(lam) * math.cosh(lam)),  # lam^2
    lambda lam, r: char_right(lam, 0),                                                  # no hub term
])
def test_characteristic_rejects_missing_term(wrong):
    fb = ex.check_characteristic_function(wrong)
    assert not fb.passed and "r = 0 roots are right" in fb.message


def test_characteristic_rejects_wrong_beam_part():
    wrong = lambda lam, r: (math.cos(lam) * math.sinh(lam) + math.sin(lam) * math.cosh(lam)
                            - r * lam**3 * (1 + math.cos(lam) * math.cosh(lam)))
    fb = ex.check_characteristic_function(wrong)
    assert not fb.passed and "tan(lambda) = tanh(lambda)" in fb.message


# ------------------------------------------------------------------ 2.3 state space
def state_space_right(params, n):
    m = fl.hub_beam_modes(params, n)
    size = 2 * n + 2
    A = np.zeros((size, size)); A[0, 1] = 1.0
    B = np.zeros((size, 1)); B[1, 0] = 1.0
    C = np.zeros((2, size)); C[0, 0] = params.length; C[1, 0] = 1.0
    for i in range(n):
        j = 2 + 2 * i
        A[j, j + 1] = 1.0
        A[j + 1, j] = -m.omega[i] ** 2
        A[j + 1, j + 1] = -2 * params.zeta1 * m.omega[i]
        B[j + 1, 0] = m.slope_at_hub[i]
        C[0, j], C[1, j] = m.tip_deflection[i], m.slope_at_hub[i]
    return A, B / params.total_inertia, C


def test_state_space_right_and_erratum():
    assert ex.check_state_space(state_space_right).passed

    def printed_C(params, n):       # the printed hub-angle row: phi(l) instead of phi'(0)
        A, B, C = state_space_right(params, n)
        C[1, 2::2] = fl.hub_beam_modes(params, n).tip_deflection
        return A, B, C
    fb = ex.check_state_space(printed_C)
    assert not fb.passed and "erratum" in fb.message

    def no_inertia(params, n):
        A, B, C = state_space_right(params, n)
        return A, B * params.total_inertia, C
    fb = ex.check_state_space(no_inertia)
    assert not fb.passed and "1/I_t" in fb.message


# ------------------------------------------------------------------ 3.2 sliding poles
@pytest.fixture(scope="module")
def cm():
    return fl.control_model(fl.load_parameters("table1_calibrated"))


def closed_form_poles(cm):
    """Equal c_i: the numerator factors as c b1 (1 + s)[(1 + phi') s^2 + 2 zeta w s + w^2]."""
    w, z, phi = cm.omega[0], cm.zeta[0], cm.slope_at_hub[0]
    return np.r_[-1.0, np.roots([1 + phi, 2 * z * w, w * w])]


def test_sliding_poles_right_in_any_order(cm):
    p = closed_form_poles(cm)
    assert ex.check_sliding_poles(p).passed
    assert ex.check_sliding_poles(list(p[::-1])).passed
    assert ex.check_sliding_poles(p * (1 + 5e-4)).passed          # within 1e-3


def test_sliding_poles_wrong(cm):
    p = closed_form_poles(cm)
    assert "three" in ex.check_sliding_poles(p[:2]).message
    assert "conjugation" in ex.check_sliding_poles([p[0], p[1], p[1]]).message
    assert "sign" in ex.check_sliding_poles(-p).message
    w, z = cm.omega[0], cm.zeta[0]
    fb = ex.check_sliding_poles(np.r_[-1.0, np.roots([1, 2 * z * w, w * w])])
    assert not fb.passed and "open-loop" in fb.message
    assert not ex.check_sliding_poles(p * 1.01).passed


# ------------------------------------------------------------------ 4.2 disturbance average
def average_right(s, s_prev, u_prev, u_eq, u_eq_prev, g, delta):
    return (s - s_prev) / (g * delta) - u_prev + 0.5 * (u_eq + u_eq_prev)


def test_average_right():
    assert ex.check_disturbance_average(average_right).passed


def test_average_matches_a_simulated_run(cm):
    """The checker's reference is the controller itself: so is a real run's d_avg."""
    r = fl.run_scenario("fig5", t_final=0.05)
    ctl = fl.SMCDE(cm, boundary=0.05)
    ctl.reset()
    x = r.x_k[:, :4]
    assert len(r.d_avg_k) == 50
    for k in range(len(r.d_avg_k)):
        s_prev, u_prev, ueq_prev = ctl.s, ctl.u, ctl.u_eq
        ctl.step(x[k])
        if k > 0:
            mine = average_right(ctl.s, s_prev, u_prev, ctl.u_eq, ueq_prev, ctl.g, ctl.delta)
            assert mine == pytest.approx(r.d_avg_k[k], rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("wrong, phrase", [
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + uep, "lagging one sample"),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) + up + 0.5 * (ue + uep), "sign of u(T - delta)"),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / g - up + 0.5 * (ue + uep), "1/delta is missing"),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / d - up + 0.5 * (ue + uep), "1/g"),
    (lambda s, sp, up, ue, uep, g, d: (sp - s) / (g * d) - up + 0.5 * (ue + uep), "wrong sign"),
])
def test_average_names_the_usual_mistakes(wrong, phrase):
    fb = ex.check_disturbance_average(wrong)
    assert not fb.passed and phrase in fb.message and "expected" in fb.message


# ------------------------------------------------------------------ 4.3 extrapolation
def extrapolation_newton(history, order):
    """Newton's backward formula: sum_{i <= n} nabla^i d(T), written from scratch."""
    total = 0.0
    for i in range(order + 1):
        total += sum((-1) ** j * comb(i, j) * history[j] for j in range(i + 1))
    return total


def extrapolation_literal(history, order):
    """(14) with d^(i) = nabla^i / delta^i taken literally."""
    return sum(sum((-1) ** j * comb(i, j) * history[j] for j in range(i + 1)) / factorial(i)
               for i in range(order + 1))


def test_extrapolation_right():
    assert ex.check_extrapolation(extrapolation_newton).passed


def test_extrapolation_order0_for_every_order_fails_from_order1():
    fb = ex.check_extrapolation(lambda h, n: h[0])
    assert not fb.passed
    assert fb.message.startswith("Right for order 0;") and "for order 1" in fb.message
    assert "lag" in fb.message


def test_extrapolation_literal_backward_passes_0_1_fails_2_and_says_why():
    fb = ex.check_extrapolation(extrapolation_literal)
    assert not fb.passed
    assert fb.message.startswith("Right for orders 0, 1;") and "for order 2" in fb.message
    assert "T - delta" in fb.message and "Newton" in fb.message


def test_extrapolation_oldest_first_is_named():
    fb = ex.check_extrapolation(lambda h, n: extrapolation_newton(h[::-1], n) if n else h[-1])
    assert not fb.passed


# ------------------------------------------------------------------ 5.2 error law
def law_right(A, w, delta, n):
    x = w * delta
    sinc = math.sin(x / 2) / (x / 2)
    return math.sqrt(0.5 * A**2 * (1 - sinc**2) + 0.5 * A**2 * sinc**2 * (2 * math.sin(x / 2)) ** (2 * n + 2))


def test_error_law_right_and_wrong():
    assert ex.check_error_law(law_right).passed
    hold_only = lambda A, w, d, n: A * math.sqrt(0.5 * (1 - (math.sin(w * d / 2) / (w * d / 2)) ** 2))
    assert "hold part alone" in ex.check_error_law(hold_only).message
    small = lambda A, w, d, n: A * w * d / math.sqrt(24)
    assert "small-angle" in ex.check_error_law(small).message
    numpy_sinc = lambda A, w, d, n: math.sqrt(0.5 * A**2 * (1 - np.sinc(w * d / 2) ** 2) + 0.5 * A**2
                                             * np.sinc(w * d / 2) ** 2 * (2 * math.sin(w * d / 2)) ** (2 * n + 2))
    assert not ex.check_error_law(numpy_sinc).passed


# ------------------------------------------------------------------ 6.1 surface design
def design_by_least_squares(model, poles, c2):
    """An independent route: the sliding poles are the zeros of c (sI - A)^-1 B; solve for c1, c3,
    c4 by Newton iteration on the sliding dynamics' characteristic polynomial."""
    target = np.real(np.poly(poles))
    def residual(v):
        c = [v[0], c2, v[1], v[2]]
        ev = np.linalg.eigvals(fl.SlidingSurface(c).sliding_dynamics(model))
        return np.real(np.poly(ev))[1:] - target[1:]
    v = np.array([1.0, 1.0, 1.0])
    for _ in range(50):
        r = residual(v)
        J = np.column_stack([(residual(v + h) - r) / 1e-7 for h in np.eye(3) * 1e-7])
        v = v - np.linalg.solve(J, r)
    return [v[0], c2, v[1], v[2]]


def test_surface_design_right():
    assert ex.check_surface_design(lambda m, p, c2: fl.design_surface(m, p, c2).c).passed


def test_surface_design_wrong():
    fb = ex.check_surface_design(lambda m, p, c2: fl.design_surface(m, p, 1.0).c)
    assert not fb.passed and "c2" in fb.message
    fb = ex.check_surface_design(lambda m, p, c2: [c2] * 4)
    assert not fb.passed and "sliding poles" in fb.message


def test_surface_design_checker_agrees_with_a_second_method(cm):
    poles = [-1.0, -5.0, -20.0]
    c = design_by_least_squares(cm, poles, 1.0)
    assert np.allclose(c, fl.design_surface(cm, poles, 1.0).c, rtol=1e-5)
