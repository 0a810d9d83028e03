"""Beam modes: limits against textbook roots, invariants, a second method (finite elements)."""
import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexarm_lib as fl

# Textbook roots (Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1).
CLAMPED_FREE = [1.875104069, 4.694091133, 7.854757438, 10.99554073, 14.13716839]
PINNED_FREE = [3.926602312, 7.068582745, 10.21017612, 13.35176878, 16.49336143]

ratios = st.floats(min_value=-8, max_value=6).map(lambda e: 10.0**e) | st.just(0.0)


def with_ratio(params, ratio):
    return dataclasses.replace(params, hub_inertia=ratio * params.mass_per_length * params.length**3,
                               check_plausibility=False)   # limit studies go past a lab arm


def test_pinned_limit_no_hub(printed):
    modes = fl.hub_beam_modes(dataclasses.replace(printed, hub_inertia=0.0), 5)
    np.testing.assert_allclose(modes.beta_l, PINNED_FREE, rtol=1e-9)


def test_clamped_limit_huge_hub(printed):
    modes = fl.hub_beam_modes(with_ratio(printed, 1e9), 5)
    np.testing.assert_allclose(modes.beta_l, CLAMPED_FREE, rtol=1e-8)


def test_frequency_formula(printed):
    m = fl.hub_beam_modes(printed, 3)
    EI, rhoA, l = printed.flexural_rigidity, printed.mass_per_length, printed.length
    np.testing.assert_allclose(m.omega, m.beta_l**2 * np.sqrt(EI / (rhoA * l**4)), rtol=1e-14)


@settings(max_examples=40, deadline=None)
@given(ratio=ratios)
def test_no_root_missed_or_doubled(printed, ratio):
    n = 10
    lam = fl.characteristic_roots(ratio, n)
    # independent count: sign changes of the characteristic function on a dense grid
    grid = np.linspace(0.3, lam[-1] + 0.5 * (lam[-1] - lam[-2]), 20000)
    f = fl.characteristic_function(grid, ratio)
    changes = grid[:-1][np.sign(f[:-1]) * np.sign(f[1:]) < 0]
    assert len(changes) == n
    np.testing.assert_allclose(changes, lam, atol=2 * (grid[1] - grid[0]))
    assert np.all(np.diff(lam) > 1.0)
    np.testing.assert_allclose(fl.characteristic_function(lam, ratio), 0, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(ratio=ratios)
def test_orthonormal_and_rigid_orthogonal(printed, ratio):
    p = with_ratio(printed, ratio)
    m = fl.hub_beam_modes(p, 10)
    # a different quadrature order from the one used to normalise
    M = m.modal_masses(n_quad=300)
    np.testing.assert_allclose(M / p.total_inertia, np.eye(10), atol=1e-9)
    x, w = np.polynomial.legendre.leggauss(300)
    x, w = 0.5 * p.length * (x + 1), 0.5 * p.length * w
    rigid = p.mass_per_length * (m.shape(x) * w) @ x + p.hub_inertia * m.slope_at_hub * 1.0
    np.testing.assert_allclose(rigid / p.total_inertia, 0, atol=1e-9)
    assert np.all(m.slope_at_hub > 0)


@settings(max_examples=25, deadline=None)
@given(ratio=ratios)
def test_rayleigh_quotient_and_boundary_conditions(printed, ratio):
    p = with_ratio(printed, ratio)
    m = fl.hub_beam_modes(p, 6)
    np.testing.assert_allclose(fl.rayleigh_quotient(m, n_quad=300), m.omega**2, rtol=1e-8)
    ends = np.array([0.0, p.length])
    d = [m.derivative(ends, k) for k in range(4)]
    scale = np.abs(m.tip_deflection)[:, None] / np.array([1, p.length, p.length**2, p.length**3])
    np.testing.assert_allclose(d[0][:, 0] / scale[:, 0], 0, atol=1e-9)          # phi(0) = 0
    np.testing.assert_allclose(d[2][:, 1] / scale[:, 2], 0, atol=1e-8)          # phi''(l) = 0
    np.testing.assert_allclose(d[3][:, 1] / scale[:, 3], 0, atol=1e-8)          # phi'''(l) = 0
    bending = p.flexural_rigidity * d[2][:, 0]
    if ratio * m.beta_l[-1] ** 3 <= 1.0:
        # light hub: slope_at_hub is the directly differentiated shape; check the hub balance
        inertia = m.omega**2 * p.hub_inertia * m.slope_at_hub
        size = np.abs(bending) + np.abs(inertia) + p.flexural_rigidity * scale[:, 2]
        np.testing.assert_allclose((bending + inertia) / size, 0, atol=1e-9)
    # heavy hub: slope_at_hub comes from the balance; the direct derivative must agree with it
    # to the precision its cancellation allows (the mode masses above check it to 1e-9)
    direct = d[1][:, 0]
    np.testing.assert_allclose(direct, m.slope_at_hub, rtol=1e-5,
                               atol=1e-12 * np.abs(m.coefficients).max() * m.beta_l.max() / p.length)


@settings(max_examples=20, deadline=None)
@given(r1=ratios, r2=ratios)
def test_frequencies_fall_as_hub_grows(printed, r1, r2):
    lo, hi = sorted([r1, r2])
    a, b = fl.characteristic_roots(lo, 5), fl.characteristic_roots(hi, 5)
    assert np.all(b <= a + 1e-12)
    assert np.all(b >= np.array(CLAMPED_FREE) - 1e-8) and np.all(a <= np.array(PINNED_FREE) + 1e-8)


@pytest.mark.parametrize("name", ["table1", "table1_calibrated"])
def test_finite_elements_agree(name):
    p = fl.load_parameters(name)
    exact = fl.hub_beam_modes(p, 3).omega
    fem = fl.fem_frequencies(p, 3, n_elements=80)
    np.testing.assert_allclose(fem, exact, rtol=1e-6)
    # consistent-mass FEM is a Rayleigh-Ritz method: it bounds from above, up to the round-off
    # of the generalised eigensolver (about 1e-8 relative for 160 degrees of freedom)
    assert np.all(fem >= exact * (1 - 1e-7))


def test_fem_converges_at_fourth_order(printed):
    exact = fl.hub_beam_modes(printed, 1).omega[0]
    e1 = fl.fem_frequencies(printed, 1, 8)[0] - exact
    e2 = fl.fem_frequencies(printed, 1, 16)[0] - exact
    assert 12 < e1 / e2 < 20        # h^4 convergence: ratio 16


@pytest.mark.parametrize("ratio", [0.0, 7.8e-4, 0.07, 5.0])
def test_static_tip_compliance_closed_form(printed, ratio):
    """Sum of modal static compliances equals the closed-form quasi-static deflection.

    Under a constant torque T the arm accelerates at T/I_t and the inertial load
    -rho A x T/I_t bends it; integrating EI u'''' = -rho A x alpha with u(0) = 0, the hub
    moment balance and a free tip, plus orthogonality to the rigid mode, gives u in closed form.
    """
    p = with_ratio(printed, ratio)
    l, rhoA, EI, It = p.length, p.mass_per_length, p.flexural_rigidity, p.total_inertia
    k = rhoA / (It * EI)                                   # per unit torque
    P = np.polynomial.Polynomial([0, 0, l**3 / 6, -l**2 / 12, 0, 1 / 120])
    hub_slope = k * rhoA * (P * np.polynomial.Polynomial([0, 1])).integ()(l) / It
    tip = hub_slope * l - k * P(l)
    part = fl.participation(fl.arm_model(p, 40))
    assert np.sum(part["static"]) == pytest.approx(tip, rel=2e-4)
    # the hub series converges slowly when the hub is light (terms ~ 1/i^2 for r = 0):
    # Richardson-extrapolate the partial sums S_20 and S_40 assuming a C/n tail
    s40 = np.sum(part["hub_static"])
    s20 = np.sum(part["hub_static"][:20])
    assert 2 * s40 - s20 == pytest.approx(hub_slope, rel=1e-3)


def test_calibration_round_trip(printed):
    for target in [15.0, 26.06, 45.0]:
        c = fl.calibrate_hub_inertia(printed, target)
        assert fl.hub_beam_modes(c, 1).omega[0] == pytest.approx(target, rel=1e-10)
    with pytest.raises(fl.ParameterError, match="omega1"):
        fl.calibrate_hub_inertia(printed, 5.0)     # below the clamped-free limit
    with pytest.raises(fl.ParameterError, match="omega1"):
        fl.calibrate_hub_inertia(printed, 60.0)    # above the pinned-free limit


def test_bad_mode_counts(printed):
    for bad in [0, -1, 51, 2.5, True]:
        with pytest.raises(fl.ParameterError, match="n_modes"):
            fl.hub_beam_modes(printed, bad)
    m = fl.hub_beam_modes(printed, 2)
    with pytest.raises(ValueError, match=r"\[0, l\]"):
        m.shape([0.6])
