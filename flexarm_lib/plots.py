"""Figures of the course. Each function draws on a given (or new) Axes and returns the artists
it made, so that widgets can update them in place.

One course style: the colours are the Okabe-Ito palette (:data:`PALETTE`), which stays apart
under the common colour-vision deficiencies, and lines that a figure tells apart differ in line
style or marker too (:func:`style`), never in colour alone. Importing this module sets the
style as matplotlib's defaults (:func:`use_course_style`), so ``"C0"``... ``"C6"`` and the default
line cycle of a notebook's own figures are the same palette.
"""
from __future__ import annotations

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from cycler import cycler

from .exceptions import FlexarmError, UnknownNameError
from .models import ArmModel, flexible_frequency_response
from .modes import ModeSet, characteristic_function, clamped_free_roots, frequencies_vs_hub_inertia, pinned_free_roots
from .parameters import ArmParameters

__all__ = ["OKABE_ITO", "PALETTE", "LINESTYLES", "MARKERS", "REFERENCE", "style", "course_rc",
           "use_course_style", "plot_characteristic", "plot_mode_shapes", "plot_frequency_vs_hub",
           "plot_flexible_response", "plot_run", "plot_sweep_map", "plot_error_law",
           "plot_batch", "map_axes"]


#: Okabe and Ito (2008), *Color Universal Design*: eight colours meant to stay distinct for
#: people with protanopia, deuteranopia or tritanopia (sRGB hex)
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky blue": "#56B4E9", "bluish green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "reddish purple": "#CC79A7"}
#: the course's colours for data lines, in order; yellow is left out (too faint on white for a line)
PALETTE = tuple(OKABE_ITO[n] for n in ("blue", "vermillion", "bluish green", "reddish purple", "orange",
                                       "sky blue", "black"))
#: a line style per palette colour: a second cue for every pair of lines
LINESTYLES = ("-", "--", "-.", ":", (0, (6, 1.5, 1, 1.5, 1, 1.5)), (0, (9, 2.5)), (0, (1, 1)))
#: a marker per palette colour, for points and for curves told apart by markers
MARKERS = ("o", "s", "^", "D", "v", "P", "X")
#: grey of reference lines that are not a data series (a true signal against its estimate)
REFERENCE = "#595959"


def style(i: int) -> dict:
    """Colour and line style of the i-th line of a figure (cyclic), as keyword arguments."""
    return {"color": PALETTE[i % len(PALETTE)], "linestyle": LINESTYLES[i % len(LINESTYLES)]}


def course_rc() -> dict:
    """The course style as matplotlib rcParams: the palette with its line styles as the line
    cycle (so ``"C0"`` ... ``"C6"`` are the palette) and viridis, which is colour-blind safe
    and ordered in lightness, as the colour map."""
    return {"axes.prop_cycle": cycler(color=list(PALETTE)) + cycler(linestyle=list(LINESTYLES)),
            "image.cmap": "viridis"}


def use_course_style() -> None:
    """Make the course style matplotlib's default (done once when this module is imported)."""
    mpl.rcParams.update(course_rc())


use_course_style()


def _axes(ax, figsize=(6, 3.5)):
    if ax is None:
        _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def plot_characteristic(ratio: float, roots=None, lam_max: float | None = None, ax=None):
    """The scaled characteristic function of :func:`~flexarm_lib.modes.characteristic_function`
    against lambda = beta l, with its roots marked.

    lam_max defaults to 12, or to a little past the largest root when roots are given, so that
    every marked root lies on the drawn curve.
    """
    ax = _axes(ax)
    if lam_max is None:
        lam_max = 12.0 if roots is None or len(roots) == 0 else max(12.0, float(np.max(roots)) + 1.0)
    lam = np.linspace(0.05, lam_max, 1200)
    ax.plot(lam, characteristic_function(lam, ratio), lw=1.5, label=f"r = {ratio:.3g}", **style(0))
    ax.axhline(0, color="k", lw=0.6)
    if roots is not None:
        ax.plot(roots, np.zeros_like(roots), ls="none", marker=MARKERS[1], color=PALETTE[1], label="roots")
    ax.set_xlabel(r"$\lambda = \beta l$")
    ax.set_ylabel("scaled characteristic function")
    ax.legend(loc="upper right")
    return ax


def plot_mode_shapes(modes: ModeSet, ax=None, n_points: int = 200):
    """phi_i(x) of the flexible modes, normalised as in (2); returns (ax, lines)."""
    ax = _axes(ax)
    x = np.linspace(0, modes.params.length, n_points)
    shapes = modes.shape(x)
    lines = [ax.plot(x, shapes[i], lw=1.8, **style(i),
                     label=rf"$\phi_{i + 1}$, {modes.frequency_hz[i]:.2f} Hz")[0]
             for i in range(modes.n_modes)]
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("x [m] (hub at 0)")
    ax.set_ylabel(r"$\phi_i(x)$")
    ax.legend(loc="best", fontsize=8)
    return ax, lines


def plot_frequency_vs_hub(params: ArmParameters, n_modes: int = 3, ax=None, marks=None):
    """omega_i against the hub inertia (log axis) between the clamped and pinned limits.

    Parameters
    ----------
    marks : dict, optional
        label -> hub inertia [kg m^2] to mark with a vertical line (e.g. printed, calibrated).
    """
    ax = _axes(ax, (6.5, 4))
    scale = params.mass_per_length * params.length**3
    hub = np.logspace(-4, 3, 200) * scale
    w = frequencies_vs_hub_inertia(params, hub, n_modes)
    wc = clamped_free_roots(n_modes) ** 2 * params.frequency_scale
    wp = pinned_free_roots(n_modes) ** 2 * params.frequency_scale
    for i in range(n_modes):
        ax.semilogx(hub, w[:, i], color=PALETTE[i], ls="-", marker=MARKERS[i], markevery=(4 * i, 25), ms=4,
                    lw=1.8, label=rf"$\omega_{i + 1}$")
        ax.axhline(wc[i], color=PALETTE[i], ls=":", lw=0.8)
        ax.axhline(wp[i], color=PALETTE[i], ls="--", lw=0.8)
    for j, (label, value) in enumerate((marks or {}).items()):
        ax.axvline(value, color="0.3", ls="-.", lw=0.8)
        ax.annotate(label, (value, ax.get_ylim()[1] * (0.9 - 0.08 * j)), fontsize=8,
                    xytext=(3, 0), textcoords="offset points")
    ax.set_yscale("log")
    ax.set_xlabel(r"hub inertia $I_h$ [kg m$^2$]")
    ax.set_ylabel(r"$\omega_i$ [rad/s]")
    ax.set_title("dashed: pinned-free limit, dotted: clamped-free limit", fontsize=9)
    ax.legend(loc="lower left")
    return ax


def plot_flexible_response(models: dict[str, ArmModel], omega=None, output: str = "tip", ax=None):
    """Magnitude of the flexible part of the torque-to-output response for several models."""
    ax = _axes(ax, (6.5, 3.8))
    if omega is None:
        omega = np.logspace(0, 3.5, 2000)
    for i, (label, model) in enumerate(models.items()):
        resp = flexible_frequency_response(model, omega, output)
        ax.loglog(omega, np.abs(resp), lw=1.5, label=label, **style(i))
    ax.set_xlabel(r"$\omega$ [rad/s]")
    unit = "m/(N m)" if output == "tip" else "rad/(N m)"
    ax.set_ylabel(f"|flexible {output} / torque| [{unit}]")
    ax.legend(loc="lower left", fontsize=8)
    return ax


def plot_run(result, axes=None, panels=("tip", "u", "d_est", "error"), t_max=None,
             title: str | None = None, tip_scale: float = 1e3, elastic: bool = True):
    """The paper's panels for one run: (a) tip displacement [mm], (b) control torque,
    (c) disturbance and its estimate, (d) estimation error d - d_est. Returns (fig, lines)
    with lines a dict panel -> list of Line2D (for in-place updates: the explorer of notebook
    05 draws its panels with this function once and then only moves the lines).

    ``elastic`` adds the elastic part of the tip deflection to the tip panel."""
    known = ("tip", "u", "d_est", "error")
    if isinstance(panels, str) or not isinstance(panels, (tuple, list)) or not panels:
        raise FlexarmError(f"panels must be a non-empty sequence of {', '.join(known)}, got {panels!r}")
    for panel in panels:
        if not isinstance(panel, str) or panel not in known:
            raise UnknownNameError(f"unknown panel {panel!r}; use tip, u, d_est or error")
    if axes is None:
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.9 * len(panels) + 0.6),
                                 sharex=True, layout="constrained")
        axes = np.atleast_1d(axes)
    fig = axes[0].figure
    t = result.t
    lines = {}
    for ax, panel in zip(axes, panels):
        if panel == "tip":
            lines[panel] = ax.plot(t, result.tip * tip_scale, lw=1.0, label="tip $y_t$", **style(0))
            if elastic:
                lines[panel] += ax.plot(t, result.vibration * tip_scale, lw=0.8, **style(1),
                                        alpha=0.8, label=r"elastic part $\sum\phi_i(l)q_i$")
                ax.legend(loc="upper right", fontsize=7)
            ax.set_ylabel("tip [mm]")
        elif panel == "u":
            lines[panel] = ax.plot(t, result.u, lw=0.6, **style(0))
            ax.set_ylabel("torque u [N m]")
        elif panel == "d_est":
            lines[panel] = ax.plot(t, result.d, lw=1.2, color=REFERENCE, ls="-", label="d (true)")
            lines[panel] += ax.plot(t, result.d_est, lw=0.9, color=PALETTE[2], ls="--", label=r"$d_{est}$")
            ax.set_ylabel("d [N m]")
            ax.legend(loc="upper right", fontsize=7)
        elif panel == "error":
            lines[panel] = ax.plot(t, result.d - result.d_est, lw=0.7, **style(0))
            ax.set_ylabel(r"$d - d_{est}$ [N m]")
        else:
            raise UnknownNameError(f"unknown panel {panel!r}; use tip, u, d_est or error")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    if t_max is not None:
        axes[-1].set_xlim(0, t_max)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig, lines


def plot_sweep_map(result, metric: str, ax=None, scale: float = 1.0, label: str | None = None,
                   vmin=None, vmax=None, nyquist: bool = True, delta_limit: float | None = None,
                   marks: dict | None = None):
    """A (delta, frequency) map of one sweep metric, log colour scale, delta in ms.

    Diverged cases are hatched grey; the Nyquist line f = 1 / (2 delta) and an optional
    vertical line at ``delta_limit`` [s] mark where sampling theory says the loop must fail.
    ``marks`` maps a label to a point (delta [s], f [Hz]) to mark, e.g.
    :func:`~flexarm_lib.scenarios.operating_points` for the paper's experiments.
    """
    from matplotlib.colors import LogNorm
    ax = _axes(ax, (5, 3.8))
    d_ms = result.delta * 1e3
    z = np.ma.masked_invalid(result[metric] * scale).T
    z = np.ma.masked_less_equal(z, 0)
    mesh = ax.pcolormesh(d_ms, result.frequency_hz, z, shading="nearest",
                         norm=LogNorm(vmin=vmin, vmax=vmax), cmap="viridis")
    if result.diverged.any():
        ax.contourf(d_ms, result.frequency_hz, result.diverged.T.astype(float), levels=[0.5, 1.5],
                    colors="none", hatches=["xx"])
    if delta_limit is not None:
        ax.axvline(delta_limit * 1e3, color=PALETTE[1], lw=2.0, ls=":")
    map_axes(ax, d_ms, result.frequency_hz, marks, nyquist)
    ax.set_ylabel("f [Hz]")
    ax.figure.colorbar(mesh, ax=ax, label=label or metric)
    return ax


def map_axes(ax, d_ms, frequency_hz, marks: dict | None = None, nyquist: bool = True):
    """The frame of a (delta, f) map: log axes over the grid (delta in ms, f in Hz), the
    Nyquist line f = 1/(2 delta) dashed white, and ``marks`` (label -> (delta [s], f [Hz]))
    starred, as :func:`plot_sweep_map` and the live map of :mod:`~flexarm_lib.widgets` draw it."""
    d_ms = np.asarray(d_ms, dtype=float)
    frequency_hz = np.asarray(frequency_hz, dtype=float)
    if nyquist:
        dd = np.geomspace(d_ms.min(), d_ms.max(), 100)
        ax.plot(dd, 1e3 / (2 * dd), color="w", lw=1.2, ls="--")
    for name, (delta, f_hz) in (marks or {}).items():
        ax.plot(delta * 1e3, f_hz, marker="*", ms=11, color="w", mec="k", mew=0.8, ls="none")
        ax.annotate(name, (delta * 1e3, f_hz), xytext=(6, 2), textcoords="offset points",
                    fontsize=8, color="w", fontweight="bold")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(d_ms.min(), d_ms.max())
    ax.set_ylim(frequency_hz.min(), frequency_hz.max())
    ax.set_xlabel(r"$\delta$ [ms]")


def plot_error_law(amplitude: float, orders=(0, 1, 2), ax=None, x=None):
    """RMS continuous estimation error / A against w delta: the law, total and its hold part."""
    from .errorlaw import estimation_error_law
    ax = _axes(ax, (6, 4))
    if x is None:
        x = np.geomspace(1e-3, 3.0, 300)
    lines = {}
    for n in orders:
        law = estimation_error_law(amplitude, x, 1.0, n)
        lines[n], = ax.loglog(x, law["total"] / amplitude, lw=1.5, label=f"law, order {n}", **style(n))
    hold = estimation_error_law(amplitude, x, 1.0, 1)["hold"]
    ax.loglog(x, hold / amplitude, color="k", ls=":", lw=1.0, label=r"hold alone, $\omega\delta/\sqrt{24}$")
    ax.set_xlabel(r"$\omega\delta$ [rad]")
    ax.set_ylabel("RMS$(d - d_{est})$ / A")
    return ax, lines


#: how each batch axis is labelled and scaled on a plot: name -> (label, scale)
_AXIS_LABELS = {"delta": (r"$\delta$ [ms]", 1e3), "frequency_hz": ("f [Hz]", 1.0),
                "amplitude": ("amplitude [N m]", 1.0), "t_start": ("step time [s]", 1.0),
                "k": ("k [N m]", 1.0), "taylor_order": ("Taylor order n", 1.0),
                "jump_threshold": ("jump guard [N m]", 1.0), "boundary": (r"layer $\Phi$", 1.0),
                "torque_limit": ("torque limit [N m]", 1.0), "controller": ("controller", 1.0)}


def _axis_ticks(name, values):
    label, scale = _AXIS_LABELS.get(name, (name, 1.0))
    none = {"jump_threshold": "none", "boundary": "sgn", "torque_limit": "none"}.get(name, "none")
    ticks = [none if v is None else (f"{v * scale:.3g}" if isinstance(v, (int, float, np.number))
                                     else str(v)) for v in values]
    return label, scale, ticks


def plot_batch(result, metric: str = "vibration_rms", ax=None, scale: float = 1.0,
               label: str | None = None, annotate: bool | None = None, log: bool = True,
               vmin: float | None = None, vmax: float | None = None, fmt: str = ".3g", **kwargs):
    """One metric of a :class:`~flexarm_lib.batch.BatchResult` over its free axes.

    Two axes (delta, frequency_hz): :func:`plot_sweep_map`. Two other axes: a map with one cell
    per case (log colour scale; diverged cases hatched), the values written in the cells when
    there are few (format ``fmt``). One axis: a curve. Select down to one or two axes first with
    ``.sel()``. ``log=False`` uses a linear colour scale from ``vmin`` to ``vmax``.
    """
    names = list(result.axes)
    if names == ["delta", "frequency_hz"]:
        return plot_sweep_map(result, metric, ax=ax, scale=scale, label=label, **kwargs)
    z = np.asarray(result[metric], dtype=float) * scale
    if len(names) == 1:
        ax = _axes(ax, (5, 3.2))
        name = names[0]
        values = result.axes[name]
        axis_label, axis_scale, ticks = _axis_ticks(name, values)
        numeric = values.dtype.kind in "fi"
        x = values * axis_scale if numeric else np.arange(len(values))
        ax.plot(x, z, ms=4, **{"marker": MARKERS[0], **style(0), **kwargs})
        if not numeric:
            ax.set_xticks(x, ticks)
        elif name == "delta":
            ax.set_xscale("log")
        ax.set_xlabel(axis_label)
        ax.set_ylabel(label or metric)
        ax.grid(alpha=0.3)
        return ax
    if len(names) != 2:
        raise FlexarmError(f"plot needs one or two free axes, this result has {names}: select the "
                         f"others first, e.g. result.sel({names[0]}=...)")
    from matplotlib.colors import LogNorm
    ax = _axes(ax, (5.5, 3.6))
    (yname, yvals), (xname, xvals) = result.axes.items()
    ylabel, _, yticks = _axis_ticks(yname, yvals)
    xlabel, _, xticks = _axis_ticks(xname, xvals)
    if log:
        masked = np.ma.masked_less_equal(np.ma.masked_invalid(z), 0)
        positive = masked.compressed()
        lo = vmin if vmin is not None else (positive.min() if positive.size else None)
        hi = vmax if vmax is not None else (positive.max() if positive.size else None)
        norm = LogNorm(vmin=lo, vmax=hi) if lo is not None and hi is not None and hi > lo else None
        mesh = ax.pcolormesh(np.arange(len(xvals)), np.arange(len(yvals)), masked, shading="nearest",
                             norm=norm, cmap="viridis")
    else:
        masked = np.ma.masked_invalid(z)
        mesh = ax.pcolormesh(np.arange(len(xvals)), np.arange(len(yvals)), masked, shading="nearest",
                             vmin=vmin, vmax=vmax, cmap="viridis")
    if result.diverged.any():
        ax.contourf(np.arange(len(xvals)), np.arange(len(yvals)), result.diverged.astype(float),
                    levels=[0.5, 1.5], colors="none", hatches=["xx"])
    if annotate if annotate is not None else z.size <= 64:
        for (i, j), v in np.ndenumerate(z):
            if np.isfinite(v):       # white on the colours, black on the blank (zero) cells
                ax.text(j, i, format(v, fmt), ha="center", va="center", fontsize=7,
                        color="w" if (v > 0 or not log) else "k")
    ax.set_xticks(np.arange(len(xvals)), xticks)
    ax.set_yticks(np.arange(len(yvals)), yticks)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.figure.colorbar(mesh, ax=ax, label=label or metric)
    return ax
