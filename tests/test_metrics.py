"""One meaning per metric name: a single run and a batch give every metric of
fl.metrics.METRICS with the same value for the same case, and the exact continuous integrals
agree with closed forms and with a second method (a very fine grid)."""
import math

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.metrics import METRICS, MetricsError

CASES = [
    ("fig5", {}),
    ("fig3", {}),
    ("fig4", {"delta": 2e-3}),
    ("fig5", {"controller": "SMCPE", "t_final": 2.0, "window": (1.0, 2.0)}),
    ("fig5", {"disturbance": {"kind": "step", "amplitude": 0.3, "t_start": 1.2503},
              "t_final": 2.0, "window": (1.0, 2.0), "taylor_order": 2}),
    ("fig5", {"disturbance": [{"kind": "sine", "amplitude": 0.3, "frequency_hz": 10.0, "phase": 0.4},
                              {"kind": "step", "amplitude": 0.2, "t_start": 0.5003}],
              "t_final": 1.2, "window": (0.4, 1.2), "delta": 0.7e-3}),
    ("fig5", {"torque_limit": 0.4, "t_final": 2.0, "window": (0.5, 2.0)}),
]


@pytest.mark.parametrize("name,settings", CASES, ids=[f"{n}-{s}" for n, s in CASES])
def test_single_run_and_batch_agree_on_every_metric(name, settings):
    sc = fl.get_scenario(name, **settings)
    single = fl.run_scenario(name, **settings).metrics(window=sc.window)
    fixed = {k: v for k, v in settings.items() if k != "delta"}      # delta is the batch's axis
    batch = fl.run_batch(name, {"delta": [sc.delta]}, **fixed)
    assert tuple(single) == METRICS
    assert tuple(batch.metrics) == METRICS
    for metric in METRICS:
        a, b = single[metric], float(batch[metric][0])
        if math.isnan(a):
            assert math.isnan(b), metric
        else:
            assert b == pytest.approx(a, rel=1e-9, abs=1e-15), metric


def _smc_run(dist, t_final=2.0, delta=1e-3, substeps=10):
    """SMC has no estimator (d_est = 0): the estimation error is the disturbance itself."""
    return fl.run_scenario("fig3", disturbance=dist, t_final=t_final, delta=delta,
                           substeps=substeps)


def test_rms_of_a_sine_over_whole_periods_is_amplitude_over_sqrt2():
    a, f = 0.4, 5.0                                  # 5 Hz: 200 samples per period at 1 ms
    r = _smc_run({"kind": "sine", "amplitude": a, "frequency_hz": f})
    m = r.metrics(window=(0.2, 1.8))                 # 8 whole periods of the sine
    assert m["est_error_rms"] == pytest.approx(a / math.sqrt(2), rel=1e-10)
    # equally spaced samples over whole periods: mean of sin^2 is exactly 1/2 too
    assert m["est_error_samples_rms"] == pytest.approx(a / math.sqrt(2), rel=1e-10)
    assert m["est_error_peak"] == pytest.approx(a, rel=1e-9)       # a sample hits the crest


def test_rms_of_a_sine_over_a_partial_period_is_the_textbook_integral():
    a, w = 0.3, 2 * math.pi * 3.0
    r = _smc_run({"kind": "sine", "amplitude": a, "frequency_hz": 3.0})
    t0, t1 = 0.5, 0.9                                # 1.2 periods
    m = r.metrics(window=(t0, t1))
    integral = a * a * ((t1 - t0) / 2 - (math.sin(2 * w * t1) - math.sin(2 * w * t0)) / (4 * w))
    assert m["est_error_rms"] == pytest.approx(math.sqrt(integral / (t1 - t0)), rel=1e-10)


def test_step_inside_a_period_is_integrated_exactly():
    """d = a H(t - t_s), t_s inside a period: the integral of d^2 over [0, T) is a^2 (T - t_s)."""
    a, ts, T = 0.25, 0.70037, 1.5
    r = _smc_run({"kind": "step", "amplitude": a, "t_start": ts}, t_final=T)
    m = r.metrics()
    assert m["est_error_rms"] == pytest.approx(a * math.sqrt((T - ts) / T), rel=1e-10)
    b = fl.run_batch("fig3", {"delta": [1e-3]}, disturbance={"kind": "step", "amplitude": a,
                                                             "t_start": ts}, t_final=T, window=(0, T))
    assert b["est_error_rms"][0] == pytest.approx(a * math.sqrt((T - ts) / T), rel=1e-10)


def test_continuous_integrals_converge_to_a_fine_grid():
    """Second method: the trapezoid rule on 400 points per period tends to the exact values."""
    r = fl.run_scenario("fig5", t_final=1.0, substeps=400)
    exact = r.metrics(window=(0.5, 1.0))
    t = r.t
    sel = (t >= 0.5 - 1e-12) & (t <= 1.0 + 1e-12)
    for name, v in (("vibration_rms", r.vibration), ("tip_rms", r.tip), ("s_rms", r.s)):
        fine = math.sqrt(np.trapezoid(v[sel] ** 2, t[sel]) / 0.5)
        assert exact[name] == pytest.approx(fine, rel=1e-4), name


def test_held_torque_metrics_are_consistent():
    m = fl.run_scenario("fig5").metrics(window=(3.0, 5.0))
    assert m["effort"] == pytest.approx(m["u_rms"] ** 2 * 2.0, rel=1e-12)   # integral of u^2
    assert m["tip_peak"] >= m["tip_samples_rms"]
    assert m["vibration_peak"] >= m["vibration_samples_rms"]
    assert m["est_overshoot"] <= m["est_error_peak"] + 1e-15


def test_settling_time_is_a_sample_instant_and_nan_when_never_settled():
    r = fl.run_scenario("fig3", t_final=3.0)
    m = r.metrics(band=1e-2)                         # 1 cm: the move settles, the vibration stays
    ts = m["settling_time"]
    k = round(ts / r.delta)
    assert ts == pytest.approx(k * r.delta, abs=1e-12)
    tip_k = r.x_k[:-1] @ fl.get_scenario("fig3").build()[0].C[0]
    assert abs(tip_k[k - 1]) > 1e-2 and np.all(np.abs(tip_k[k:]) <= 1e-2)
    assert math.isnan(r.metrics(band=1e-9)["settling_time"])


def test_windows_without_samples_and_bad_bands_are_refused():
    r = fl.run_scenario("fig5", t_final=0.5)
    for window in [(10, 20), (0.3, 0.3), (0.4, 0.2), ("a", 1), (0, float("nan"))]:
        with pytest.raises(MetricsError, match="window"):
            r.metrics(window=window)
    for band in (0, -1, float("nan"), "1"):
        with pytest.raises(MetricsError, match="band"):
            r.metrics(band=band)


def test_a_function_disturbance_falls_back_to_the_fine_grid():
    """No exosystem: the continuous metrics by the trapezoid rule, close to the exact sine."""
    f = 4.15
    exact = fl.run_scenario("fig5", t_final=1.0).metrics(window=(0.5, 1.0))
    sc = fl.get_scenario("fig5", t_final=1.0)
    plant, ctl, x0, _ = sc.build()
    r = fl.simulate(plant, ctl, 1.0, x0, lambda t: 0.5 * np.sin(2 * np.pi * f * t), substeps=50)
    m = r.metrics(window=(0.5, 1.0))
    assert m["vibration_rms"] == pytest.approx(exact["vibration_rms"], rel=1e-3)
    assert m["est_error_samples_rms"] == pytest.approx(exact["est_error_samples_rms"], rel=1e-6)
