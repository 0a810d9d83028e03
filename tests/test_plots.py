"""Figures show what they claim to show."""

import flexarm_lib as fl
from flexarm_lib import plots


def test_characteristic_curve_reaches_past_every_marked_root():
    """Notebook 01 marks four roots; the fourth (12.18) must lie on the drawn curve."""
    r = fl.load_parameters("table1").inertia_ratio
    roots = fl.characteristic_roots(r, 4)
    ax = plots.plot_characteristic(r, roots)
    curve = ax.lines[0].get_xdata()
    assert curve.max() > roots.max()
    assert plots.plot_characteristic(r).lines[0].get_xdata().max() == 12.0


def test_sweep_map_marks_the_operating_points():
    res = fl.sweep("fig5", [5e-4, 1e-3, 2e-3], [4.15, 10.0], x0_q0=0.0, t_final=0.5, window=(0.25, 0.5))
    points = fl.operating_points()
    assert points == {"Fig. 5": (0.001, 4.15), "Fig. 6": (0.001, 10.0)}
    ax = plots.plot_sweep_map(res, "est_error_rms", marks=points)
    stars = [l for l in ax.lines if l.get_marker() == "*"]
    assert sorted((float(l.get_xdata()[0]), float(l.get_ydata()[0])) for l in stars) == [(1.0, 4.15), (1.0, 10.0)]
    assert {t.get_text() for t in ax.texts} >= {"Fig. 5", "Fig. 6"}


# ------------------------------------------------------------------ the course style (issue 21)
import itertools  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402

#: Machado, Oliveira and Fernandes (2009), "A physiologically-based model for simulation of
#: color vision deficiency", IEEE TVCG 15(6), Table 1, severity 1.0 (dichromacy); they act on
#: linear RGB. Typed from the paper: the independent source of this test.
MACHADO_2009 = {
    "protanopia": np.array([[0.152286, 1.052583, -0.204868],
                            [0.114503, 0.786281, 0.099216],
                            [-0.003882, -0.048116, 1.051998]]),
    "deuteranopia": np.array([[0.367322, 0.860646, -0.227968],
                              [0.280085, 0.672501, 0.047413],
                              [-0.011820, 0.042940, 0.968881]]),
}
#: CIE76 colour difference below which two line colours count as confusable. The just noticeable
#: difference is about 2.3 (Sharma 2003); lines are thin and seen at a glance beside a legend, so
#: we ask for 15, six and a half of those. matplotlib's default colours fail it (their closest
#: pairs are 4.6 under protanopia and 7.3 under deuteranopia, checked below), Okabe-Ito's
#: closest pair is 17.9.
MIN_DELTA_E = 15.0

_SRGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],   # IEC 61966-2-1, D65
                         [0.2126729, 0.7151522, 0.0721750],
                         [0.0193339, 0.1191920, 0.9503041]])


def _linear(hex_colour):
    c = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _lab(linear_rgb):
    """CIELAB (D65 white) of a linear-RGB colour."""
    t = _SRGB_TO_XYZ @ linear_rgb / (_SRGB_TO_XYZ @ np.ones(3))
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def _closest_pair(colours, matrix):
    seen = {c: _lab(np.clip(matrix @ _linear(c), 0, 1)) for c in colours}
    return min((float(np.linalg.norm(seen[a] - seen[b])), a, b) for a, b in itertools.combinations(colours, 2))


def test_lab_conversion_against_known_values():
    assert np.allclose(_lab(_linear("#FFFFFF")), [100, 0, 0], atol=1e-3)
    assert np.allclose(_lab(_linear("#000000")), [0, 0, 0], atol=1e-6)
    # sRGB red is L* 53.24, a* 80.09, b* 67.20 (D65; e.g. Lindbloom's calculator)
    assert np.allclose(_lab(_linear("#FF0000")), [53.24, 80.09, 67.20], atol=0.05)


@pytest.mark.parametrize("vision", sorted(MACHADO_2009))
def test_every_pair_of_palette_colours_stays_apart_with_colour_blindness(vision):
    gap, a, b = _closest_pair(plots.PALETTE, MACHADO_2009[vision])
    assert gap > MIN_DELTA_E, f"{a} and {b} are {gap:.1f} apart under {vision}"
    # and with normal vision
    assert _closest_pair(plots.PALETTE, np.eye(3))[0] > MIN_DELTA_E


def test_the_threshold_rejects_matplotlibs_default_colours():
    """The check can fail: the first five tab10 colours (red next to green, blue next to purple)
    are confusable under both deficiencies."""
    tab10 = [to_hex(c).upper() for c in plt.get_cmap("tab10").colors[:5]]
    for matrix in MACHADO_2009.values():
        assert _closest_pair(tab10, matrix)[0] < MIN_DELTA_E


def _data_lines(fig):
    """(axes, line) of every line drawn as data (not a zero line or a reference grid)."""
    for ax in fig.axes:
        for line in ax.get_lines():
            if len(line.get_xdata()) > 1 or line.get_marker() not in ("None", "", None):
                yield ax, line


def _figures():
    p = fl.load_parameters("table1_calibrated")
    r = fl.run_scenario("fig5", t_final=0.3)
    modes = fl.hub_beam_modes(p, 3)
    models = {"1 mode": fl.arm_model(p, 1), "3 modes": fl.arm_model(p, 3)}
    roots = fl.characteristic_roots(p.inertia_ratio, 4)
    yield "characteristic", plots.plot_characteristic(p.inertia_ratio, roots).figure
    yield "mode shapes", plots.plot_mode_shapes(modes)[0].figure
    yield "frequency vs hub", plots.plot_frequency_vs_hub(p).figure
    yield "flexible response", plots.plot_flexible_response(models).figure
    yield "run", plots.plot_run(r)[0]
    yield "error law", plots.plot_error_law(0.5)[0].figure
    from flexarm_lib.widgets import DeltaFrequencyExplorer, HubInertiaExplorer
    yield "hub explorer", HubInertiaExplorer(p).fig
    yield "delta explorer", DeltaFrequencyExplorer().fig


def test_every_figure_uses_the_palette_and_tells_lines_apart_by_more_than_colour():
    allowed = set(plots.PALETTE) | {plots.REFERENCE, "#000000", "#FFFFFF"}
    for name, fig in _figures():
        lines = list(_data_lines(fig))
        assert lines, name
        for _, line in lines:
            assert to_hex(line.get_color()).upper() in {c.upper() for c in allowed}, \
                f"{name}: line {line.get_label()!r} in {to_hex(line.get_color())}, not the course palette"
        for ax in fig.axes:
            labelled = [l for a, l in lines if a is ax and not l.get_label().startswith("_")]
            for a, b in itertools.combinations(labelled, 2):
                cue = lambda l: (str(l.get_linestyle()), str(l.get_marker()))  # noqa: E731
                assert cue(a) != cue(b), f"{name}: {a.get_label()!r} and {b.get_label()!r} differ in colour only"
        plt.close(fig)


def test_importing_the_plots_sets_the_course_colours_as_matplotlibs_defaults():
    assert [to_hex(f"C{i}").upper() for i in range(len(plots.PALETTE))] == [c.upper() for c in plots.PALETTE]


def test_the_animation_uses_the_palette_and_labels_its_controls():
    assert [c.upper() for c in fl.animation.ARM_COLOURS] == [c.upper() for c in plots.PALETTE[:4]]
    p = fl.load_parameters("table1_calibrated")
    runs = {"SMC": fl.run_scenario("fig5", controller="SMC", substeps=2, t_final=0.2),
            "SMCDE": fl.run_scenario("fig5", substeps=2, t_final=0.2)}
    page = fl.arm_animation_html(runs, fl.arm_model(p, 3), fps=10)
    assert 'aria-label="animation time"' in page
    assert 'role="img"' in page and "2 side by side (SMC, SMCDE)" in page
