"""Explorers driven without a browser: set a slider, check the figure's data moved."""
import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.widgets import HubInertiaExplorer, hub_inertia_view


def test_hub_inertia_view_matches_modes(printed):
    view = hub_inertia_view(printed, 1e-2, 3)
    import dataclasses
    m = fl.hub_beam_modes(dataclasses.replace(printed, hub_inertia=1e-2), 3)
    np.testing.assert_allclose(view["omega"], m.omega)


def test_hub_slider_moves_the_lines(printed):
    ex = HubInertiaExplorer(printed)
    ex.widget()
    ex.set(hub_inertia=1e-5)
    light = ex.lines[0].get_ydata().copy()
    ex.set(hub_inertia=1.0)
    heavy = ex.lines[0].get_ydata().copy()
    assert not np.allclose(light, heavy)
    assert ex.error is None and ex.n_updates >= 2
    assert "omega_1" in ex.title.get_text()


def test_failing_callback_is_shown_and_explorer_survives(printed):
    ex = HubInertiaExplorer(printed)
    ex._safe_update(hub_inertia=-1.0)           # not reachable with the slider, but a bad value
    assert ex.error is not None and "hub_inertia" in ex.message.value
    ex._safe_update(hub_inertia=1e-3)
    assert ex.error is None and ex.message.value == ""


from flexarm_lib.widgets import DeltaFrequencyExplorer, explorer_run, metrics_html


def test_explorer_run_validates():
    with pytest.raises(ValueError, match="delta_ms"):
        explorer_run(delta_ms=50.0)
    with pytest.raises(ValueError, match="controller"):
        explorer_run(controller="PID")


def test_delta_slider_changes_plot_and_metrics():
    ex = DeltaFrequencyExplorer()
    ex.widget()
    before_err = ex.metrics["est_error_rms"]
    before_line = ex.line_err.get_ydata().copy()
    before_html = ex.metrics_box.value
    before_png = ex.image.value
    ex.set(delta_ms=4.0)
    assert ex.image.value[:8] == b"\x89PNG\r\n\x1a\n" and ex.image.value != before_png
    assert ex.error is None
    # the error law: about proportional to delta; four times the period, several times the error
    assert ex.metrics["est_error_rms"] > 2.5 * before_err
    assert not np.array_equal(ex.line_err.get_ydata(), before_line)
    assert ex.metrics_box.value != before_html


def test_frequency_slider_and_controller_toggle():
    ex = DeltaFrequencyExplorer()
    ex.widget()
    low = ex.metrics["est_error_rms"]
    ex.set(frequency_hz=20.0)
    assert ex.metrics["est_error_rms"] > 3 * low
    ex.set(controller="SMC")
    # without an estimate the "error" is the disturbance itself: RMS A / sqrt 2
    assert ex.metrics["est_error_rms"] == pytest.approx(0.5 / np.sqrt(2), rel=0.02)
    assert "SMC" in ex.title.get_text()


def test_explorer_survives_a_failing_update(monkeypatch):
    ex = DeltaFrequencyExplorer()
    ex.widget()
    import flexarm_lib.widgets as wmod

    def boom(**kw):
        raise RuntimeError("simulated failure")

    monkeypatch.setattr(wmod, "explorer_run", boom)
    ex.set(frequency_hz=7.0)
    assert "simulated failure" in ex.message.value
    monkeypatch.undo()
    ex.set(frequency_hz=8.0)
    assert ex.error is None and ex.message.value == ""


def test_metrics_html_lists_every_metric():
    _, m = explorer_run()
    html = metrics_html(m)
    for word in ("vibration", "estimation error", "chattering"):
        assert word in html
