"""The sampled-data simulator against an independent integration, and its error handling."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import flexarm_lib as fl


@pytest.fixture(scope="module")
def setup(calibrated):
    plant = fl.arm_model(calibrated, 3)
    cm = fl.control_model(calibrated)
    x0 = np.zeros(plant.n_states)
    x0[0], x0[2] = 0.1, 0.002
    return plant, cm, x0


def mixed_disturbance():
    ramp = lambda t: 0.1 * np.cos(3.0 * t) * t
    return (fl.sine_disturbance(0.3, 4.15, phase=0.4) + fl.step_disturbance(-0.2, 0.12345)
            + fl.as_disturbance(ramp))


def reference_run(plant, controller, t_final, x0, dist, substeps):
    """Held torque, each period integrated by solve_ivp at tight tolerance."""
    controller.reset()
    N = int(round(t_final / controller.delta))
    x = x0.copy()
    xs, fine = [x.copy()], []
    for k in range(N):
        u = controller.step(x[:4])
        T = k * controller.delta
        t_eval = T + np.arange(substeps) * controller.delta / substeps
        # split at the step so the integrator never crosses the discontinuity
        edges = sorted({T, T + controller.delta} | {t0 for _, t0 in dist.steps if T < t0 < T + controller.delta})
        seg_fine = []
        for a, b in zip(edges[:-1], edges[1:]):
            te = t_eval[(t_eval >= a) & (t_eval < b)]
            sol = solve_ivp(lambda t, y, u=u: plant.A @ y + plant.B[:, 0] * (u + dist(t)), (a, b), x,
                            method="DOP853", rtol=1e-12, atol=1e-14, t_eval=te if te.size else None,
                            dense_output=False)
            if te.size:
                seg_fine.append(sol.y.T[: te.size] if sol.t.size == te.size else sol.y.T)
            x = sol.y[:, -1] if not te.size or sol.t[-1] == b else solve_ivp(
                lambda t, y, u=u: plant.A @ y + plant.B[:, 0] * (u + dist(t)), (sol.t[-1], b), sol.y[:, -1],
                method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
        fine.append(np.vstack(seg_fine))
        xs.append(x.copy())
    return np.array(xs), np.vstack(fine)


def test_exact_between_samples_against_solve_ivp(setup):
    plant, cm, x0 = setup
    dist = mixed_disturbance()
    ctl = fl.SMCDE(cm, boundary=0.05, taylor_order=2)
    r = fl.simulate(plant, ctl, 0.25, x0, dist, substeps=5)
    xs, fine = reference_run(plant, fl.SMCDE(cm, boundary=0.05, taylor_order=2), 0.25, x0, dist, 5)
    scale = np.abs(xs).max(axis=0) + 1e-12
    assert np.max(np.abs(r.x_k - xs) / scale) < 1e-8
    assert np.max(np.abs(r.x[:-1] - fine) / scale) < 1e-8


def test_decoupled_loop_equals_general_loop(setup):
    plant, cm, x0 = setup
    dist = mixed_disturbance()
    fast = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 0.5, x0, dist)
    general = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 0.5, x0, dist,
                          measure=lambda k, x, u_applied: x[:4])
    np.testing.assert_allclose(fast.x, general.x, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(fast.u, general.u, rtol=1e-10, atol=1e-13)


def test_free_rigid_motion_closed_form(calibrated):
    """Zero gains and no flexible excitation: the rigid mode under a held constant torque
    follows q0 = q0(0) + q0'(0) t + u t^2 / (2 I_t) exactly."""
    plant = fl.arm_model(calibrated, 2)

    class Constant(fl.SMC):
        def step(self, x):
            self.s = 0.0
            return 0.01

    ctl = Constant(fl.control_model(calibrated), k=0.0)
    x0 = np.zeros(plant.n_states)
    x0[1] = 0.2
    r = fl.simulate(plant, ctl, 1.0, x0)
    It = calibrated.total_inertia
    np.testing.assert_allclose(r.x[:, 0], 0.2 * r.t + 0.01 * r.t**2 / (2 * It), rtol=1e-10, atol=1e-14)


def test_smc_sign_keeps_s_in_the_discrete_band(calibrated):
    """With sgn and k > |d| the surface is reached and s then stays within a few g (k + |d|) delta."""
    cm = fl.control_model(calibrated)
    ctl = fl.SMC(cm, k=0.45)
    r = fl.simulate(cm, ctl, 3.0, np.array([0.1, 0, 0, 0]), fl.sine_disturbance(0.2, 4.15))
    g = ctl.g
    band = g * (0.45 + 0.2) * ctl.delta
    after = r.t >= 1.0
    assert np.max(np.abs(r.s[after])) < 1.5 * band
    assert np.max(np.abs(r.s[after])) > 0.1 * band          # and it does chatter


def test_result_arrays_are_consistent(setup):
    plant, cm, x0 = setup
    r = fl.simulate(plant, fl.SMCDE(cm, boundary=0.05), 0.1, x0, fl.sine_disturbance(0.5, 10), substeps=4)
    N = 100
    assert r.t.shape == (4 * N + 1,) and r.x.shape == (4 * N + 1, 8)
    assert r.t_k.shape == (N,) and r.x_k.shape == (N + 1, 8)
    np.testing.assert_allclose(r.x[::4], r.x_k, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.tip, r.x @ plant.C[0], rtol=1e-14)
    np.testing.assert_allclose(r.u[:-1:4], r.u_k)
    np.testing.assert_allclose(r.d, 0.5 * np.sin(2 * np.pi * 10 * r.t), atol=1e-15)


@pytest.mark.parametrize("kwargs,match", [
    ({"t_final": 0.0}, "t_final"), ({"t_final": float("nan")}, "t_final"),
    ({"t_final": "long"}, "t_final"), ({"t_final": 0.0005}, "delta"),
    ({"x0": np.zeros(3)}, "x0 must have 8"), ({"x0": np.full(8, np.nan)}, "x0"),
    ({"substeps": 0}, "substeps"), ({"torque_limit": -1.0}, "torque_limit"),
])
def test_bad_simulation_input(setup, kwargs, match):
    plant, cm, x0 = setup
    args = {"t_final": 0.1, "x0": x0}
    args.update(kwargs)
    with pytest.raises(fl.SimulationError, match=match):
        fl.simulate(plant, fl.SMC(cm), **args)


def test_divergence_is_reported(calibrated):
    """A surface with c1 < 0 has an unstable sliding pole: the run must say so, not return NaN."""
    cm = fl.control_model(calibrated)
    ctl = fl.SMC(cm, c=[-2.0, 1.0, 1.0, 1.0], k=0.45, boundary=0.05)
    assert np.any(ctl.surface.sliding_poles(cm).real > 0)
    with pytest.raises(fl.SimulationError, match="diverged"):
        fl.simulate(cm, ctl, 60.0, np.array([0.1, 0, 0, 0]))


def test_bad_disturbances():
    with pytest.raises(fl.DisturbanceError, match="frequency_hz"):
        fl.sine_disturbance(0.2, -1.0)
    with pytest.raises(fl.DisturbanceError, match="amplitude"):
        fl.sine_disturbance(float("inf"), 1.0)
    with pytest.raises(fl.DisturbanceError, match="t_start"):
        fl.step_disturbance(0.2, -1.0)
    with pytest.raises(fl.DisturbanceError):
        fl.as_disturbance(3.0)


def test_metrics_on_known_signals():
    from flexarm_lib.metrics import rms, settling_time, total_variation
    t = np.linspace(0, 1, 1001)
    assert rms(np.sin(2 * np.pi * 5 * t[:-1])) == pytest.approx(1 / math.sqrt(2), rel=1e-6)
    y = np.exp(-5 * t)
    assert settling_time(t, y, 0.01) == pytest.approx(math.log(100) / 5, abs=1e-3)
    assert math.isnan(settling_time(t, np.ones_like(t), 0.5))
    assert total_variation([0, 1, -1, 2]) == 6.0


def test_divergence_recorded_as_nan_is_the_run_up_to_there(calibrated):
    """Issue 22 item 2: on_divergence="nan" stops the loop at the diverging period and returns
    NaN from there on; the samples before it are those of a run that ends just before (a second
    run), and one more exact period from the last finite sample leaves the divergence limit."""
    cm = fl.control_model(calibrated)
    make = lambda: fl.SMC(cm, c=[-2.0, 1.0, 1.0, 1.0], k=0.45, boundary=0.05)
    x0 = np.array([0.1, 0, 0, 0])
    r = fl.simulate(cm, make(), 60.0, x0, on_divergence="nan", substeps=1)
    assert r.diverged_at is not None and 0 < r.diverged_at < 60.0
    m = int(round(r.diverged_at / r.delta)) - 1            # the sample whose period diverged
    assert np.all(np.isfinite(r.u_k[:m + 1])) and np.all(np.isnan(r.u_k[m + 1:]))
    assert np.all(np.isfinite(r.x_k[:m + 1])) and np.all(np.isnan(r.x_k[m + 1:]))
    before = fl.simulate(cm, make(), m * r.delta, x0, substeps=1)
    np.testing.assert_array_equal(r.u_k[:m], before.u_k)
    np.testing.assert_array_equal(r.x_k[:m + 1], before.x_k)
    Phi, Gam = fl.simulator.zoh(cm.A, cm.B, r.delta)
    assert np.max(np.abs(Phi @ r.x_k[m] + Gam * r.u_k[m])) >= fl.simulator.DIVERGENCE_LIMIT
    # the general loop (a measure function) finds the same period
    general = fl.simulate(cm, make(), 60.0, x0, on_divergence="nan", substeps=1,
                          measure=lambda k, x, u: (x[0], x[1], x[2], x[3]))
    assert general.diverged_at == r.diverged_at
    np.testing.assert_allclose(general.u_k[:m + 1], r.u_k[:m + 1], rtol=1e-9, atol=1e-12)
    with pytest.raises(fl.SimulationError, match="on_divergence must be 'raise' or 'nan'"):
        fl.simulate(cm, make(), 1.0, x0, on_divergence="ignore")


def test_a_run_that_does_not_diverge_has_no_divergence_time(calibrated):
    cm = fl.control_model(calibrated)
    r = fl.simulate(cm, fl.SMCDE(cm, boundary=0.05), 0.5, np.array([0.1, 0, 0, 0]),
                    on_divergence="nan")
    assert r.diverged_at is None and np.all(np.isfinite(r.x_k))


def test_the_torque_clip_is_written_once():
    """The one clip of every runner: floats and arrays over cases, per-case limits."""
    from flexarm_lib.closedloop import clip_torque
    assert clip_torque(2.0, 1.5) == 1.5 and clip_torque(-2.0, 1.5) == -1.5
    u = 0.7
    assert clip_torque(u, 1.0) is u                     # unchanged: the loop calls no applied()
    np.testing.assert_array_equal(clip_torque(np.array([-3.0, 0.2, 3.0]), np.array([1.0, 1.0, np.inf])),
                                  [-1.0, 0.2, 3.0])
    import ast
    import pathlib
    lib = pathlib.Path(fl.__file__).parent
    for module in ("simulator", "batch", "loop", "sensors"):
        src = (lib / f"{module}.py").read_text()
        assert "np.clip(u" not in src and "copysign(lim" not in src, module
        assert "closed_loop(" in src or module == "sensors", module
        ast.parse(src)
