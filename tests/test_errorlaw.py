"""The derived estimation-error law against the simulation, where its assumptions hold."""
import numpy as np
import pytest

import flexarm_lib as fl


def test_limits_of_the_law():
    A = 0.5
    x = np.array([1e-3, 1e-2])
    law = fl.estimation_error_law(A, x, 1.0, taylor_order=1)
    # small w delta: the hold saw-tooth, A w delta / sqrt(24)
    np.testing.assert_allclose(law["hold"], A * x / np.sqrt(24), rtol=1e-4)
    # total^2 = hold^2 + prediction^2 (orthogonal parts)
    for n in range(4):
        law = fl.estimation_error_law(A, np.array([0.05, 0.5, 2.0]), 1.0, taylor_order=n)
        np.testing.assert_allclose(law["total"] ** 2, law["hold"] ** 2 + law["prediction"] ** 2, rtol=1e-10)
        # prediction error of the polynomial weights: sinc (2 sin(x/2))^(n+1)
        xx = np.array([0.05, 0.5, 2.0])
        expected = A / np.sqrt(2) * np.sinc(xx / (2 * np.pi)) * (2 * np.sin(xx / 2)) ** (n + 1)
        np.testing.assert_allclose(law["prediction"], expected, rtol=1e-10)
    # no disturbance motion, no error
    assert fl.estimation_error_law(A, 0.0, 1e-3)["total"] == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("order", [0, 1, 2])
def test_law_agrees_with_simulation_where_assumptions_hold(order):
    """Exact control model as plant (no unmodelled modes), boundary layer, w delta <= 0.13:
    the simulated continuous and sample-instant errors follow the law to 2 %."""
    deltas = np.array([2e-4, 1e-3, 2e-3])
    freqs = np.array([2.0, 10.0])
    res = fl.sweep("fig5", delta=deltas, frequency_hz=freqs, taylor_order=order, plant_modes=1,
                   x0_q0=0.0, t_final=1.5, window=(0.75, 1.5))
    law = fl.estimation_error_law(res.amplitude, 2 * np.pi * freqs[None, :], deltas[:, None], order)
    np.testing.assert_allclose(res["est_error_rms"], law["total"], rtol=0.02)
    np.testing.assert_allclose(res["est_error_samples_rms"], law["samples"], rtol=0.02)
