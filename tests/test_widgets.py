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


from flexarm_lib.widgets import DeltaFrequencyExplorer, explorer_run, metrics_html  # noqa: E402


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


# ------------------------------------------------------------------ the first minutes
def test_every_slider_end_is_accepted():
    """A log slider's right end is 10**log10(20) = 20.000000000000004: it must be accepted."""
    ex = DeltaFrequencyExplorer()
    ex.widget()
    for name, w in ex.controls.items():
        if not hasattr(w, "min"):
            continue
        for end in ("min", "max"):
            value = getattr(w, end)
            if isinstance(w, __import__("ipywidgets").FloatLogSlider):
                value = w.base ** value
            ex.set(**{name: value})
            assert ex.error is None, (name, end, ex.error)
    assert 10 ** np.log10(20) != 20 and explorer_run(delta_ms=10 ** np.log10(20))[0].delta == 0.02


def test_values_beyond_an_end_are_still_refused():
    with pytest.raises(ValueError, match=r"delta_ms must be in \[0.1, 20\]"):
        explorer_run(delta_ms=20.001)
    with pytest.raises(ValueError, match="frequency_hz must be a number"):
        explorer_run(frequency_hz="4")


def test_after_an_error_figure_and_metrics_are_marked_stale():
    ex = DeltaFrequencyExplorer()
    ex.widget()
    values = {n: w.value for n, w in ex.controls.items()}
    ex._safe_update(**{**values, "delta_ms": 50.0})
    assert ex.stale and "delta_ms" in ex.message.value
    for part in (ex.image, ex.metrics_box):
        assert "flexarm-stale" in part._dom_classes and part.layout.opacity == "0.35"
    ex.set(delta_ms=2.0)
    assert not ex.stale and "flexarm-stale" not in ex.metrics_box._dom_classes


def test_title_shows_slider_values_rounded_and_units_stay_readable():
    ex = DeltaFrequencyExplorer()
    ex.widget()
    ex.set(delta_ms=10 ** 0.1)                          # 1.2589254... on a log slider
    assert "δ = 1.26 ms" in ex.title.get_text() and "1.2589" not in ex.title.get_text()
    # at rest on its target the arm moves by micrometres: the axis says so, numbers stay > 0.1
    assert ex.axes[0].get_ylabel() == "tip [µm]"
    assert np.abs(ex.line_tip.get_ydata()).max() > 0.1
    from flexarm_lib.widgets import readable_unit
    assert readable_unit(np.array([2e-3]), "m") == ("mm", 1e3)
    assert readable_unit(np.array([2e-5]), "m") == ("µm", 1e6)
    assert readable_unit(np.array([0.3]), "N m") == ("N m", 1.0)


def test_preset_buttons_jump_to_the_papers_operating_points():
    ex = DeltaFrequencyExplorer(delta_ms=5.0, frequency_hz=20.0, taylor_order=0)
    ex.widget()
    n = ex.n_updates
    ex.presets["Fig. 6"].click()
    c = ex.controls
    assert (c["delta_ms"].value, c["frequency_hz"].value, c["taylor_order"].value) == (1.0, 10.0, 1)
    assert ex.n_updates == n + 1, "one redraw for the whole preset, not one per slider"
    ex.presets["Fig. 5"].click()
    assert c["frequency_hz"].value == 4.15 and "4.15" in ex.title.get_text()


def test_unrun_notebook_shows_a_still_and_a_line_never_the_widget_repr():
    from flexarm_lib.widgets import NOT_RUNNING
    for ex in (DeltaFrequencyExplorer(), HubInertiaExplorer(fl.load_parameters("table1"))):
        w = ex.widget()
        bundle = w._repr_mimebundle_()
        assert bundle["text/plain"] == NOT_RUNNING and "VBox" not in repr(w)
        import base64
        assert base64.b64decode(bundle["image/png"])[:8] == b"\x89PNG\r\n\x1a\n"
        assert "application/vnd.jupyter.widget-view+json" in bundle


def test_explorer_says_when_the_disturbance_is_aliased():
    ex = DeltaFrequencyExplorer()
    ex.widget()
    ex.set(delta_ms=20.0, frequency_hz=30.0)          # 30 Hz > 1 / (2 * 20 ms) = 25 Hz
    assert ex.error is None and "Nyquist" in ex.message.value
    assert ex.metrics["aliased"] == 1.0
    ex.set(delta_ms=1.0)
    assert ex.message.value == ""


def _pixels(png):
    import io

    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


@pytest.mark.parametrize("make, changes", [
    (lambda: DeltaFrequencyExplorer(), [dict(frequency_hz=f) for f in (2.0, 9.0, 3.0, 12.0)]
     + [dict(delta_ms=5.0), dict(amplitude=0.2), dict(controller="SMC")]),
    (lambda: HubInertiaExplorer(fl.load_parameters("table1")), [dict(hub_inertia=v) for v in (1e-5, 1e-2, 1.0)]),
])
def test_blitted_figure_is_the_fully_redrawn_figure(make, changes):
    """The panel-by-panel blit (cached bands, only changed panels redrawn) against a full redraw
    of the same state, pixel by pixel, after a sequence of changes that moves the limits."""
    ex = make()
    ex.widget()
    for change in changes:
        ex.set(**change)
        blitted = _pixels(ex.image.value)
        ex._background = None                           # drop every cache: a full redraw
        full = _pixels(ex.render())
        assert blitted.shape == full.shape
        differing = np.mean(np.any(blitted != full, axis=2))
        assert differing < 1e-4, f"{differing:.2%} of the pixels differ after {change}"
        # the title, drawn alone on the cached panels, sits inside the figure, above the top panel
        box = ex.title.get_window_extent(ex.fig.canvas.get_renderer())
        top = max(a.get_window_extent().y1 for a in ex.fig.axes)
        assert top <= box.y0 and box.y1 <= ex.fig.bbox.height, (box, top)


def test_estimator_explorer_runs_the_successors_with_their_knob():
    from flexarm_lib.widgets import EstimatorExplorer, explorer_run
    r, m = explorer_run(controller="ESO", estimator_bandwidth=120.0)
    assert "omega_o = 120 rad/s" in r.controller
    direct = fl.run_scenario("fig5", controller="ESO", estimator_bandwidth=120.0, x0_q0=0.0,
                             t_final=r.t_final, substeps=int(round((len(r.t) - 1) / len(r.t_k))))
    expected = direct.metrics(window=fl.widgets.EXPLORER_WINDOW)["est_error_rms"]
    assert m["est_error_rms"] == pytest.approx(expected, rel=1e-9)
    ex = EstimatorExplorer(estimator_bandwidth=200.0)
    ex.widget()
    ex.set(estimator_bandwidth=50.0, controller="DOB")
    assert ex.error is None
    _, slow = explorer_run(controller="DOB", estimator_bandwidth=50.0)
    assert ex.metrics["est_error_rms"] == pytest.approx(slow["est_error_rms"], rel=1e-12)
    _, fast = explorer_run(controller="DOB", estimator_bandwidth=200.0)
    assert slow["est_error_rms"] > fast["est_error_rms"]          # the knob reaches the run
    with pytest.raises(ValueError, match="estimator_bandwidth"):
        explorer_run(controller="DOB", estimator_bandwidth=1e5)


def test_explorer_accepts_exactly_what_its_sliders_reach():
    """One range per setting: explorer_run refuses a value just beyond a slider's end and takes
    the end itself; the ends are read from the widgets a student moves (issue 22 found the
    checks at amplitude 2 and boundary 5 against sliders ending at 1.0 and 0.5)."""
    from flexarm_lib.widgets import EstimatorExplorer
    ex = EstimatorExplorer()
    for name in ("delta_ms", "frequency_hz", "amplitude", "boundary", "estimator_bandwidth"):
        w = ex.controls[name]
        lo, hi = (10 ** w.min, 10 ** w.max) if hasattr(w, "base") else (w.min, w.max)
        extra = {"controller": "ESO"} if name == "estimator_bandwidth" else {}
        with pytest.raises(fl.FlexarmError, match=name):
            explorer_run(**{name: hi * 1.01 + 1e-3}, **extra)
        if lo > 0:
            with pytest.raises(fl.FlexarmError, match=name):
                explorer_run(**{name: lo * 0.99}, **extra)
    w = ex.controls["taylor_order"]
    with pytest.raises(fl.FlexarmError, match="taylor_order"):
        explorer_run(taylor_order=w.max + 1)
