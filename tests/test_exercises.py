"""The exercise checkers: each accepts a right answer written independently here, and rejects
each usual wrong answer with a message that names the mistake."""
import math
import re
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


@pytest.mark.parametrize("wrong, phrase", [
    (lambda lam, r: char_right(lam, 0) - r * lam**3 * math.cos(lam) * math.cosh(lam), "'1 +'"),
    (lambda lam, r: char_right(lam, 0) - r * lam**2 * (1 + math.cos(lam) * math.cosh(lam)), "lambda^2"),
    (lambda lam, r: char_right(lam, 0), "does not depend on r"),
])
def test_characteristic_rejects_missing_term(wrong, phrase):
    fb = ex.check_characteristic_function(wrong)
    assert not fb.passed and phrase in fb.message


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


# ================================================================== soundness (issues 20, 24)
# Every wrong answer the two reviews listed, and more: none passes, none crashes, each is told
# what is wrong; the right answers written differently still pass.

def test_characteristic_accepts_the_numerical_determinant():
    """The 2 x 2 determinant of notebook 01's step 3, evaluated numerically: right, although
    cancellation at r = 1e4 moves its roots by ~1e-5."""
    def det_form(lam, r):
        s, c, S, C = math.sin(lam), math.cos(lam), math.sinh(lam), math.cosh(lam)
        m = 0.5 * r * lam**3
        return np.linalg.det(np.array([[-s - m * (c + C), S - m * (c + C)],
                                       [-c + m * (s - S), C + m * (s - S)]]))
    assert ex.check_characteristic_function(det_form).passed


def test_characteristic_names_the_students_line_when_it_raises_in_the_root_search():
    def raises_near_a_root(lam, r):
        if 1.87 < lam < 1.88:
            raise ValueError("boom")
        return char_right(lam, r)
    fb = ex.check_characteristic_function(raises_near_a_root)
    assert not fb.passed and "ValueError: boom" in fb.message
    assert 'raise ValueError("boom")' in fb.message and "line" in fb.message


def test_characteristic_wrong_returned_types_are_named():
    assert "string" in ex.check_characteristic_function(lambda lam, r: str(char_right(lam, r))).message
    assert "complex" in ex.check_characteristic_function(lambda lam, r: complex(char_right(lam, r))).message
    assert "values" in ex.check_characteristic_function(lambda lam, r: [char_right(lam, r)]).message
    assert "function itself" in ex.check_characteristic_function(3.0).message


def test_call_budget_and_time_limit_stop_a_slow_function(monkeypatch):
    calls = []

    def slow(lam, r):
        calls.append(lam)
        return char_right(lam, r)
    monkeypatch.setattr(ex, "CALL_LIMIT", 100)
    fb = ex.check_characteristic_function(slow)
    assert not fb.passed and "faster" in fb.message and len(calls) == 100
    monkeypatch.setattr(ex, "CALL_LIMIT", 5000)
    monkeypatch.setattr(ex, "TIME_LIMIT", 0.3)

    def forever(lam, r):
        while True:
            pass
    fb = ex.check_characteristic_function(forever)
    assert not fb.passed and "time limit" in fb.message


def test_a_student_except_cannot_swallow_the_time_limit(monkeypatch):
    monkeypatch.setattr(ex, "TIME_LIMIT", 0.3)

    def stubborn(*args):
        while True:
            try:
                while True:
                    pass
            except Exception:
                continue
    assert "time limit" in ex.check_error_law(stubborn).message


def test_output_is_capped(capsys):
    def chatty(lam, r):
        print("x" * 10_000)
        return char_right(lam, r)
    assert ex.check_characteristic_function(chatty).passed
    out = capsys.readouterr().out
    assert len(out) < ex.OUTPUT_LIMIT + 300 and "more characters printed by your function" in out


def test_state_space_python_control_object_is_told_the_expected_type():
    control = pytest.importorskip("control")

    def as_ss(params, n):
        A, B, C = state_space_right(params, n)
        return control.ss(A, B, C, np.zeros((2, 1)))
    fb = ex.check_state_space(as_ss)
    assert not fb.passed and "StateSpace" in fb.message and "sys.A" in fb.message


@pytest.mark.parametrize("wrong, phrase", [
    (lambda p, n: (state_space_right(p, n)[0] + 5j, *state_space_right(p, n)[1:]), "complex"),
    (lambda p, n: (state_space_right(p, n)[0], state_space_right(p, n)[1].ravel(),
                   state_space_right(p, n)[2]), "B.reshape(-1, 1)"),
    (lambda p, n: tuple(m.tolist() for m in state_space_right(p, n)), "numpy array"),
    (lambda p, n: tuple(m.astype(str) for m in state_space_right(p, n)), "dtype"),
    (lambda p, n: state_space_right(p, n)[:2], "tuple (A, B, C)"),
    (lambda p, n: (state_space_right(p, n)[0] * np.nan, *state_space_right(p, n)[1:]), "not finite"),
])
def test_state_space_wrong_types_are_named(wrong, phrase):
    fb = ex.check_state_space(wrong)
    assert not fb.passed and phrase in fb.message


def test_state_space_tiny_error_is_not_called_a_sign_error():
    def rounded(params, n):
        A, B, C = state_space_right(params, n)
        return A * (1 + 1e-7), B, C
    fb = ex.check_state_space(rounded)
    assert not fb.passed and "sign" not in fb.message and "relative 1.0e-07" in fb.message
    # the digits shown resolve the tolerance: the two numbers printed differ
    got, expected = re.search(r"\] = (\S+), expected (\S+) ", fb.message).groups()
    assert got != expected

    def flipped(params, n):
        A, B, C = state_space_right(params, n)
        A[3, 2] = -A[3, 2]
        return A, B, C
    assert "wrong sign" in ex.check_state_space(flipped).message


def test_sliding_poles_judge_the_damping():
    """[-1, -0.05 +- 15.08j] is within 1e-3 of |p| but has damping 0.0033 (true 0.0030)."""
    wn, zeta = 15.0804, 0.0029976
    assert not ex.check_sliding_poles([-1, complex(-0.05, 15.08), complex(-0.05, -15.08)]).passed
    for z in (0.0023, 0.0027, 0.0033, 0.0040):
        pair = complex(-z * wn, wn * math.sqrt(1 - z * z))
        fb = ex.check_sliding_poles([-1.0, pair, pair.conjugate()])
        assert not fb.passed and "damping" in fb.message
    pair = complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))
    assert ex.check_sliding_poles([-1.0, pair, pair.conjugate()]).passed


@pytest.mark.parametrize("answer, phrase", [
    (["-1", "-0.045+15.08j", "-0.045-15.08j"], "not text"),
    ("-1, -0.045+15.08j", "not text"),
    ([-1.0, -2.0, -3.0], "one real pole and a complex pair"),
    ({"a": 1}, "three numbers"),
])
def test_sliding_poles_wrong_types(answer, phrase):
    fb = ex.check_sliding_poles(answer)
    assert not fb.passed and phrase in fb.message


@pytest.mark.parametrize("wrong, phrase", [
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + (ue + uep), "1/2 of the trapezoid"),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - up + 1.5 * uep - 0.5 * ue, "X_c has the wrong sign"),
    (lambda s, sp, up, ue, uep, g, d: (s - sp) / (g * d) - ue + 0.5 * (ue + uep), "held torque"),
    (lambda *a: average_right(*a) * (1 + 1e-7), "relative 1.0e-07"),
    (lambda *a: str(average_right(*a)), "string"),
    (lambda *a: np.array([average_right(*a)]), "(1,) values"),
    (lambda *a: complex(average_right(*a)), "complex"),
])
def test_average_more_mistakes_are_named(wrong, phrase):
    fb = ex.check_disturbance_average(wrong)
    assert not fb.passed and phrase in fb.message


def test_average_prints_the_digits_of_its_tolerance():
    fb = ex.check_disturbance_average(lambda *a: average_right(*a) * (1 + 3e-8))
    got = fb.message.split("you return ")[1].split(",")[0]
    expected = fb.message.split("expected ")[1].split(" ")[0]
    assert got != expected


def sign_slip(history, order):
    """nabla taken as the older minus the newer average."""
    return sum((-1) ** i * sum((-1) ** j * comb(i, j) * history[j] for j in range(i + 1))
               for i in range(order + 1))


@pytest.mark.parametrize("wrong, phrase", [
    (lambda h, n: extrapolation_newton(h[::-1], n), "oldest first"),
    (sign_slip, "wrong sign"),
    (lambda h, n: 2 * extrapolation_newton(h, n), "add up to 2"),
    (lambda h, n: extrapolation_newton(h, n) + h[0] ** 2, "not a fixed weighted sum"),
    (lambda h, n: str(extrapolation_newton(h, n)), "string"),
])
def test_extrapolation_mistakes_are_named(wrong, phrase):
    fb = ex.check_extrapolation(wrong)
    assert not fb.passed and phrase in fb.message
    assert "oldest average" not in fb.message or phrase == "oldest first"


def test_extrapolation_student_gets_a_copy_of_the_history():
    def destructive(history, order):
        value = extrapolation_newton(history, order)
        history.clear()
        return value
    assert ex.check_extrapolation(destructive).passed


def test_extrapolation_literal_backward_hint_is_right_about_the_slope():
    fb = ex.check_extrapolation(extrapolation_literal)
    assert "T - delta/2" in fb.message and "nabla^2 / delta^2 is exact" in fb.message


@pytest.mark.parametrize("wrong, phrase", [
    (lambda A, w, d, n: math.sqrt(0.5 * A**2 * (1 - np.sinc(w * d / 2) ** 2) + 0.5 * A**2
                                  * np.sinc(w * d / 2) ** 2 * (2 * math.sin(w * d / 2)) ** (2 * n + 2)),
     "np.sinc(x / 2)"),
    (lambda A, w, d, n: law_right(A, w, d, n) ** 2, "mean square"),
    (lambda A, w, d, n: math.sqrt(2) * law_right(A, w, d, n), "sqrt 2"),
    (lambda A, w, d, n: law_right(A, w, d, n - 1 if n else -1), "one short"),
    (lambda A, w, d, n: f"{law_right(A, w, d, n)}", "string"),
])
def test_error_law_mistakes_are_named(wrong, phrase):
    fb = ex.check_error_law(wrong)
    assert not fb.passed and phrase in fb.message


def design_right(model, poles, c2):
    return fl.design_surface(model, poles, c2).c


@pytest.mark.parametrize("huge", [1e6, 1e308])
def test_surface_design_huge_gradients_do_not_crash(huge):
    fb = ex.check_surface_design(lambda m, p, c2: [huge, c2, huge, huge])
    assert not fb.passed and fb.status == "Not yet right"
    fb = ex.check_surface_design(lambda m, p, c2: [huge, c2, huge, -huge])
    assert not fb.passed


def test_surface_design_sign_error_on_the_right_hand_side_is_feedback():
    """Solving for the mirrored poles: the library refuses them inside the student's code."""
    fb = ex.check_surface_design(lambda m, p, c2: fl.design_surface(m, [-v for v in p], c2).c)
    assert not fb.passed and "ControllerError" in fb.message and "line" in fb.message


def test_surface_design_student_gets_copies():
    def rewrites(model, poles, c2):
        poles[:] = [-1.0, -2.0, -3.0]
        return design_right(model, poles, c2)
    assert not ex.check_surface_design(rewrites).passed

    def negates_in_place(model, poles, c2):
        c = design_right(model, poles, c2)
        for i in range(len(poles)):
            poles[i] = -poles[i]
        model.A[3, 2] *= 4                           # vandalises its copy of the model too
        return c
    assert ex.check_surface_design(negates_in_place).passed
    assert ex.check_surface_design(design_right).passed


@pytest.mark.parametrize("answer, phrase", [
    (lambda m, p, c2: [str(v) for v in design_right(m, p, c2)], "not text"),
    (lambda m, p, c2: np.asarray(design_right(m, p, c2), dtype=complex) + 1j, "complex"),
    (lambda m, p, c2: design_right(m, p, c2)[:3], "four finite gradients"),
])
def test_surface_design_wrong_types(answer, phrase):
    fb = ex.check_surface_design(answer)
    assert not fb.passed and phrase in fb.message


def eso_right(p, g_delta):
    """Trace 2 - l1 - l2 g delta = 2p and determinant 1 - l1 = p^2, solved here."""
    return 1 - p * p, (1 - p) ** 2 / g_delta


def test_eso_gains_right_and_nan_and_table():
    assert ex.check_eso_gains(eso_right).passed
    fb = ex.check_eso_gains(lambda p, gd: (float("nan"), float("nan")))
    assert not fb.passed and "finite" in fb.message
    table = {(p, gd): eso_right(p, gd) for p in (0.0, 0.5, 0.9) for gd in (0.075, 0.2)}
    fb = ex.check_eso_gains(lambda p, gd: table[(p, gd)])
    assert not fb.passed and "KeyError" in fb.message


def test_eso_hint_does_not_give_the_answer_away():
    fb = ex.check_eso_gains(lambda p, gd: (1 - p, (1 - p) / gd))
    assert not fb.passed and "1 - l1" not in fb.message and "trace" in fb.message


@pytest.mark.parametrize("answer, phrase", [
    (lambda p, gd: "0.5, 1.0", "tuple of two numbers"),
    (lambda p, gd: (str(eso_right(p, gd)[0]), eso_right(p, gd)[1]), "string"),
    (lambda p, gd: eso_right(p, gd)[0], "tuple of two numbers"),
    (lambda p, gd: (*eso_right(p, gd), 0.0), "tuple of two numbers"),
])
def test_eso_wrong_types(answer, phrase):
    fb = ex.check_eso_gains(answer)
    assert not fb.passed and phrase in fb.message


@pytest.mark.parametrize("checker, args", [
    (ex.check_characteristic_function, 2),
    (ex.check_state_space, 2),
    (ex.check_disturbance_average, 7),
    (ex.check_extrapolation, 2),
    (ex.check_error_law, 4),
    (ex.check_surface_design, 3),
    (ex.check_eso_gains, 2),
    (ex.check_one_mode_observer, 5),
])
def test_no_answer_crashes_a_checker(checker, args):
    """A hidden set of odd answers: each gives feedback, never an exception."""
    odd = [lambda *a: None if len(a) > 99 else float("inf"), lambda *a: object(), lambda *a: [[1, 2]],
           lambda *a: {"x": 1}, lambda *a: -1e308, lambda *a: (1, 2, 3), lambda *a: np.ones((2, 2)),
           lambda *a: 1 / 0, lambda *a: True, lambda *a: b"0.5", lambda *a: np.float32("nan"),
           lambda *a: a, lambda *a: sum(a[1:]) if isinstance(a[0], float) else a[0], 42, "f"]
    for answer in odd:
        fb = checker(answer)
        assert isinstance(fb, ex.Feedback) and not fb.passed
    with pytest.raises(AssertionError):               # the test itself can fail
        assert checker(lambda *a: 0.0).passed


def test_sliding_poles_odd_answers_never_crash():
    for answer in (3.0, [], [[1, 2, 3]], [float("nan")] * 3, [1e308, 1e308j, -1e308j], object(),
                   np.zeros((3, 3)), [None, None, None], True):
        fb = ex.check_sliding_poles(answer)
        assert isinstance(fb, ex.Feedback) and not fb.passed


# ------------------------------------------------------------------ 4.5 SMCDE's step
class StepWrittenOut:
    """SMCDE's step from the paper's equations: (4), (6), (13), (14), the layer and (15)."""

    def __init__(self, model, k=0.45, boundary=0.05, delta=1e-3, taylor_order=1, c=0.8931):
        self.surface = fl.SlidingSurface(c)
        self.c = np.array(self.surface.c)
        self.K = self.surface.equivalent_control_gains(model)
        self.g = self.surface.input_gain(model)
        self.k, self.boundary, self.delta, self.order = k, boundary, delta, taylor_order
        self.reset()

    def reset(self):
        self.s = self.u_eq = self.u = self.d_est = 0.0
        self.d_avg = math.nan
        self.history = []
        self.first = True

    def average(self, s, u_eq):
        return (s - self.s) / (self.g * self.delta) - self.u + 0.5 * (u_eq + self.u_eq)

    def step(self, x):
        s, u_eq = float(self.c @ x), float(self.K @ x)
        if not self.first:
            self.d_avg = self.average(s, u_eq)
            self.history = ([self.d_avg] + self.history)[:self.order + 1]
            self.d_est = extrapolation_newton(self.history, len(self.history) - 1)
        sw = math.copysign(1.0, s) if self.boundary is None else min(max(s / self.boundary, -1.0), 1.0)
        self.s, self.u_eq, self.first = s, u_eq, False
        self.u = u_eq - self.k * sw - self.d_est
        return self.u

    def applied(self, u):
        self.u = u

    def describe(self):
        return "SMCDE written out"


def test_smcde_step_right():
    assert ex.check_smcde_step(StepWrittenOut).passed


class NoHalf(StepWrittenOut):
    def average(self, s, u_eq):
        return (s - self.s) / (self.g * self.delta) - self.u + u_eq


class NoApplied(StepWrittenOut):
    def applied(self, u):
        pass


class FullOrderFromTheStart(StepWrittenOut):
    def step(self, x):
        self.history = (self.history + [0.0] * 4)[:self.order + 1] if not self.first else []
        return super().step(x)


class LayerForSignum(StepWrittenOut):
    """boundary None read as 'use the paper's layer'."""

    def __init__(self, model, k=0.45, boundary=0.05, delta=1e-3, taylor_order=1):
        super().__init__(model, k, boundary if boundary is not None else 0.05, delta, taylor_order)


class OldNotReset(StepWrittenOut):
    def reset(self):
        if not hasattr(self, "first"):
            super().reset()


@pytest.mark.parametrize("wrong, phrase", [
    (NoHalf, "d_avg"), (NoApplied, "torque limit"), (FullOrderFromTheStart, "d_est"),
])
def test_smcde_step_names_the_sample_and_quantity(wrong, phrase):
    fb = ex.check_smcde_step(wrong)
    assert not fb.passed and "sample m = " in fb.message and phrase in fb.message


def test_smcde_step_reset_and_odd_classes():
    assert not ex.check_smcde_step(OldNotReset).passed          # the closed-loop run catches it
    assert ex.check_smcde_step(None).status == "Not yet implemented"

    class Stub(StepWrittenOut):
        def step(self, x):
            return None
    assert ex.check_smcde_step(Stub).status == "Not yet implemented"

    class Raises(StepWrittenOut):
        def step(self, x):
            return 1 / 0
    fb = ex.check_smcde_step(Raises)
    assert "ZeroDivisionError" in fb.message and "return 1 / 0" in fb.message
    assert "lacks" in ex.check_smcde_step(lambda *a: object()).message
    fb = ex.check_smcde_step(LayerForSignum)
    assert not fb.passed and "boundary = None" in fb.message and "sgn(s)" in fb.message


# ------------------------------------------------------------------ 7.3 the one-mode observer
def kalman_current_gain(F, H, W, V):
    """The current-estimate gain by iterating the Riccati recursion (a second method: not the
    library's solve_discrete_are, not control.dlqe)."""
    S = np.eye(4) * 1e-6
    for _ in range(200000):
        L = S @ H.T @ np.linalg.inv(H @ S @ H.T + V)
        S_new = F @ (S - L @ H @ S) @ F.T + W
        if np.allclose(S_new, S, rtol=1e-14, atol=0):
            break
        S = S_new
    return S @ H.T @ np.linalg.inv(H @ S @ H.T + V)


class ObserverWrittenOut(fl.SensorChain):
    """The one-mode observer from its equations: the control model over one period, y = [q0, q1]
    rebuilt from the sensors, the Kalman gain by the Riccati recursion, predict then correct."""

    def __init__(self, plant, control, spec, delta, disturbance_intensity=0.1):
        super().__init__(plant, control, spec, delta, velocity="difference")
        import scipy.linalg
        n = 4
        E = scipy.linalg.expm(np.block([[control.A, control.B], [np.zeros((1, n + 1))]]) * delta)
        self.F, self.G = E[:n, :n], E[:n, n]
        self.H = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
        r_angle = max(self.resolution**2 / 12 + spec.angle_noise**2, 1e-14)
        r_q1 = max((spec.strain_noise / self.strain_per_q1) ** 2, 1e-14)
        self.V = np.diag([r_angle + self.slope1**2 * r_q1, r_q1])
        self.W = disturbance_intensity * delta * np.outer(self.G, self.G) + 1e-14 * np.eye(4)
        self.L = self.gain()

    def gain(self):
        return kalman_current_gain(self.F, self.H, self.W, self.V)

    def y(self, x):
        angle, strain = self.read(x)
        q1 = strain / self.strain_per_q1
        return np.array([angle - self.slope1 * q1, q1])

    def update(self, y, u):
        pred = self.F @ self.xhat + self.G * u
        return pred + self.L @ (y - self.H @ pred)

    def __call__(self, k, x, u_applied=0.0):
        y = self.y(x)
        self.xhat = np.array([y[0], 0.0, y[1], 0.0]) if self.xhat is None else self.update(y, u_applied)
        return tuple(self.xhat)


def test_one_mode_observer_right():
    fb = ex.check_one_mode_observer(ObserverWrittenOut)
    assert fb.passed, fb.message


def test_one_mode_observer_gain_is_the_library_one_by_a_second_method():
    """The checker's reference gain (the library's solve_discrete_are) against the Riccati
    recursion iterated to convergence."""
    plant, cm, spec, ref, _ = ex._observer_case(*ex._OBS_CASES[0][:4])
    mine = ObserverWrittenOut(plant, cm, spec, ex._OBS_CASES[0][2], ex._OBS_CASES[0][3])
    assert np.allclose(mine.L, ref.obs[3], rtol=1e-6, atol=0)


class DlqePredictorGain(ObserverWrittenOut):
    def gain(self):
        return self.F @ super().gain()             # control.dlqe's L used as the current gain


class ContinuousGain(ObserverWrittenOut):
    def gain(self):
        import scipy.linalg
        A = fl.control_model(fl.load_parameters("table1_calibrated")).A
        P = scipy.linalg.solve_continuous_are(A.T, self.H.T, self.W, self.V)
        return P @ self.H.T @ np.linalg.inv(self.V)  # control.lqe's gain


class TransposedGain(ObserverWrittenOut):
    def gain(self):
        return super().gain().T


class SlowPlacedGain(ObserverWrittenOut):
    """Poles placed at |z| = 0.9999, 'near 1 like the plant's', slower than mode 1 (0.99987)."""

    def gain(self):
        import scipy.signal
        return scipy.signal.place_poles(self.F.T, (self.H @ self.F).T,
                                        [0.9999, 0.99991, 0.99992, 0.99993]).gain_matrix.T


class QWithoutDisturbance(ObserverWrittenOut):
    def gain(self):
        return kalman_current_gain(self.F, self.H, 1e-14 * np.eye(4), self.V)


class InnovationSign(ObserverWrittenOut):
    def update(self, y, u):
        pred = self.F @ self.xhat + self.G * u
        return pred - self.L @ (y - self.H @ pred)


class NoTorqueInPrediction(ObserverWrittenOut):
    def update(self, y, u):
        return super().update(y, 0.0)


class InnovationOnOldEstimate(ObserverWrittenOut):
    def update(self, y, u):
        return self.F @ self.xhat + self.G * u + self.L @ (y - self.H @ self.xhat)


class StartsAtZero(ObserverWrittenOut):
    def __call__(self, k, x, u_applied=0.0):
        if self.xhat is None:
            self.y(x)
            self.xhat = np.zeros(4)
            return tuple(self.xhat)
        return super().__call__(k, x, u_applied)


class ForgetsNothing(ObserverWrittenOut):
    def reset(self):
        if not hasattr(self, "xhat"):
            super().reset()


class DlqeWithGamma(ObserverWrittenOut):
    """control.dlqe(Phi, Gam, C, q_d delta, R): the noise through Gamma, without the 1e-14 I."""

    def gain(self):
        qd = (self.W[1, 1] - 1e-14) / (self.G[1] ** 2)          # q_d delta, back from the cell's Q
        return kalman_current_gain(self.F, self.H, qd * np.outer(self.G, self.G), self.V)


class StateOutsideMemory(ObserverWrittenOut):
    """Runs right, but keeps its estimate where fl.loop_matrix cannot see it."""
    memory = ("filtered",)


@pytest.mark.parametrize("wrong, phrases", [
    (DlqePredictorGain, ["predictor form", "dlqe"]),
    (ContinuousGain, ["continuous design", "unstable"]),
    (TransposedGain, ["transposed", "(4, 2)"]),
    (SlowPlacedGain, ["slower than the plant's own mode 1"]),
    (QWithoutDisturbance, ["times slower than with the Kalman gain", "Check W"]),
    (InnovationSign, ["sample m = 1", "plus sign"]),
    (NoTorqueInPrediction, ["sample m = 1", "leaves out the torque"]),
    (InnovationOnOldEstimate, ["sample m = 1", "old estimate"]),
    (StartsAtZero, ["sample m = 0", "[q0, 0, q1, 0]"]),
    (ForgetsNothing, ["sample m = 0", "reset() must forget"]),
    (StateOutsideMemory, ["memory"]),
    (DlqeWithGamma, ["without its small 1e-14 I", "np.eye(4)"]),
])
def test_one_mode_observer_names_the_usual_mistakes(wrong, phrases):
    fb = ex.check_one_mode_observer(wrong)
    assert not fb.passed
    for phrase in phrases:
        assert phrase in fb.message, (phrase, fb.message)


def test_one_mode_observer_a_valid_but_other_gain_is_told_apart():
    class Placed(ObserverWrittenOut):
        def gain(self):
            import scipy.signal
            return scipy.signal.place_poles(self.F.T, (self.H @ self.F).T,
                                            [0.9, 0.91, 0.92, 0.93]).gain_matrix.T
    fb = ex.check_one_mode_observer(Placed)
    assert not fb.passed and "stable and faster than the plant" in fb.message


def test_one_mode_observer_stub_types_and_exceptions():
    assert ex.check_one_mode_observer(None).status == "Not yet implemented"

    class Stub(fl.SensorChain):
        def __init__(self, plant, control, spec, delta, disturbance_intensity=0.1):
            super().__init__(plant, control, spec, delta, velocity="difference")
            self.L = None

        def __call__(self, k, x, u_applied=0.0):
            return None
    assert ex.check_one_mode_observer(Stub).status == "Not yet implemented"

    class Raises(ObserverWrittenOut):
        def update(self, y, u):
            return self.xhat @ np.ones((3, 3))
    fb = ex.check_one_mode_observer(Raises)
    assert not fb.passed and "ValueError" in fb.message and "np.ones((3, 3))" in fb.message

    class ListGain(ObserverWrittenOut):
        def gain(self):
            return super().gain().tolist()
    assert "numpy array" in ex.check_one_mode_observer(ListGain).message

    class ComplexGain(ObserverWrittenOut):
        def gain(self):
            return super().gain() + 0j
    assert "complex" in ex.check_one_mode_observer(ComplexGain).message

    class ThreeStates(ObserverWrittenOut):
        def __call__(self, k, x, u_applied=0.0):
            return super().__call__(k, x, u_applied)[:3]
    fb = ex.check_one_mode_observer(ThreeStates)
    assert "four estimated states" in fb.message and "(3,)" in fb.message

    class NaNLater(ObserverWrittenOut):
        def __call__(self, k, x, u_applied=0.0):
            out = super().__call__(k, x, u_applied)
            return (math.nan,) * 4 if k == 5 else out
    fb = ex.check_one_mode_observer(NaNLater)
    assert "sample m = 5" in fb.message and "not finite" in fb.message

    class Strings(ObserverWrittenOut):
        def __call__(self, k, x, u_applied=0.0):
            return "0.1, 0, 0, 0"
    assert "four estimated states" in ex.check_one_mode_observer(Strings).message
    assert "class itself" in ex.check_one_mode_observer(42).message
    for odd in (42, "MyObserver", lambda *a: object(), lambda *a: None):
        fb = ex.check_one_mode_observer(odd)
        assert isinstance(fb, ex.Feedback) and not fb.passed


@pytest.mark.parametrize("name", ["check_characteristic_function", "check_state_space",
                                  "check_disturbance_average", "check_extrapolation",
                                  "check_error_law", "check_surface_design", "check_eso_gains",
                                  "check_smcde_step", "check_one_mode_observer"])
def test_every_checker_first_asks_for_the_callable_itself(name):
    """The shared first check (_not_an_answer): nothing yet, or a value instead of the function
    or class, is feedback, never a crash."""
    check = getattr(fl.exercises, name)
    assert "not yet implemented" in str(check(None)).lower()
    fb = check(3)
    assert not fb.passed and "itself" in str(fb) and "int" in str(fb)
