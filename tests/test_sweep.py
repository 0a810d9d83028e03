"""The batch sweep equals single runs case by case, and finds where the controller fails."""
import numpy as np
import pytest

import flexarm_lib as fl


def single(scenario, delta, f, **kw):
    """One run of the same case, and its elastic tip deflection at the sample instants."""
    r = fl.run_scenario(scenario, delta=delta, substeps=1,
                        disturbance={"kind": "sine", "amplitude": 0.5, "frequency_hz": f}, **kw)
    sc = fl.get_scenario(scenario, **kw)
    plant, *_ = sc.build()
    t0, t1 = sc.window
    mk = (r.t_k >= t0) & (r.t_k < t1)
    xk = r.x_k[:-1]
    vib = (xk @ plant.C[0] - plant.params.length * xk[:, 0])[mk]
    return r, mk, vib


@pytest.mark.parametrize("controller,order,boundary", [("SMCDE", 1, 0.05), ("SMCDE", 2, None),
                                                       ("SMC", None, 0.05)])
def test_sweep_matches_single_runs(controller, order, boundary):
    deltas, freqs = [0.5e-3, 2e-3], [3.0, 11.0]
    kw = dict(controller=controller, boundary=boundary, t_final=1.5, window=(0.5, 1.5))
    if order is not None:                  # SMC declares no Taylor order (and refuses one)
        kw["taylor_order"] = order
    res = fl.sweep("fig5", delta=deltas, frequency_hz=freqs, **kw)
    for i, d in enumerate(deltas):
        for j, f in enumerate(freqs):
            r, mk, vib = single("fig5", d, f, **kw)
            e = (r.d_k - r.d_est_k)[mk]
            assert res["est_error_samples_rms"][i, j] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-8, abs=1e-14)
            assert res["u_rms"][i, j] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)), rel=1e-8)
            assert res["vibration_samples_rms"][i, j] == pytest.approx(np.sqrt(np.mean(vib**2)), rel=1e-7)
            tv = np.sum(np.abs(np.diff(r.u_k[mk]))) / (mk.sum() * d)
            assert res["chattering"][i, j] == pytest.approx(tv, rel=1e-7, abs=1e-9)


def test_sweep_continuous_error_is_the_fine_grid_limit():
    """The sweep integrates (d - d_est)^2 exactly per period; a fine-grid single run converges to it."""
    res = fl.sweep("fig5", delta=[2e-3], frequency_hz=[10.0], t_final=1.0, window=(0.5, 1.0))
    r = fl.run_scenario("fig5", delta=2e-3, t_final=1.0, window=(0.5, 1.0), substeps=400,
                        disturbance={"kind": "sine", "amplitude": 0.5, "frequency_hz": 10.0})
    fine = r.metrics(window=(0.5, 1.0))["est_error_rms"]
    assert res["est_error_rms"][0, 0] == pytest.approx(fine, rel=5e-3)


def test_sweep_flags_divergence_instead_of_nan_plots():
    """A surface with an unstable sliding pole diverges; the sweep flags those cases."""
    res = fl.sweep("fig5", delta=[1e-3], frequency_hz=[4.15], c=(-2.0, 1.0, 1.0, 1.0), t_final=60.0,
                   window=(50.0, 60.0))
    assert res.diverged.all()
    assert np.isnan(res["vibration_rms"]).all()


def test_sweep_bad_input():
    with pytest.raises(fl.SweepError, match="delta"):
        fl.sweep("fig5", delta=[0.0], frequency_hz=[1.0])
    with pytest.raises(fl.SweepError, match="frequency_hz"):
        fl.sweep("fig5", delta=[1e-3], frequency_hz=[-1.0])
    with pytest.raises(KeyError, match="fig9"):
        fl.sweep("fig9", delta=[1e-3], frequency_hz=[1.0])
