"""Sliding surface, SMC and SMCDE, fed hand-made samples and checked against closed forms."""
import dataclasses
import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexarm_lib as fl


@pytest.fixture(scope="module")
def cm(calibrated):
    return fl.control_model(calibrated)


def test_equivalent_control_makes_s_stationary(cm):
    """u_eq of (6) is the torque that makes s' = 0, from (7), for any state."""
    surf = fl.SlidingSurface(0.8931)
    rng = np.random.default_rng(0)
    for x in rng.normal(size=(5, 4)):
        u = surf.equivalent_control(cm, x)
        xdot = cm.A @ x + cm.B[:, 0] * u
        assert surf.vector @ xdot == pytest.approx(0, abs=1e-10)


def test_input_gain_and_reaching_bound(cm):
    surf = fl.SlidingSurface([1.0, 2.0, 3.0, 4.0])
    g = (2.0 + 4.0 * cm.slope_at_hub[0]) / cm.total_inertia
    assert surf.input_gain(cm) == pytest.approx(g)
    assert surf.reaching_margin(cm, k=0.45, d_bound=0.2, eta=1.0) == pytest.approx(0.45 - 0.2 - 1.0 / g)
    assert surf.reaching_holds(cm, 0.45, 0.2) and not surf.reaching_holds(cm, 0.45, 0.5)


def test_sliding_poles_are_transmission_zeros(cm):
    """The motion on s = 0 has the zeros of c (sI - A)^-1 B as poles (a second method)."""
    for c in ([0.8931] * 4, [2.0, 1.0, 0.5, 3.0]):
        surf = fl.SlidingSurface(c)
        zeros = ct.ss(cm.A, cm.B, np.array([c]), 0).zeros()
        # compare the monic polynomials: no ordering of complex pairs involved
        np.testing.assert_allclose(np.poly(surf.sliding_poles(cm)).real, np.poly(zeros).real,
                                   rtol=1e-8, atol=1e-10)


def test_sign_convention_matters(cm):
    """With c_i > 0 the sliding dynamics are stable for phi_1'(0) > 0, not for the flipped sign."""
    surf = fl.SlidingSurface(0.8931)
    assert np.all(surf.sliding_poles(cm).real < 0)
    flipped = dataclasses.replace(cm, slope_at_hub=-cm.slope_at_hub,
                                  B=cm.B * np.array([[1], [1], [1], [-1]]))
    bad = (surf.c[1] + surf.c[3] * flipped.slope_at_hub[0]) <= 0
    if not bad:
        bad = np.any(surf.sliding_poles(flipped).real > 0)
    assert bad


def test_smc_law_on_hand_made_samples(cm):
    ctl = fl.SMC(cm, c=0.8931, k=0.45, boundary=None)
    surf = ctl.surface
    for x in ([0.1, 0, 0, 0], [-0.1, 0.2, 0.01, -0.3], [0, 0, 0, 0]):
        s = surf.value(x)
        expected = surf.equivalent_control(cm, x) - 0.45 * np.sign(s)
        assert ctl.step(x) == pytest.approx(expected, abs=1e-14)
    ctl = fl.SMC(cm, k=0.45, boundary=0.05)
    x = [0.01, 0, 0, 0]                      # s = 0.008931, inside the layer
    assert ctl.step(x) == pytest.approx(surf.equivalent_control(cm, x) - 0.45 * 0.008931 / 0.05)


@settings(max_examples=30, deadline=None)
@given(order=st.integers(0, 3), coeffs=st.lists(st.floats(-5, 5), min_size=4, max_size=4))
def test_polynomial_extrapolation_is_exact_to_its_degree(order, coeffs):
    w = fl.extrapolation_weights(order)
    p = np.polynomial.Polynomial(coeffs[: order + 1])
    past = np.array([p(-j) for j in range(order + 1)])      # samples at 0, -1, ..., -order
    assert w @ past == pytest.approx(p(1.0), abs=1e-9 * (1 + np.abs(coeffs).sum()))


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_sinusoid_prediction_error_closed_form(order):
    """One-step prediction error of e^{j w t}: |1 - e^{-j w delta}|^(n+1)."""
    w = fl.extrapolation_weights(order)
    for wd in (0.01, 0.1, 0.5):
        pred = sum(w[j] * np.exp(-1j * wd * j) for j in range(order + 1))
        assert abs(np.exp(1j * wd) - pred) == pytest.approx((2 * math.sin(wd / 2)) ** (order + 1), rel=1e-9)


def test_backward_derivatives_match_polynomial_up_to_order_one():
    for n in (0, 1):
        np.testing.assert_allclose(fl.extrapolation_weights(n, "backward"), fl.extrapolation_weights(n))
    np.testing.assert_allclose(fl.extrapolation_weights(2, "backward"), [2.5, -2.0, 0.5])


def test_estimator_recovers_constant_disturbance_exactly(calibrated):
    """With c3 = c4 = 0 the equivalent control depends on x2 only, which is linear in time over
    a held period, so the trapezoid (12) is exact and (13) returns d itself."""
    cm = fl.control_model(calibrated)
    plant = fl.control_model(calibrated)
    ctl = fl.SMCDE(cm, c=[1.0, 1.0, 0.0, 0.0], k=0.2, boundary=0.05, taylor_order=2)
    r = fl.simulate(plant, ctl, 0.5, np.array([0.05, 0, 0.001, 0]), fl.step_disturbance(0.3, 0.0))
    np.testing.assert_allclose(r.d_avg_k[1:], 0.3, atol=1e-12)


def test_estimator_average_matches_true_mean(calibrated):
    """d_average(T) estimates the mean of d over [T - delta, T) to second order in delta."""
    cm = fl.control_model(calibrated)
    ctl = fl.SMCDE(cm, boundary=0.05, taylor_order=1)
    d = fl.sine_disturbance(0.5, 4.15)
    r = fl.simulate(cm, ctl, 1.0, np.array([0.1, 0, 0, 0]), d)
    w, delta = 2 * np.pi * 4.15, r.delta
    T = r.t_k[1:]
    true_mean = 0.5 * (np.cos(w * (T - delta)) - np.cos(w * T)) / (w * delta)
    assert np.max(np.abs(r.d_avg_k[1:] - true_mean)) < 1e-3


def test_start_up_and_reset(cm):
    ctl = fl.SMCDE(cm, taylor_order=3)
    ctl.step([0.1, 0, 0, 0])
    assert ctl.d_est == 0.0 and math.isnan(ctl.d_avg)
    for _ in range(5):
        ctl.step([0.1, 0, 0, 0])
    assert len(ctl.history) == 4
    ctl.reset()
    assert ctl.k_step == 0 and ctl.history == [] and ctl.d_est == 0.0


@pytest.mark.parametrize("kwargs,match", [
    ({"k": float("nan")}, "k"), ({"k": -1}, "k"), ({"boundary": -0.1}, "boundary"),
    ({"boundary": 0.0}, "boundary"), ({"delta": 0.0}, "delta"), ({"delta": -1e-3}, "delta"),
    ({"taylor_order": 4}, "taylor_order"), ({"taylor_order": 1.5}, "taylor_order"),
    ({"c": [1, 2, 3]}, "c"), ({"c": [1, float("inf"), 1, 1]}, "c"),
])
def test_bad_controller_settings(cm, kwargs, match):
    with pytest.raises(fl.ControllerError, match=match):
        fl.SMCDE(cm, **kwargs)


def test_surface_that_pushes_the_wrong_way_is_rejected(cm):
    with pytest.raises(fl.ControllerError, match="c2 \\+ c4"):
        fl.SMC(cm, c=[1.0, -1.0, 1.0, -1.0])


def test_scenario_passes_the_derivative_rule_to_the_controller():
    _, ctl, _, _ = fl.get_scenario("fig5", taylor_order=2, derivatives="backward").build()
    np.testing.assert_allclose(ctl._weights[2], [2.5, -2.0, 0.5])
    _, ctl, _, _ = fl.get_scenario("fig5", taylor_order=2).build()
    np.testing.assert_allclose(ctl._weights[2], [3.0, -3.0, 1.0])
