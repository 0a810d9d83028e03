"""Notebook 07's library: the successors of SMCDE (DOB, ESO, UDE), the sampled loop's
eigenvalues, the rig's sensor preset and observer, and plants off the design model.

Expected values come from closed forms: P(1) = 1 (a constant is estimated exactly), the
continuous ESO error transfer function s (s + 2 w_o) / (s + w_o)^2, the deadbeat limits, the
analytic closed loop of SMC, the Jury bound of the estimator's own loop under an inertia error."""
import math

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.estimators import prediction_filter


@pytest.fixture(scope="module")
def models():
    params = fl.load_parameters("table1_calibrated")
    return fl.control_model(params), fl.arm_model(params, 1), fl.arm_model(params, 3)


SUCCESSORS = ("DOB", "ESO", "UDE")


@pytest.mark.parametrize("name", SUCCESSORS)
def test_a_constant_disturbance_is_removed_exactly_in_steady_state(models, name):
    cm, _, _ = models
    # a well-damped surface, so that the arm comes to rest (the paper's rings for a minute)
    surface = fl.damped_surface(cm)
    ctl = fl.CONTROLLERS[name](cm, c=surface, boundary=0.05, bandwidth=200.0)
    r = fl.simulate(cm, ctl, 12.0, [0.1, 0, 0, 0], fl.constant_disturbance(-0.3), substeps=1)
    assert abs(r.d_est_k[-1] + 0.3) < 1e-9                   # P(1) = 1
    assert abs(prediction_filter(name, 1.0, 1e-3, bandwidth=200.0) - 1) < 1e-12


@pytest.mark.parametrize("omega_o", [60.0, 120.0])
def test_eso_error_at_a_sine_matches_its_transfer_function(models, omega_o):
    """Continuous ADRC: E(s)/D(s) = s (s + 2 w_o) / (s + w_o)^2; the digital ESO tends to it as
    w delta and w_o delta -> 0 (here 0.006 and <= 0.024 at delta = 0.2 ms)."""
    cm, _, _ = models
    w, delta = 2 * math.pi * 4.15, 2e-4
    ctl = fl.ESO(cm, boundary=0.05, delta=delta, bandwidth=omega_o)
    r = fl.simulate(cm, ctl, 4.0, [0, 0, 0, 0], fl.sine_disturbance(0.5, 4.15), substeps=1)
    mk = r.t_k > 2.0
    measured = np.sqrt(np.mean((r.d_k - r.d_est_k)[mk] ** 2))
    s = 1j * w
    predicted = 0.5 / math.sqrt(2) * abs(s * (s + 2 * omega_o) / (s + omega_o) ** 2)
    assert measured == pytest.approx(predicted, rel=0.04)


@pytest.mark.parametrize("name", SUCCESSORS + ("SMCDE",))
def test_error_law_with_the_prediction_filter_matches_the_runs(name):
    r = fl.run_scenario("fig5", controller=name, x0_q0=0.0, t_final=3.0)
    measured = r.metrics(window=(1.0, 3.0))["est_error_rms"]
    law = float(fl.estimation_error_law(0.5, 2 * math.pi * 4.15, 1e-3, estimator=name)["total"])
    assert measured == pytest.approx(law, rel=0.03)


@pytest.mark.parametrize("name", ["DOB", "ESO"])
def test_deadbeat_limit_is_smcde_of_order_zero(models, name):
    cm, p1, _ = models
    d = fl.sine_disturbance(0.5, 4.15)
    fast = fl.simulate(p1, fl.CONTROLLERS[name](cm, boundary=0.05, bandwidth=1e6), 1.0, [0.1, 0, 0, 0], d)
    smcde0 = fl.simulate(p1, fl.SMCDE(cm, boundary=0.05, taylor_order=0), 1.0, [0.1, 0, 0, 0], d)
    assert np.max(np.abs(fast.d_est_k[3:] - smcde0.d_est_k[3:])) < 1e-9


def test_ude_is_a_dob_with_the_forward_euler_pole(models):
    cm, p1, _ = models
    d = fl.sine_disturbance(0.5, 10.0)
    wq = 300.0
    wf = (1 - math.exp(-wq * 1e-3)) / 1e-3                 # 1 - wf delta = exp(-wq delta)
    a = fl.simulate(p1, fl.DOB(cm, boundary=0.05, bandwidth=wq), 1.0, [0.1, 0, 0, 0], d)
    b = fl.simulate(p1, fl.UDE(cm, boundary=0.05, bandwidth=wf), 1.0, [0.1, 0, 0, 0], d)
    assert np.max(np.abs(a.d_est_k - b.d_est_k)) < 1e-12


def test_successors_refuse_bad_knobs(models):
    cm, _, _ = models
    for name in SUCCESSORS:
        with pytest.raises(fl.ControllerError, match="bandwidth"):
            fl.CONTROLLERS[name](cm, bandwidth=-1.0)
    with pytest.raises(fl.ControllerError, match=r"\(0, 1000\) rad/s"):
        fl.UDE(cm, bandwidth=1500.0)
    with pytest.raises(fl.ScenarioError, match="estimator_bandwidth"):
        fl.get_scenario("fig5", controller="ESO", estimator_bandwidth=math.nan)
    with pytest.raises(fl.ControllerError, match="estimator must be one of"):
        prediction_filter("KALMAN", 1.0, 1e-3)


def test_scenario_knob_reaches_the_controller():
    plant, ctl, _, _ = fl.get_scenario("fig5", controller="ESO", estimator_bandwidth=123.0).build()
    assert isinstance(ctl, fl.ESO) and ctl.bandwidth == 123.0 and "omega_o = 123" in ctl.describe()


# ------------------------------------------------------------------ the loop's eigenvalues
def test_loop_matrix_of_smc_contains_the_analytic_closed_loop(models):
    cm, _, _ = models
    ctl = fl.SMC(cm, boundary=0.05)
    Phi, Gam = fl.simulator.zoh(cm.A, cm.B, ctl.delta)
    K = ctl.surface.equivalent_control_gains(cm) - ctl.k / ctl.boundary * ctl.surface.vector   # u = K x in the layer
    analytic = np.sort_complex(np.linalg.eigvals(Phi + np.outer(Gam, K)))
    ev = fl.loop_eigenvalues(cm, ctl)
    big = np.sort_complex(ev[np.abs(ev) > 1e-6])
    np.testing.assert_allclose(big, analytic, atol=1e-7)


def test_dominant_eigenvalue_predicts_the_growth_of_a_run(models):
    """Difference velocities on the one-mode plant: the linear loop's rho gives the growth of a
    small initial error, period by period (boundary layer and no quantisation: linear)."""
    cm, p1, _ = models
    spec = fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None)
    ctl = fl.SMCDE(cm, boundary=0.05)
    dom = fl.dominant_eigenvalue(p1, ctl, fl.SensorChain(p1, cm, spec, 1e-3, velocity="difference"))
    assert dom["rho"] > 1.2
    chain = fl.SensorChain(p1, cm, spec, 1e-3, velocity="difference")
    r = fl.simulate(p1, ctl, 0.08, [1e-15, 0, 0, 0], None, measure=chain, substeps=1)
    u = np.abs(r.u_k)
    k0, k1 = 30, 70                     # the fastest mode dominates, |s| still far inside the layer
    measured = (u[k1 - 5:k1 + 5].max() / u[k0 - 5:k0 + 5].max()) ** (1 / (k1 - k0))
    assert measured == pytest.approx(dom["rho"], rel=0.03)


def fast_loop_roots(r, kappa, order):
    """The estimator's own loop at the sampling rate (notebook 07b, 7.3): with g_p = r g and
    eps = r - 1 the averages are a_k = eps u_{k-1} + slow terms, the layer adds kappa r u_{k-1}
    to (k / Phi) s per period (kappa = k g delta / Phi), and u_k = -(k / Phi) s_k - d_est_k."""
    e = r - 1
    poly = [1, -(1 - kappa * r - e), -e] if order == 0 else [1, -(1 - kappa * r - 2 * e), -3 * e, e]
    return np.roots(poly)


@pytest.mark.parametrize("order,factor", [(1, 0.75), (1, 0.70), (0, 0.60)])
def test_inertia_error_destabilises_the_estimator_loop_as_its_closed_form_says(models, order, factor):
    cm, _, _ = models
    ctl = fl.SMCDE(cm, boundary=0.05, taylor_order=order)
    dom = fl.dominant_eigenvalue(fl.perturbed_model(cm, inertia=factor), ctl)
    kappa = ctl.k / ctl.boundary * ctl.g * ctl.delta
    assert dom["rho"] > 1 and dom["hz"] == pytest.approx(500.0, abs=1.0)   # at Nyquist
    assert dom["rho"] == pytest.approx(max(abs(fast_loop_roots(1 / factor, kappa, order))), rel=0.01)


def test_small_inertia_errors_keep_the_loop_stable(models):
    cm, _, _ = models
    for factor in (0.9, 1.1, 1.25):
        assert fl.dominant_eigenvalue(fl.perturbed_model(cm, inertia=factor),
                                      fl.SMCDE(cm, boundary=0.05))["rho"] <= 1 + 1e-9


def test_loop_matrix_leaves_the_objects_it_linearises_as_they_were(models):
    cm, _, p3 = models
    spec = fl.SensorSpec.rig()
    chain, ctl = fl.RigObserver(p3, cm, spec, 1e-3), fl.SMCDE(cm, boundary=0.05)
    before = fl.simulate(p3, ctl, 0.5, None, fl.sine_disturbance(0.5, 4.15), measure=chain).u_k
    fl.loop_matrix(p3, ctl, chain)
    assert chain.resolution == 2 * math.pi / spec.encoder_counts     # quantisation still on
    after = fl.simulate(p3, ctl, 0.5, None, fl.sine_disturbance(0.5, 4.15), measure=chain).u_k
    np.testing.assert_array_equal(before, after)


def test_loop_matrix_needs_declared_memory(models):
    cm, _, _ = models

    class Bare(fl.SMC):
        memory = None

    with pytest.raises(fl.LoopError, match="memory"):
        fl.loop_matrix(cm, Bare(cm, boundary=0.05))


# ------------------------------------------------------------------ sensors, model error
def test_rig_preset_from_its_hardware_numbers():
    spec = fl.SensorSpec.rig(encoder_lines=2048, adc_bits=12, strain_full_scale=1e-4)
    assert spec.encoder_counts == 8192
    assert spec.strain_noise == pytest.approx(2e-4 / 4096)
    assert fl.SensorSpec.rig(noise_factor=10).strain_noise == pytest.approx(10 * fl.SensorSpec.rig().strain_noise)
    for kw, word in (({"adc_bits": 4}, "adc_bits"), ({"encoder_lines": 0}, "encoder_lines"),
                     ({"strain_full_scale": -1}, "strain_full_scale"), ({"noise_factor": -1}, "noise_factor")):
        with pytest.raises(fl.SensorError, match=word):
            fl.SensorSpec.rig(**kw)


def test_rig_loop_is_stable_and_meets_its_target(models):
    """The realistic loop's target on the paper's Fig. 5 settings: SMCDE with the rig's sensors
    within 2x of ideal full-state SMCDE and below SMC with the same sensors."""
    cm, _, p3 = models
    x0 = np.zeros(8); x0[0] = 0.1
    d = fl.sine_disturbance(0.5, 4.15)
    spec = fl.SensorSpec.rig()
    vib = {}
    for name in ("SMC", "SMCDE"):
        ctl = fl.CONTROLLERS[name](cm, boundary=0.05)
        assert fl.dominant_eigenvalue(p3, ctl, fl.RigObserver(p3, cm, spec, 1e-3))["rho"] < 1
        vib[name] = fl.simulate_with_sensors(p3, cm, ctl, spec, 5.0, x0, d, velocity="rig") \
            .metrics(window=(3, 5))["vibration_rms"]
    ideal = fl.simulate(p3, fl.SMCDE(cm, boundary=0.05), 5.0, x0, d).metrics(window=(3, 5))["vibration_rms"]
    assert vib["SMCDE"] < 2 * ideal and vib["SMCDE"] < vib["SMC"]


def test_rig_observer_refuses_bad_settings(models):
    cm, _, p3 = models
    with pytest.raises(fl.SensorError, match="design_modes"):
        fl.RigObserver(p3, cm, fl.SensorSpec.rig(), 1e-3, design_modes=4)
    with pytest.raises(fl.SensorError, match="disturbance_intensity"):
        fl.RigObserver(p3, cm, fl.SensorSpec.rig(), 1e-3, disturbance_intensity=0.0)


def test_perturbed_model(models):
    cm, _, p3 = models
    same = fl.perturbed_model(p3)
    np.testing.assert_array_equal(same.A, p3.A)
    np.testing.assert_array_equal(same.B, p3.B)
    pm = fl.perturbed_model(p3, omega1=1.1, inertia=0.9, slope1=1.25)
    poles = np.abs(np.linalg.eigvals(pm.A))              # |pole| = omega_i of each mode
    assert np.min(np.abs(poles - 1.1 * p3.omega[0])) < 1e-9 * p3.omega[0]
    assert np.min(np.abs(poles - p3.omega[1])) < 1e-9 * p3.omega[1]
    assert pm.total_inertia == pytest.approx(0.9 * p3.total_inertia)
    assert pm.B[3, 0] == pytest.approx(1.25 * p3.slope_at_hub[0] / (0.9 * p3.total_inertia))
    assert pm.B[5, 0] == pytest.approx(p3.slope_at_hub[1] / (0.9 * p3.total_inertia))
    assert pm.C[1, 2] == pytest.approx(1.25 * p3.C[1, 2])
    with pytest.raises(fl.ParameterError, match="inertia"):
        fl.perturbed_model(p3, inertia=0.0)


def test_damped_surface_places_its_poles(models):
    cm, _, _ = models
    p = fl.damped_surface(cm, zeta=0.6, rigid_pole=-1.5).sliding_poles(cm)   # eigenvalues: a second method
    pair = p[np.abs(p.imag) > 0]
    wn = np.abs(fl.SlidingSurface(0.8931).sliding_poles(cm)).max()
    assert np.min(np.abs(p + 1.5)) < 1e-6
    np.testing.assert_allclose(-pair.real / np.abs(pair), 0.6, rtol=1e-6)
    np.testing.assert_allclose(np.abs(pair), wn, rtol=1e-6)
    with pytest.raises(fl.ControllerError, match="zeta"):
        fl.damped_surface(cm, zeta=1.2)
