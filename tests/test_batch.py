"""The batch runner equals single runs case by case, for every controller and disturbance kind;
the exosystem parts integrate exactly; what cannot be batched is refused, never run as another."""
import math

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.disturbances import period_integrals

T_FINAL, WINDOW = 1.2, (0.4, 1.2)


def single_metrics(**settings):
    """The metrics of one case from simulate() at the sample instants (substeps=1)."""
    sc = fl.get_scenario("fig5", t_final=T_FINAL, window=WINDOW, **settings)
    plant, ctl, x0, dist = sc.build()
    r = fl.simulate(plant, ctl, sc.t_final, x0, dist, substeps=1, torque_limit=sc.torque_limit)
    t0, t1 = sc.window
    mk = (r.t_k >= t0) & (r.t_k < t1)
    xk = r.x_k[:-1]
    vib = (xk @ plant.C[0] - plant.params.length * xk[:, 0])[mk]
    e = (r.d_k - r.d_est_k)[mk]
    u = r.u_k[mk]
    over = np.max(np.maximum(np.sign(r.d_k[mk]) * (r.d_est_k[mk] - r.d_k[mk]), 0.0))   # written out
    return {"vibration_samples_rms": np.sqrt(np.mean(vib**2)), "u_rms": np.sqrt(np.mean(u**2)),
            "est_error_samples_rms": np.sqrt(np.mean(e**2)),
            "s_samples_rms": np.sqrt(np.mean(r.s_k[mk] ** 2)),
            "chattering": np.sum(np.abs(np.diff(u))) / (mk.sum() * sc.delta),
            "vibration_peak": np.max(np.abs(vib)), "est_overshoot": over}


def assert_case_equal(res, index, single):
    for name, expected in single.items():
        got = res[name][index]
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-12), name


CASES = [
    ("SMC", {}),
    ("SMCDE", {"taylor_order": 0}),
    ("SMCDE", {"taylor_order": 1}),
    ("SMCDE", {"taylor_order": 2}),
    ("SMCDE", {"taylor_order": 3}),
    ("SMCDE", {"taylor_order": 2, "derivatives": "backward"}),
    ("SMCDE", {"taylor_order": 3, "derivatives": "backward"}),
    ("SMCDE", {"taylor_order": 2, "jump_threshold": 0.05}),
    ("SMCDE", {"taylor_order": 1, "torque_limit": 0.6}),
    ("SMCDE", {"taylor_order": 1, "boundary": None}),
    ("SMCPE", {}),
    ("SMCPE", {"torque_limit": 0.6}),
    ("DOB", {}),
    ("ESO", {"estimator_bandwidth": 150.0}),
    ("UDE", {"torque_limit": 0.6}),
]
DISTURBANCES = {
    "sine": {"kind": "sine", "amplitude": 0.5, "frequency_hz": 4.15},
    "step inside a period": {"kind": "step", "amplitude": 0.3, "t_start": 0.60037},
    "step on a sample": {"kind": "step", "amplitude": 0.3, "t_start": 0.6},
    "constant": {"kind": "constant", "amplitude": -0.2},
    "sum": [{"kind": "sine", "amplitude": 0.3, "frequency_hz": 10.0, "phase": 0.4},
            {"kind": "step", "amplitude": 0.2, "t_start": 0.5003}],
}


@pytest.mark.parametrize("controller,settings", CASES, ids=[f"{c}-{s}" for c, s in CASES])
@pytest.mark.parametrize("kind", list(DISTURBANCES))
def test_batch_equals_single_runs(controller, settings, kind):
    dist = DISTURBANCES[kind]
    deltas = [0.7e-3, 2e-3]
    res = fl.run_batch("fig5", {"delta": deltas}, controller=controller, disturbance=dist,
                       t_final=T_FINAL, window=WINDOW, **settings)
    assert not res.diverged.any()
    for i, d in enumerate(deltas):
        assert_case_equal(res, (i,), single_metrics(controller=controller, disturbance=dist,
                                                    delta=d, **settings))


def test_mixed_axes_equal_single_runs():
    """Axes over structure (controller, order, guard) and numbers (k, step time) in one grid."""
    step = {"kind": "step", "amplitude": 0.3, "t_start": 0.6}
    grid = {"controller": ["SMC", "SMCDE", "SMCPE"], "taylor_order": [0, 2],
            "jump_threshold": [None, 0.05], "t_start": [0.6, 0.60041], "k": [0.3, 0.45]}
    res = fl.run_batch("fig5", grid, disturbance=step, t_final=T_FINAL, window=WINDOW)
    assert res.shape == (3, 2, 2, 2, 2)
    rng = np.random.default_rng(3)
    for _ in range(8):
        idx = tuple(int(rng.integers(n)) for n in res.shape)
        point = {name: vals[i] for (name, vals), i in zip(res.axes.items(), idx)}
        t_start = point.pop("t_start")
        # the single run of the case's controller, told only the settings it declares (SMC
        # and SMCPE repeat along taylor_order and jump_threshold, which they do not read)
        declared = fl.settings.setting_names(fl.CONTROLLERS[point["controller"]].Settings)
        point = {k: v for k, v in point.items() if k == "controller" or k in declared}
        expected = single_metrics(disturbance={**step, "t_start": float(t_start)}, **point)
        assert_case_equal(res, idx, expected)


def test_continuous_error_is_exact_for_steps_and_sums():
    """The window integral of (d - d_est)^2 from the exosystem equals a very fine single run."""
    for dist in (DISTURBANCES["step inside a period"], DISTURBANCES["sum"]):
        res = fl.run_batch("fig5", {"delta": [2e-3]}, disturbance=dist, t_final=T_FINAL, window=WINDOW)
        r = fl.run_scenario("fig5", delta=2e-3, disturbance=dist, t_final=T_FINAL, substeps=800)
        fine = r.metrics(window=WINDOW)["est_error_rms"]
        assert res["est_error_rms"][0] == pytest.approx(fine, rel=2e-3)


def test_sine_period_integrals_match_closed_form():
    """Van Loan's integrals against the textbook integrals of sin and sin^2."""
    w, a, tau = 7.3, 0.8, 0.13
    part = fl.Sine(a, w)
    I, M = period_integrals(part.generator(), part.output(), tau)
    # z(0) = [sin p, cos p]: integral of a sin(p + w s) and of its square
    for p in (0.0, 0.7, 2.0):
        z = np.array([math.sin(p), math.cos(p)])
        exact1 = a * (math.cos(p) - math.cos(p + w * tau)) / w
        exact2 = a * a * (tau / 2 - (math.sin(2 * (p + w * tau)) - math.sin(2 * p)) / (4 * w))
        assert part.output() @ I @ z == pytest.approx(exact1, rel=1e-12)
        assert z @ M @ z == pytest.approx(exact2, rel=1e-12)


def test_exosystem_state_solves_its_generator():
    """z(t + tau) = e^{G tau} z(t) for each part (the closed-form state is the exosystem's)."""
    import scipy.linalg
    dist = fl.sine_disturbance(0.5, 3.0, 0.2) + fl.constant_disturbance(0.1)
    G = dist.generator()
    z1, z2 = dist.state(0.31), dist.state(0.31 + 0.05)
    assert np.allclose(scipy.linalg.expm(G * 0.05) @ z1, z2, atol=1e-14)
    assert dist(0.31) == pytest.approx(0.5 * math.sin(3.0 * 2 * math.pi * 0.31 + 0.2) + 0.1)


def test_result_labels_sel_frame_and_plot():
    res = fl.run_batch("fig5", {"taylor_order": [0, 1], "delta": [1e-3, 2e-3]},
                       t_final=0.6, window=(0.3, 0.6))
    sub = res.sel(taylor_order=1)
    assert list(sub.axes) == ["delta"] and sub["u_rms"].shape == (2,)
    assert sub["u_rms"][1] == res["u_rms"][1, 1]
    frame = res.to_frame()
    assert len(frame) == 4 and set(frame.dtype.names) >= {"taylor_order", "delta", "u_rms", "diverged"}
    row = frame[(frame.taylor_order == 1) & (frame.delta == 2e-3)][0]
    assert row.u_rms == res["u_rms"][1, 1]
    assert res.controller == "SMCDE" and res.amplitude == 0.5
    with pytest.raises(KeyError, match="not on the grid"):
        res.sel(delta=5e-3)
    ax = res.plot("est_error_rms")
    assert ax.get_xlabel() and ax.get_ylabel()
    ax1 = sub.plot("u_rms")
    assert len(ax1.lines) >= 1


def test_sweep_refuses_what_it_would_have_dropped():
    """The old sweep silently swept a sine when given a step; now it says so."""
    with pytest.raises(fl.SweepError, match="sine"):
        fl.sweep("fig5", [1e-3], [4.15], disturbance={"kind": "step", "amplitude": 0.3})
    with pytest.raises(fl.SweepError, match="frequency_hz"):
        fl.run_batch("fig5", {"frequency_hz": [1.0]}, disturbance={"kind": "step", "amplitude": 0.3})
    with pytest.raises(fl.SweepError, match="function of time"):
        fl.run_batch("fig5", {"delta": [1e-3]}, disturbance=lambda t: 0.1 * t)
    with pytest.raises(fl.SweepError, match="unknown axis"):
        fl.run_batch("fig5", {"speed": [1.0]})
    with pytest.raises(fl.ScenarioError if hasattr(fl, "ScenarioError") else fl.FlexarmError,
                       match="taylor_order"):
        fl.run_batch("fig5", {"taylor_order": [1, 9]})


class Branchy(fl.SMC):
    """A controller whose law branches on a float: it runs alone, not in a batch."""

    name = "BRANCHY"

    def _estimate(self, x, s, u_eq):
        self.d_est = 0.1 if s > 0 else -0.1


def test_a_law_that_cannot_run_on_arrays_is_refused_not_run_as_another():
    fl.register_controller(Branchy)
    try:
        r = fl.run_scenario("fig5", controller="BRANCHY", t_final=0.2)
        assert np.all(np.abs(r.d_est_k[1:]) == 0.1)
        with pytest.raises(fl.SweepError, match="Branchy.*vectorised = False"):
            fl.run_batch("fig5", {"delta": [1e-3, 2e-3]}, controller="BRANCHY", t_final=0.2,
                         window=(0.1, 0.2))
    finally:
        fl.CONTROLLERS.pop("BRANCHY")


class BranchyAlone(Branchy):
    """The same law, declared not vectorised: the batch steps each case alone."""

    name = "BRANCHY1"
    vectorised = False


def test_a_law_declared_not_vectorised_runs_case_by_case_and_equals_single_runs():
    fl.register_controller(BranchyAlone)
    try:
        res = fl.run_batch("fig5", {"delta": [1e-3, 2e-3], "k": [0.3, 0.45]},
                           controller="BRANCHY1", t_final=T_FINAL, window=WINDOW)
        for i, d in enumerate(res.delta):
            for j, k in enumerate(res.k):
                assert_case_equal(res, (i, j), single_metrics(controller="BRANCHY1",
                                                              delta=float(d), k=float(k)))
    finally:
        fl.CONTROLLERS.pop("BRANCHY1")


def test_a_bug_in_a_vectorised_law_is_its_own_error_not_a_refusal():
    class Buggy(fl.SMC):
        name = "BUGGY"

        def _estimate(self, x, s, u_eq):
            raise ValueError("a real bug in the law")

    fl.register_controller(Buggy)
    try:
        with pytest.raises(ValueError, match="a real bug in the law"):
            fl.run_batch("fig5", {"delta": [1e-3, 2e-3]}, controller="BUGGY", t_final=0.2,
                         window=(0.1, 0.2))
    finally:
        fl.CONTROLLERS.pop("BUGGY")


def test_stacked_controllers_must_share_their_structure():
    cm = fl.control_model(fl.load_parameters())
    with pytest.raises(fl.ControllerError, match="one class"):
        fl.SMC.stacked([fl.SMC(cm), fl.SMCDE(cm)])
    with pytest.raises(fl.ControllerError, match="taylor_order"):
        fl.SMCDE.stacked([fl.SMCDE(cm, taylor_order=1), fl.SMCDE(cm, taylor_order=2)])
    with pytest.raises(fl.ControllerError, match="boundary"):       # sgn against a layer
        fl.SMCDE.stacked([fl.SMCDE(cm, boundary=None), fl.SMCDE(cm, boundary=0.05)])


def test_models_equal_by_value_stack_and_batch_keys_ignore_identity():
    """Issue 22: two SMCDEs on equal but separate control models could not be stacked."""
    p = fl.load_parameters("table1_calibrated")
    a, b = fl.control_model(p), fl.control_model(p)
    assert a is not b
    ctl = fl.SMCDE.stacked([fl.SMCDE(a, k=0.3), fl.SMCDE(b, k=0.45)])
    assert ctl.k.tolist() == [0.3, 0.45]
    assert fl.SMCDE(a).batch_key() == fl.SMCDE(b).batch_key()
    assert fl.settings.value_key(a) == fl.settings.value_key(b)
    other = fl.control_model(fl.load_parameters("table1"))
    assert fl.settings.value_key(a) != fl.settings.value_key(other)


def test_a_scenario_object_with_a_disturbance_spec():
    sc = fl.get_scenario("fig5", t_final=0.6, window=(0.3, 0.6))
    res = fl.run_batch(sc, {"delta": [1e-3]}, disturbance={"kind": "constant", "amplitude": 0.2})
    r = fl.run_scenario("fig5", t_final=0.6, substeps=1, disturbance={"kind": "constant", "amplitude": 0.2})
    mk = (r.t_k >= 0.3) & (r.t_k < 0.6)
    assert res["u_rms"][0] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)), rel=1e-9)


def test_estimate_overshoot_closed_form():
    """A step of 0.3 N m estimated at 0, 0.3, 0.6, 0.3: overshoot 0.3; of a negative step, sign-aware."""
    d = np.array([0.3, 0.3, 0.3, 0.3])
    assert fl.metrics.estimate_overshoot(d, [0.0, 0.3, 0.6, 0.3]) == pytest.approx(0.3)
    assert fl.metrics.estimate_overshoot(-d, [0.0, -0.3, -0.6, -0.3]) == pytest.approx(0.3)
    assert fl.metrics.estimate_overshoot(d, [0.0, 0.1, 0.2, 0.3]) == 0.0


# ------------------------------------------------------------------ axes never reinterpreted
def test_an_axis_of_surfaces_is_one_case_per_surface():
    """Issue 24 item 3: an axis of 4-tuples gave 8 cases of one number each."""
    surfaces = [(1.0, 0.8931, 1.0, 1.0), (2.0, 0.8931, 2.0, 2.0)]
    res = fl.run_batch("fig5", {"c": surfaces}, t_final=T_FINAL, window=WINDOW)
    assert res.shape == (2,)
    assert [tuple(c) for c in res.c] == surfaces
    for i, c in enumerate(surfaces):
        single = single_metrics(c=c)
        assert res["vibration_samples_rms"][i] == pytest.approx(single["vibration_samples_rms"], rel=1e-6)
    # a 2-D array: its rows are the cases
    res2 = fl.run_batch("fig5", {"c": np.array(surfaces)}, t_final=T_FINAL, window=WINDOW)
    assert res2.shape == (2,)
    np.testing.assert_allclose(res2["vibration_rms"], res["vibration_rms"], rtol=1e-12)


def test_a_list_of_disturbances_is_one_summed_disturbance():
    sine = {"kind": "sine", "amplitude": 0.5, "frequency_hz": 4.15}
    step = {"kind": "step", "amplitude": 0.3, "t_start": 0.5}
    res = fl.run_batch("fig5", {"disturbance": [[sine, step], sine]}, t_final=T_FINAL,
                       window=WINDOW)
    assert res.shape == (2,)
    assert fl.run_batch("fig5", {"disturbance": [[sine, step]]}, t_final=T_FINAL,
                        window=WINDOW).shape == (1,)          # gave 2 cases
    summed = single_metrics(disturbance=[sine, step])
    assert res["est_error_samples_rms"][0] == pytest.approx(summed["est_error_samples_rms"], rel=1e-6)
    assert res["est_error_samples_rms"][0] != pytest.approx(res["est_error_samples_rms"][1], rel=1e-3)


def test_a_window_axis_is_refused_naming_the_fixed_setting():
    with pytest.raises(fl.SweepError, match=r"'window' cannot be an axis.*window=\(t0, t1\)"):
        fl.run_batch("fig5", {"window": [(0.2, 0.4), (0.4, 1.2)]}, t_final=T_FINAL)


def test_an_axis_that_is_also_a_fixed_setting_is_refused():
    with pytest.raises(fl.SweepError, match="both an axis and a fixed setting"):
        fl.run_batch("fig5", {"delta": [1e-3, 2e-3]}, delta=1e-3, t_final=T_FINAL, window=WINDOW)


@pytest.mark.parametrize("grid, settings, name, controller", [
    ({"estimator_bandwidth": [50.0, 500.0]}, {}, "estimator_bandwidth", "SMCDE"),
    ({"taylor_order": [0, 3]}, {"controller": "SMC"}, "taylor_order", "SMC"),
    ({"jump_threshold": [0.1, 0.2]}, {"controller": "ESO"}, "jump_threshold", "ESO"),
])
def test_a_setting_the_controller_ignores_is_refused(grid, settings, name, controller):
    """Issue 22: {"taylor_order": [0, 3], "estimator_bandwidth": [50, 500]} with SMC returned
    four identical u_rms."""
    with pytest.raises(fl.SweepError, match=f"'{name}'.*{controller} ignores it"):
        fl.run_batch("fig5", grid, t_final=T_FINAL, window=WINDOW, **settings)


def test_a_setting_read_by_one_controller_of_the_axis_is_kept():
    res = fl.run_batch("fig5", {"controller": ["SMC", "SMCDE"], "taylor_order": [0, 1]},
                       t_final=T_FINAL, window=WINDOW)
    u = res["u_rms"]
    assert u[0, 0] == u[0, 1]                   # SMC: the same case twice, as it should be
    assert u[1, 0] != u[1, 1]                   # SMCDE reads it


# ------------------------------------------------------------------ validity flags
def test_batches_flag_aliased_cases():
    """Issue 24 item 4: a sine above Nyquist gave a 2.59 N m 'estimation error' in a sweep
    without a flag. Nyquist at delta = 2 ms is 250 Hz."""
    res = fl.run_batch("fig5", {"frequency_hz": [4.15, 249.0, 251.0, 400.0]}, delta=2e-3,
                       t_final=T_FINAL, window=WINDOW)
    assert res.aliased.tolist() == [False, False, True, True]
    assert res.sel(frequency_hz=400.0).aliased.shape == ()
    frame = res.to_frame()
    assert frame["aliased"].tolist() == [False, False, True, True]


def test_batches_flag_cases_beyond_small_deflection():
    """The flag agrees with the single run's own flag (compute_metrics, whole run)."""
    grid = {"amplitude": [0.3, 2.0]}          # SMC, k = 0.45 N m: 2.7 mm, then 0.23 m of 0.5 m
    res = fl.run_batch("fig5", grid, controller="SMC", t_final=T_FINAL, window=WINDOW)
    for i, a in enumerate(grid["amplitude"]):
        r = fl.run_scenario("fig5", controller="SMC", t_final=T_FINAL, window=WINDOW,
                            disturbance={"kind": "sine", "amplitude": a, "frequency_hz": 4.15})
        assert bool(res.beyond_small_deflection[i]) == fl.metrics.beyond_small_deflection(r)
    assert res.beyond_small_deflection.tolist() == [False, True]


# ------------------------------------------------------------------ a plant-model axis
def test_a_plant_model_axis_equals_single_runs_and_records_divergence():
    """Issue 22 item 2: notebook 07's try/except loop over perturbed plants as a batch axis;
    the case that diverges (SMC, omega_1 x 0.75, notebook 07's 'div') is flagged, its metrics
    NaN, as simulate(on_divergence="nan") records it; the others equal single runs."""
    plant3 = fl.arm_model(fl.load_parameters("table1_calibrated"), 3)
    plants = [fl.perturbed_model(plant3, omega1=f) for f in (0.75, 1.1)]
    res = fl.run_batch("fig5", {"plant": plants, "controller": ["SMC", "SMCDE"]})
    assert res.shape == (2, 2)
    assert res.diverged.tolist() == [[True, False], [False, False]]
    assert np.isnan(res["vibration_rms"][0, 0])
    for i, plant in enumerate(plants):
        for j, name in enumerate(("SMC", "SMCDE")):
            r = fl.run_scenario("fig5", controller=name, plant=plant, on_divergence="nan")
            assert (r.diverged_at is not None) == bool(res.diverged[i, j])
            if r.diverged_at is None:
                m = r.metrics(window=(3.0, 5.0))
                assert res["vibration_rms"][i, j] == pytest.approx(m["vibration_rms"], rel=1e-6)
    with pytest.raises(fl.ScenarioError, match="plant must be an ArmModel"):
        fl.run_batch("fig5", {"plant": ["not a model"]}, t_final=0.2, window=(0.1, 0.2))


# ------------------------------------------------------------------ a sensors axis
def test_a_sensors_axis_equals_single_runs_with_those_sensors():
    """Issue 22 item 2: notebook 06's try/except loop over sensor settings as a batch axis.
    Each case's controller sees its own sensor chain (noise seeded per spec), as
    simulate_with_sensors builds it; a diverging setting is flagged, as simulate records it."""
    specs = [fl.SensorSpec(encoder_counts=0, filter_cutoff_hz=cut, velocity=v)
             for cut in (None, 8.0) for v in ("difference", "observer")]
    res = fl.run_batch("fig5", {"sensors": specs, "plant_modes": [1, 3]}, t_final=1.5,
                       window=(1.0, 1.5))
    assert res.shape == (4, 2)
    plants = {n: fl.arm_model(fl.load_parameters("table1_calibrated"), n) for n in (1, 3)}
    cm = fl.control_model(fl.load_parameters("table1_calibrated"))
    for i, spec in enumerate(specs):
        for j, n in enumerate((1, 3)):
            x0 = np.zeros(plants[n].n_states)
            x0[0] = 0.1
            r = fl.simulate_with_sensors(plants[n], cm, fl.SMCDE(cm, boundary=0.05), spec, 1.5,
                                         x0, fl.sine_disturbance(0.5, 4.15), substeps=1,
                                         on_divergence="nan")
            assert bool(res.diverged[i, j]) == (r.diverged_at is not None), (spec, n)
            if r.diverged_at is None:
                mk = (r.t_k >= 1.0) & (r.t_k < 1.5)
                assert res["u_rms"][i, j] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)),
                                                           rel=1e-9)
    assert res.diverged.any() and not res.diverged.all()     # the axis tells them apart
    # the rig's sensors (quantised encoder, noise, the RigObserver of notebook 07)
    rig = fl.run_batch("fig5", {"k": [0.45]}, sensors=fl.SensorSpec.rig(), t_final=1.5,
                       window=(1.0, 1.5))
    r = fl.run_scenario("fig5", sensors=fl.SensorSpec.rig(), t_final=1.5, substeps=1)
    mk = (r.t_k >= 1.0) & (r.t_k < 1.5)
    assert rig["u_rms"][0] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)), rel=1e-9)
    with pytest.raises(fl.ScenarioError, match="sensors must be a SensorSpec"):
        fl.run_batch("fig5", {"sensors": ["rig"]}, t_final=0.2, window=(0.1, 0.2))


@pytest.mark.parametrize("grid", [
    {"amplitude": [0.1, 0.3, 1.0], "taylor_order": [1, 3]},
    {"c": [(1.0, 0.8931, 1.0, 1.0), (2.0, 0.8931, 2.0, 2.0)]},
], ids=["step amplitudes", "surfaces"])
def test_cases_with_their_own_output_rows_equal_single_runs(grid):
    """Cases that differ in the disturbance's output h (a step's amplitude) or in the surface c
    each read their own d - d_est and s at the sample instants: the batch once read every case's
    with the last case's rows (a 0.3 N m step's overshoot 0, against 0.3 in a single run)."""
    step = {"kind": "step", "amplitude": 0.3, "t_start": 0.6}
    res = fl.run_batch("fig5", grid, disturbance=step, t_final=T_FINAL, window=WINDOW)
    for idx in np.ndindex(*res.shape):
        point = {name: vals[i] for (name, vals), i in zip(res.axes.items(), idx)}
        if "amplitude" in point:
            point["disturbance"] = {**step, "amplitude": float(point.pop("amplitude"))}
        else:
            point["disturbance"] = step
        assert_case_equal(res, idx, single_metrics(**point))
