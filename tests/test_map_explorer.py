"""The live (delta, f) map: driven through ``update`` without a browser; every cell checked
against a single run of the same case (a second method: run_scenario + metrics)."""
import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.widgets import MAP_DEFAULTS, MAP_T_FINAL, MAP_WINDOW, MapExplorer, map_grid, map_layer_limit, map_run


@pytest.fixture(scope="module")
def small():
    return MapExplorer(n_delta=3, n_frequency=2)


def _single(delta, f_hz, k, boundary, amplitude, taylor_order, controller):
    extra = {"taylor_order": taylor_order} if controller == "SMCDE" else {}
    r = fl.run_scenario("fig5", controller=controller, delta=float(delta), k=k,
                        boundary=None if boundary == 0 else boundary, x0_q0=0.0,
                        t_final=MAP_T_FINAL, window=MAP_WINDOW,
                        disturbance={"kind": "sine", "amplitude": amplitude, "frequency_hz": float(f_hz)},
                        **extra)
    return r.metrics(window=MAP_WINDOW)


def test_grid_spans_the_maps_of_notebook_05():
    d, f = map_grid(5, 4)
    assert d[0] == pytest.approx(1e-4) and d[-1] == pytest.approx(2e-2)
    assert f[0] == pytest.approx(0.5) and f[-1] == pytest.approx(40.0)
    assert np.allclose(np.diff(np.log(d)), np.log(d[1] / d[0]))      # logarithmic spacing


@pytest.mark.parametrize("settings", [dict(k=0.9), dict(boundary=0.0, controller="SMC"),
                                      dict(taylor_order=2, amplitude=0.2)])
def test_every_cell_is_the_single_run_of_its_case(small, settings):
    res = small.update(**settings)
    v = {**MAP_DEFAULTS, **small.values}
    d, f = map_grid(3, 2)
    for i in (0, 2):
        for j in (0, 1):
            m = _single(d[i], f[j], v["k"], v["boundary"], v["amplitude"], v["taylor_order"],
                        v["controller"])
            for name in ("vibration_rms", "est_error_rms"):
                assert res[name][i, j] == pytest.approx(m[name], rel=1e-9, abs=1e-15), (name, i, j)


def test_update_moves_the_meshes_in_place(small):
    before = small.meshes[1]
    small.update(k=0.45, boundary=0.05, controller="SMCDE", amplitude=0.5, taylor_order=1)
    a = small.meshes[1].get_array().copy()
    res = small.update(k=1.5)
    assert small.meshes[1] is before                     # the artist is updated, not replaced
    b = small.meshes[1].get_array()
    assert not np.allclose(a, b)
    np.testing.assert_allclose(np.ma.filled(b, np.nan), 1e3 * res["vibration_rms"].T.ravel())
    assert "k = 1.5 N m" in small.title.get_text()
    assert small.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_layer_limit_line_is_two_phi_over_g_k(small):
    small.update(k=0.45, boundary=0.05, controller="SMCDE")
    cm = fl.control_model(fl.load_parameters("table1_calibrated"))
    g = fl.SlidingSurface(fl.get_scenario("fig5").c).input_gain(cm)
    expected = 2 * 0.05 / (g * 0.45)
    assert map_layer_limit(0.45, 0.05) == pytest.approx(expected, rel=1e-12)
    x = small.limit_lines[0].get_xdata()
    assert small.limit_lines[0].get_visible() and x[0] == pytest.approx(1e3 * expected)
    small.update(boundary=0.0)
    assert not small.limit_lines[0].get_visible()        # the signum has no layer


@pytest.mark.parametrize("bad, name", [(dict(k=5.0), "k"), (dict(boundary=-0.1), "boundary"),
                                       (dict(amplitude=0.0), "amplitude"),
                                       (dict(taylor_order=7), "taylor_order"),
                                       (dict(controller="PID"), "controller"),
                                       (dict(delta=1e-3), "delta")])
def test_bad_settings_are_refused_by_name(small, bad, name):
    with pytest.raises(fl.FlexarmError, match=name):
        small.update(**bad)


def test_bad_setting_from_the_widget_is_shown_and_the_map_survives(small):
    small._safe_update(**{**small.values, "k": 9.0})
    assert small.error is not None and "k" in small.message.value and small.stale
    small._safe_update(**{**small.values, "k": 0.45})
    assert small.error is None and not small.stale


def test_grid_size_is_checked():
    with pytest.raises(fl.FlexarmError, match="n_delta"):
        map_run(n_delta=1)
    with pytest.raises(fl.FlexarmError, match="n_frequency"):
        MapExplorer(n_frequency=1000)


def test_explorer_page_computes_the_map_only_when_its_tab_opens():
    from flexarm_lib.widgets import explorer_page
    tabs = explorer_page(n_delta=2, n_frequency=2)
    assert tabs.map_explorer is None and tabs.titles[1].startswith("The whole")
    tabs.selected_index = 1
    m = tabs.map_explorer
    assert isinstance(m, MapExplorer) and m.result["vibration_rms"].shape == (2, 2)
    tabs.selected_index = 0
    tabs.selected_index = 1
    assert tabs.map_explorer is m                        # built once
