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
