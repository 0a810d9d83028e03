"""Past the paper: designed surfaces, SMCPE, the step guard, sensors and spillover."""
import numpy as np
import pytest

import flexarm_lib as fl


@pytest.fixture(scope="module")
def cm(calibrated):
    return fl.control_model(calibrated)


@pytest.mark.parametrize("poles", [[-2.0, -10.5 + 10.7j, -10.5 - 10.7j], [-1.0, -3.0, -20.0],
                                   [-5.0, -1.0 + 15.0j, -1.0 - 15.0j]])
def test_design_surface_places_the_sliding_poles(cm, poles):
    surf = fl.design_surface(cm, poles)
    assert surf.c[1] == pytest.approx(0.8931)
    # checked through the transmission zeros, a computation design_surface does not use
    import control as ct
    zeros = ct.ss(cm.A, cm.B, surf.vector[None, :], 0).zeros()
    np.testing.assert_allclose(np.poly(zeros).real, np.poly(poles).real, rtol=1e-8)


def test_design_surface_rejects_bad_poles(cm):
    with pytest.raises(fl.ControllerError, match="three"):
        fl.design_surface(cm, [-1.0, -2.0])
    with pytest.raises(fl.ControllerError, match="left half-plane"):
        fl.design_surface(cm, [1.0, -2.0, -3.0])
    with pytest.raises(fl.ControllerError, match="conjugate"):
        fl.design_surface(cm, [-1.0, -2.0 + 1j, -2.0 + 2j])


def test_smcpe_recovers_a_constant_disturbance_exactly(calibrated):
    """c3 = c4 = 0: the backward difference of x2 over a held period is the exact mean
    acceleration (u + d) / I_t, so the perturbation estimate is d itself."""
    cm = fl.control_model(calibrated)
    ctl = fl.SMCPE(cm, c=[1.0, 1.0, 0.0, 0.0], k=0.2, boundary=0.05)
    r = fl.simulate(cm, ctl, 0.3, np.array([0.05, 0, 0.001, 0]), fl.step_disturbance(0.3, 0.0))
    np.testing.assert_allclose(r.d_est_k[1:], 0.3, atol=1e-12)


def test_jump_guard_stops_the_overshoot(calibrated):
    cm = fl.control_model(calibrated)
    step = fl.step_disturbance(0.3, 0.5005)                # inside a period
    peaks = {}
    for guard in (None, 0.05):
        ctl = fl.SMCDE(cm, boundary=0.05, taylor_order=2, jump_threshold=guard)
        r = fl.simulate(cm, ctl, 1.0, np.zeros(4), step)
        peaks[guard] = r.d_est_k.max()
    assert peaks[None] > 1.5 * 0.3                           # order 2 extrapolates the jump
    assert peaks[0.05] <= 0.3 * (1 + 1e-3)                   # the guard holds it at the step


def test_encoder_quantises_and_noise_is_reproducible(calibrated):
    plant, cm = fl.arm_model(calibrated, 2), fl.control_model(calibrated)
    spec = fl.SensorSpec(encoder_counts=4096, strain_noise=1e-7, seed=3)
    chain = fl.SensorChain(plant, cm, spec, 1e-3, velocity="difference")
    x = np.array([0.1234, 0, 1e-3, 0, 2e-4, 0])
    angle, _ = chain.read(x)
    res = 2 * np.pi / 4096
    assert angle / res == pytest.approx(round(angle / res), abs=1e-9)
    assert abs(angle - plant.C[1] @ x) <= res / 2 + 1e-15
    chain.reset()
    a = [chain(k, x) for k in range(5)]
    chain.reset()
    b = [chain(k, x) for k in range(5)]
    assert a == b


def test_strain_row_is_the_curvature(calibrated):
    plant, cm = fl.arm_model(calibrated, 3), fl.control_model(calibrated)
    chain = fl.SensorChain(plant, cm, fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None), 1e-3,
                           velocity="difference")
    xs, h = 0.02, calibrated.thickness
    # second difference of the shapes themselves, an independent curvature
    e = 1e-4
    phi = plant.modes.shape(np.array([xs - e, xs, xs + e]))
    curv = (phi[:, 0] - 2 * phi[:, 1] + phi[:, 2]) / e**2
    np.testing.assert_allclose(chain.row_strain[2::2], -(h / 2) * curv, rtol=1e-5)


def test_ideal_sensors_rebuild_the_one_mode_state(calibrated):
    cm = fl.control_model(calibrated)
    plant = fl.arm_model(calibrated, 1)
    chain = fl.SensorChain(plant, cm, fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None), 1e-3,
                           velocity="difference")
    x = np.array([0.05, 0.3, 2e-3, -0.1])
    q0, _, q1, _ = chain(0, x)
    assert q0 == pytest.approx(0.05, rel=1e-12) and q1 == pytest.approx(2e-3, rel=1e-12)


def test_sensor_settings_are_checked(calibrated):
    with pytest.raises(fl.SensorError, match="strain_noise"):
        fl.SensorSpec(strain_noise=-1.0)
    with pytest.raises(fl.SensorError, match="filter_cutoff_hz"):
        fl.SensorSpec(filter_cutoff_hz=0.0)
    plant, cm = fl.arm_model(calibrated, 1), fl.control_model(calibrated)
    with pytest.raises(fl.SensorError, match="strain_location"):
        fl.SensorChain(plant, cm, fl.SensorSpec(strain_location=0.6), 1e-3, velocity="difference")
    with pytest.raises(fl.SensorError, match="velocity"):
        fl.SensorChain(plant, cm, fl.SensorSpec(), 1e-3, velocity="guess")


def test_observer_predicts_with_the_torque_simulate_passes(calibrated):
    """The chain reads nothing from the controller: the same samples and torques give the
    same estimates whichever controller (or none) is running."""
    plant, cm = fl.arm_model(calibrated, 1), fl.control_model(calibrated)
    spec = fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None)
    a, b = (fl.SensorChain(plant, cm, spec, 1e-3) for _ in range(2))
    x = np.array([0.1, 0.0, 0.0, 0.0])
    a(0, x), b(0, x)
    est_a, est_b_other = a(1, x, 0.3), b(1, x, -0.3)
    assert est_a != est_b_other                       # the torque passed is what it uses
    c = fl.SensorChain(plant, cm, spec, 1e-3)
    c(0, x)
    assert c(1, x, 0.3) == est_a


def test_torque_limit_is_respected(calibrated):
    cm, plant = fl.control_model(calibrated), fl.arm_model(calibrated, 3)
    x0 = np.zeros(8)
    x0[0] = 0.1
    r = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 1.0, x0, fl.sine_disturbance(0.5, 4.15),
                    torque_limit=0.4)
    assert np.max(np.abs(r.u_k)) <= 0.4 + 1e-15


def test_modal_rms_sums_to_the_vibration(calibrated):
    plant = fl.arm_model(calibrated, 3)
    r = fl.run_scenario("fig5", substeps=4)
    parts = fl.modal_rms(r, plant)
    assert np.sqrt(np.mean(r.vibration**2)) <= np.sum(parts) + 1e-12      # triangle inequality
    assert parts[0] > 10 * parts[1] > 0


def test_animation_positions_match_the_tip_output(calibrated):
    """At true scale and small angles the drawn tip is the model's tip output y_t."""
    plant = fl.arm_model(calibrated, 3)
    r = fl.run_scenario("fig5", substeps=2, t_final=1.0)
    times = np.array([0.0, 0.3, 0.77])
    X, Y = fl.arm_positions(r, plant, times, n_points=11, exaggerate=1.0)
    idx = np.searchsorted(r.t, times)
    np.testing.assert_allclose(Y[:, -1], r.tip[idx], rtol=0.01)          # sin(q0) ~ q0 at 0.1 rad
    np.testing.assert_allclose(np.hypot(X[:, 0], Y[:, 0]), 0.0, atol=1e-15)   # the hub stays put


def test_animation_html_is_self_contained_and_small(calibrated):
    plant = fl.arm_model(calibrated, 3)
    runs = {"SMC": fl.run_scenario("fig5", controller="SMC", substeps=2, t_final=2.0),
            "SMCDE": fl.run_scenario("fig5", substeps=2, t_final=2.0)}
    html = fl.arm_animation_html(runs, plant, fps=20)
    assert "<canvas" in html and "<script>" in html and "SMCDE" in html
    assert html.count('"label"') == 2
    assert len(html) < 100_000
    assert html == fl.arm_animation_html(runs, plant, fps=20)             # deterministic


def test_observer_keeps_smcde_working_where_differences_do_not(calibrated):
    """The finding of notebook 06, section 6.3, on the one-mode plant with perfect sensors."""
    cm, plant = fl.control_model(calibrated), fl.arm_model(calibrated, 1)
    spec = fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None)
    x0 = np.array([0.1, 0, 0, 0])
    d = fl.sine_disturbance(0.5, 4.15)
    exact = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 2.0, x0, d).metrics(window=(1, 2))
    obs = fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), spec, 2.0, x0, d,
                                   disturbance_intensity=10.0).metrics(window=(1, 2))   # N^2 m^2/s
    assert obs["est_error_rms"] < 2 * exact["est_error_rms"]
    with pytest.raises(fl.SimulationError, match="diverged"):
        fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), spec, 2.0, x0, d,
                                 velocity="difference")


def test_the_rig_spec_gives_the_loop_that_works_by_default():
    """Issue 22 item 4: simulate_with_sensors(..., SensorSpec.rig(), ...), the obvious call for
    the rig's loop, diverged (the default was the one-mode observer); it is the RigObserver's
    loop now, the same run as velocity="rig" given explicitly."""
    p = fl.load_parameters("table1_calibrated")
    plant, cm = fl.arm_model(p, 3), fl.control_model(p)
    x0 = np.zeros(plant.n_states)
    x0[0] = 0.1
    d = fl.sine_disturbance(0.5, 4.15)
    rig = fl.SensorSpec.rig()
    assert rig.velocity == "rig" and fl.SensorSpec().velocity == "observer"
    obvious = fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), rig, 2.0, x0, d)
    explicit = fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), rig, 2.0, x0, d,
                                        velocity="rig")
    np.testing.assert_array_equal(obvious.u_k, explicit.u_k)
    with pytest.raises(fl.SimulationError, match="diverged"):
        fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), rig, 5.0, x0, d,
                                 velocity="observer")                  # diverges at 2.1 s


def test_both_observers_take_the_process_noise_per_second():
    """One unit, N^2 m^2/s: the one-mode observer's process noise is q_d delta Gamma Gamma' (the
    variance per sample of white torque noise of intensity q_d through the hold), as the
    RigObserver's is q_d delta on its disturbance state; it was q_d Gamma Gamma' (per sample)."""
    p = fl.load_parameters("table1_calibrated")
    plant, cm = fl.arm_model(p, 1), fl.control_model(p)
    spec = fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=None, strain_noise=1e-8)
    gain = lambda q, delta: fl.SensorChain(plant, cm, spec, delta, disturbance_intensity=q).obs[3]
    # the steady-state Kalman gain depends on Q only: q_d = 0.2 N^2 m^2/s at 0.5 ms is the same
    # per-sample variance as 0.1 at 1 ms only in the per-second unit; check it on the gain's
    # own definition, a Kalman filter designed by hand with Q = q_d delta Gamma Gamma'
    from flexarm_lib.sensors import _kalman_gain
    for q, delta in ((0.1, 1e-3), (10.0, 2e-3)):
        chain = fl.SensorChain(plant, cm, spec, delta, disturbance_intensity=q)
        Phi, Gam, C, M = chain.obs
        R = np.diag([max(chain.resolution**2 / 12, 1e-14) + chain.slope1**2 * (1e-8 / chain.strain_per_q1) ** 2,
                     (1e-8 / chain.strain_per_q1) ** 2])
        Q = q * delta * np.outer(Gam, Gam) + 1e-14 * np.eye(4)
        np.testing.assert_allclose(M, _kalman_gain(Phi, C, Q, R), rtol=1e-9)
    assert not np.allclose(gain(0.1, 1e-3), gain(10.0, 1e-3))          # q_d matters
