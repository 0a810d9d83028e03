"""Interactive explorers for the notebooks.

Each explorer is three layers: explicit ipywidgets (``continuous_update=False``), a plain
function that turns slider values into the data to draw (tested without a browser), and an
``update`` that moves the existing matplotlib artists to that data and shows the figure again.
A callback that fails prints its error in the explorer's output area and the explorer keeps
working.
"""
from __future__ import annotations

import base64
import dataclasses
import io
import math

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from . import defaults
from ._checks import choice, finite_number, instance, integer
from .controllers import CONTROLLERS
from .estimators import DEFAULT_BANDWIDTH
from .exceptions import FlexarmError, UnknownSettingError
from .metrics import validity_warnings
from .modes import hub_beam_modes
from .parameters import ArmParameters
from .plots import PALETTE, map_axes, plot_run, style
from .scenarios import operating_points
from .settings import setting_names

__all__ = ["EstimatorExplorer", "NOT_RUNNING", "ExplorerWidget", "Explorer", "hub_inertia_view",
           "HubInertiaExplorer", "EXPLORER_DEFAULTS", "EXPLORER_T_FINAL",
           "EXPLORER_WINDOW", "slider_value", "explorer_run", "nice_limit",
           "readable_unit", "explorer_title", "metrics_html", "DeltaFrequencyExplorer", "EXPLORER_RANGES",
           "MapExplorer", "MAP_DEFAULTS", "map_grid", "map_run", "map_layer_limit",
           "explorer_page"]


#: what a notebook shows for an explorer before its kernel runs (no widget state is saved)
NOT_RUNNING = ("Explorer: run the notebook (Run > Run All Cells) to start it; until then this is "
               "a still of its first figure.")


class ExplorerWidget(W.VBox):
    """The assembled explorer. Shown by a running kernel, it is the live widget; a notebook
    opened before running (untrusted, or without saved widget state) falls back to the other
    entries of its display bundle: a still PNG of the figure and a plain-text line saying how to
    start it, never the ``VBox(children=...`` repr of the widget tree."""

    def __init__(self, children, still=None):
        super().__init__(children)
        self._still = still

    def __repr__(self) -> str:
        return NOT_RUNNING

    def _repr_mimebundle_(self, **kwargs):
        bundle = super()._repr_mimebundle_(**kwargs) or {}
        bundle["text/plain"] = NOT_RUNNING
        png = self._still() if callable(self._still) else None
        if png:
            bundle["image/png"] = base64.b64encode(png).decode("ascii")
        return bundle


class Explorer:
    """Base: a figure drawn once, widgets, and an error-safe update wired with
    ``interactive_output``. Subclasses define ``controls`` (dict name -> widget),
    ``draw(**values)`` and may override ``layout``."""

    def __init__(self):
        # the figure is shown as a PNG in an Image widget that each update overwrites: one
        # render per change (the inline backend's display() would render twice, for its tight
        # bounding box) and no flicker of a cleared output
        self.image = W.Image(format="png", layout=W.Layout(width="100%", max_width="1000px"))
        self.image.add_class("flexarm-figure")
        self.stale = False
        self.message = W.HTML()
        self.error: str | None = None
        self.n_updates = 0
        self._wired = False

    def _safe_update(self, **values):
        if getattr(self, "_holding", False):
            return
        try:
            self.notice = ""
            self.draw(**values)
            self.error = None
            self.message.value = self.notice          # a warning about the new values, or nothing
        except Exception as exc:  # shown to the student, never raised into the widget loop
            self.error = f"{type(exc).__name__}: {exc}"
            self.message.value = (f"<pre style='color:#b00020'>Could not update: "
                                  f"{self.error}</pre>")
            self.mark_stale(True)
            return
        self.mark_stale(False)
        self.n_updates += 1
        self.image.value = self.render()

    #: CSS class an explorer's parts carry while they show results older than the sliders
    STALE = "flexarm-stale"

    def stale_parts(self) -> list:
        """The widgets whose content belongs to the last good slider values."""
        return [self.image]

    def mark_stale(self, stale: bool) -> None:
        """Grey out (and mark with the class ``flexarm-stale``) the figure and metrics after a
        failed update, so that nobody reads old numbers as new; cleared by the next good one."""
        self.stale = stale
        for part in self.stale_parts():
            if stale:
                part.add_class(self.STALE)
                part.layout.opacity = "0.35"
            else:
                part.remove_class(self.STALE)
                part.layout.opacity = "1"

    def dynamic_artists(self) -> list:
        """Artists that change at every update (lines, titles, legends); the rest of each panel
        (axes, ticks, labels) is cached and drawn again only when that panel's limits or labels
        change."""
        return []

    @staticmethod
    def _panel_key(ax):
        return (ax.get_xlim(), ax.get_ylim(), ax.get_ylabel(), ax.get_xlabel())

    def _bands(self):
        """One horizontal band of the figure per panel (display coordinates), split halfway
        between neighbouring panels, so that a panel and its tick labels can be redrawn alone."""
        from matplotlib.transforms import Bbox
        axes = sorted(self.fig.axes, key=lambda a: -a.get_position().y0)
        w, h = self.fig.bbox.width, self.fig.bbox.height
        edges = [h]
        for upper, lower in zip(axes, axes[1:]):
            edges.append(0.5 * (upper.get_position().y0 + lower.get_position().y1) * h)
        edges.append(0.0)
        return {ax: Bbox([[0, edges[k + 1]], [w, edges[k]]]) for k, ax in enumerate(axes)}

    def render(self) -> bytes:
        """The figure as PNG bytes, as the Image widget shows it.

        Blitting, panel by panel: the static part of each panel (frame, ticks, labels) is kept
        as a cached image of its band of the figure; an update restores the bands whose limits
        and labels did not change, redraws only the panels whose did, and draws the
        :meth:`dynamic_artists` on top. The result is the figure a full redraw gives (a test
        compares them pixel by pixel). The PNG is encoded with fast compression (level 1).
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from PIL import Image

        canvas = self.fig.canvas if isinstance(self.fig.canvas, FigureCanvasAgg) \
            else FigureCanvasAgg(self.fig)
        dynamic = [a for a in self.dynamic_artists() if a is not None]
        cache = getattr(self, "_background", None)
        if cache is None or canvas.get_width_height() != cache["size"]:
            for a in dynamic:
                a.set_visible(False)
            for ax in self.fig.axes:
                ax.set_visible(False)
            canvas.draw()                               # the empty figure: each band's blank
            bands = self._bands()
            blank = {ax: canvas.copy_from_bbox(b) for ax, b in bands.items()}
            for ax in self.fig.axes:
                ax.set_visible(True)
            canvas.draw()
            cache = {"size": canvas.get_width_height(), "bands": bands, "blank": blank,
                     "panel": {ax: (self._panel_key(ax), canvas.copy_from_bbox(b))
                               for ax, b in bands.items()}}
            self._background = cache
            for a in dynamic:
                a.set_visible(True)
        renderer = canvas.get_renderer()
        hidden = [a for a in dynamic if a.get_visible()]
        for ax, (key, region) in list(cache["panel"].items()):
            if self._panel_key(ax) == key:
                canvas.restore_region(region)
                continue
            for a in hidden:
                a.set_visible(False)
            canvas.restore_region(cache["blank"][ax])
            ax.draw(renderer)
            cache["panel"][ax] = (self._panel_key(ax), canvas.copy_from_bbox(cache["bands"][ax]))
            for a in hidden:
                a.set_visible(True)
        for a in dynamic:
            a.draw(renderer)
        rgba = np.asarray(canvas.buffer_rgba())
        buf = io.BytesIO()
        Image.fromarray(rgba[..., :3]).save(buf, format="png", compress_level=1)
        return buf.getvalue()

    def controls_row(self) -> W.Widget:
        """The row above the figure; subclasses arrange their controls here."""
        return W.HBox(list(self.controls.values()))

    def widget(self) -> W.Widget:
        """The assembled explorer (controls, message area, figure) wired to ``draw``."""
        out = W.interactive_output(self._safe_update, self.controls)
        self._wired = True
        self._fit_image()
        return ExplorerWidget([self.controls_row(), self.message, self.image, out],
                              still=lambda: self.image.value)

    def _fit_image(self) -> None:
        """The figure takes the page's width, up to its own pixel width (never blurred by
        upscaling)."""
        self.image.layout.max_width = f"{int(self.fig.get_figwidth() * self.fig.dpi)}px"

    def set(self, **values):
        """Set slider values programmatically (as a student would, or a preset button) and
        redraw once, however many sliders moved."""
        changed = False
        self._holding = True                   # the sliders' observers wait for the last one
        try:
            for name, value in values.items():
                changed |= self.controls[name].value != value
                self.controls[name].value = value
        finally:
            self._holding = False
        if changed or not self._wired:
            self._safe_update(**{n: w.value for n, w in self.controls.items()})


def hub_inertia_view(params: ArmParameters, hub_inertia: float, n_modes: int = 3,
                     n_points: int = 200) -> dict:
    """Data of the hub-inertia explorer: mode shapes and frequencies for one hub inertia.

    Returns
    -------
    dict with ``x`` [m], ``shapes`` (n_modes, n_points), ``omega`` [rad/s], ``beta_l``.
    """
    instance("params", params, ArmParameters, FlexarmError, "an ArmParameters (load_parameters)")
    hub_inertia = finite_number("hub_inertia", hub_inertia, FlexarmError, positive=True, unit="kg m^2")
    n_points = integer("n_points", n_points, 2, 100_000)
    p = dataclasses.replace(params, hub_inertia=hub_inertia)
    modes = hub_beam_modes(p, n_modes)
    x = np.linspace(0, p.length, n_points)
    shapes = modes.shape(x) / np.sqrt(p.total_inertia / (p.mass_per_length * p.length))
    return {"x": x, "shapes": shapes, "omega": modes.omega, "beta_l": modes.beta_l}


class HubInertiaExplorer(Explorer):
    """Slide the hub inertia and watch the mode shapes and frequencies move between the
    pinned-free (I_h = 0) and clamped-free (I_h -> infinity) limits."""

    def __init__(self, params: ArmParameters, n_modes: int = 3):
        instance("params", params, ArmParameters, FlexarmError, "an ArmParameters (load_parameters)")
        n_modes = integer("n_modes", n_modes, 1, 10)
        super().__init__()
        self.params, self.n_modes = params, n_modes
        self.controls = {"hub_inertia": W.FloatLogSlider(
            value=max(params.hub_inertia, 1e-6), base=10, min=-6, max=1, step=0.05,
            description="I_h [kg m²]", readout_format=".2e", continuous_update=False,
            style={"description_width": "initial"}, layout=W.Layout(width="480px"))}
        self.fig, self.ax = plt.subplots(figsize=(6.5, 3.4))
        self.fig.subplots_adjust(left=0.12, right=0.97, top=0.9, bottom=0.15)
        plt.close(self.fig)
        data = hub_inertia_view(params, self.controls["hub_inertia"].value, n_modes)
        self.lines = [self.ax.plot(data["x"], s, lw=1.8, **style(i))[0] for i, s in enumerate(data["shapes"])]
        self.ax.axhline(0, color="k", lw=0.6)
        self.ax.set_xlabel("x [m]")
        self.ax.set_ylabel(r"$\phi_i(x)\,/\,\sqrt{I_t/(\rho A l)}$")
        self.ax.set_ylim(-2.5, 2.5)
        self.title = self.ax.set_title("", y=1.0, pad=6)   # fixed: blitting draws it alone

    def dynamic_artists(self) -> list:
        return [*self.lines, self.title, self.ax.get_legend()]

    def draw(self, hub_inertia: float):
        data = hub_inertia_view(self.params, hub_inertia, self.n_modes)
        for line, shape in zip(self.lines, data["shapes"]):
            line.set_ydata(shape)
        for line, w in zip(self.lines, data["omega"]):
            line.set_label(f"{w / (2 * np.pi):.2f} Hz")
        self.ax.legend(loc="upper left", fontsize=8)
        self.title.set_text(f"I_h = {hub_inertia:.3g} kg m², omega_1 = {data['omega'][0]:.2f} rad/s")
        return data


# --------------------------------------------------------------------------------------------
# the delta / frequency explorer (notebook 05 and the Voila app)
# --------------------------------------------------------------------------------------------
#: default slider values: the Fig. 5 experiment
EXPLORER_DEFAULTS = {"delta_ms": 1.0, "frequency_hz": 4.15, "amplitude": 0.5, "taylor_order": 1,
                     "boundary": 0.05, "controller": "SMCDE"}
#: the explorer's ranges, one source for its sliders and for explorer_run's checks (a value the
#: sliders cannot reach is refused, not clipped by the widget without a word)
EXPLORER_RANGES = {"delta_ms": (0.1, 20.0), "frequency_hz": (0.5, 40.0), "amplitude": (0.0, 1.0),
                   "boundary": (0.0, 0.5), "taylor_order": (0, 3),
                   "estimator_bandwidth": (10.0, 3000.0)}
EXPLORER_T_FINAL = 2.0          # s: long enough for the estimator and a metric window
EXPLORER_WINDOW = (1.0, 2.0)    # s
_MAX_POINTS = 3000              # points per drawn line


def slider_value(name: str, value, lo: float, hi: float, rel: float = 1e-9) -> float:
    """A slider value checked against [lo, hi], snapped onto the end it misses by rounding.

    A log slider's ends are computed as 10**log10(x) (for 20 that is 20.000000000000004), so a
    value within ``rel`` of an end is that end; anything further out is refused with the name
    and the range.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value):
        raise FlexarmError(f"{name} must be a number in [{lo:g}, {hi:g}], got {value!r}")
    value = float(value)
    tol = rel * max(abs(lo), abs(hi), 1.0)
    if lo - tol <= value < lo:
        value = lo
    elif hi < value <= hi + tol:
        value = hi
    if not lo <= value <= hi:
        raise FlexarmError(f"{name} must be in [{lo:g}, {hi:g}], got {value!r}")
    return value


def explorer_run(delta_ms: float = 1.0, frequency_hz: float = 4.15, amplitude: float = 0.5,
                 taylor_order: int = 1, boundary: float = 0.05, controller: str = "SMCDE",
                 estimator_bandwidth: float | None = None):
    """The simulation behind the explorer: Fig. 5's arm and gains, the arm at rest on its
    target (so that everything it shows is the disturbance's doing), 2 s.

    Parameters
    ----------
    delta_ms : float
        Estimation and control period [ms], 0.1 .. 20.
    frequency_hz : float
        Disturbance frequency [Hz], 0.5 .. 40.
    amplitude : float
        Disturbance amplitude [N m], 0 .. 1 (the slider's range).
    taylor_order : int
        0 .. 3 (SMCDE only).
    boundary : float
        Boundary-layer width, 0 .. 0.5; 0 means the signum.
    controller : str
        A name of :data:`~flexarm_lib.controllers.CONTROLLERS` ("SMC", "SMCDE", "SMCPE", "DOB",
        "ESO", "UDE", or one you registered).
    estimator_bandwidth : float or None
        The knob of DOB, ESO and UDE [rad/s], 10 .. 3000 (None: their default).

    Returns
    -------
    (SimulationResult, dict of metrics over the window)
    """
    from .scenarios import run_scenario

    given = {"delta_ms": delta_ms, "frequency_hz": frequency_hz, "amplitude": amplitude,
             "boundary": boundary}
    values = {name: slider_value(name, value, *EXPLORER_RANGES[name]) for name, value in given.items()}
    delta_ms, frequency_hz, amplitude, boundary = (values[n] for n in
                                                  ("delta_ms", "frequency_hz", "amplitude", "boundary"))
    if estimator_bandwidth is not None:
        estimator_bandwidth = slider_value("estimator_bandwidth", estimator_bandwidth,
                                           *EXPLORER_RANGES["estimator_bandwidth"])
    taylor_order = integer("taylor_order", taylor_order, *EXPLORER_RANGES["taylor_order"])
    controller = choice("controller", controller, CONTROLLERS)
    delta = delta_ms * 1e-3
    n = int(EXPLORER_T_FINAL / delta)
    substeps = int(max(1, min(10, 8000 // n)))
    # the sliders a controller declares a setting for (the others do not apply to it)
    offered = {"delta": delta, "taylor_order": int(taylor_order),
               "boundary": None if boundary == 0 else float(boundary),
               "estimator_bandwidth": estimator_bandwidth}
    declared = setting_names(CONTROLLERS[controller].Settings)
    settings = {k: v for k, v in offered.items()
                if k in declared and not (k == "estimator_bandwidth" and v is None)}
    result = run_scenario(
        "fig5", substeps=substeps, controller=controller, x0_q0=0.0, t_final=EXPLORER_T_FINAL,
        window=EXPLORER_WINDOW, **settings,
        disturbance={"kind": "sine", "amplitude": float(amplitude), "frequency_hz": float(frequency_hz)})
    return result, result.metrics(window=EXPLORER_WINDOW)


def nice_limit(peak: float) -> float:
    """The smallest of 1, 2, 2.5, 5 (times a power of ten) above ``peak`` with a 5 % margin:
    symmetric axis limits that change only when the data leave them, so that most slider moves
    redraw the lines on the cached background instead of the whole figure."""
    peak = float(peak) * 1.05
    if not math.isfinite(peak) or peak <= 0:
        return 1.0
    base = 10.0 ** math.floor(math.log10(peak))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * base >= peak:
            return m * base
    return 10.0 * base


def readable_unit(values, unit: str) -> tuple[str, float]:
    """(unit label, scale) that keeps the largest |value| between about 0.1 and 1000:
    m -> mm or um, N m -> mN m where the values are that small."""
    peak = float(np.nanmax(np.abs(values))) if np.size(values) else 0.0
    if unit == "m":
        return ("µm", 1e6) if peak < 1e-4 else ("mm", 1e3)
    if unit == "N m":
        return ("mN m", 1e3) if peak < 0.1 else ("N m", 1.0)
    return unit, 1.0


def explorer_title(values: dict) -> str:
    """The figure title, with the values as the sliders show them (3 significant digits)."""
    law = "sgn" if values["boundary"] == 0 else f"sat(s/{values['boundary']:.3g})"
    cls = CONTROLLERS.get(values["controller"])
    # what the controller declares is what its run used (explorer_run passes it nothing else)
    declared = setting_names(cls.Settings) if cls is not None else {"k": "k", "boundary": "boundary"}
    est = f", Taylor order {int(values['taylor_order'])}" if "taylor_order" in declared else ""
    if "estimator_bandwidth" in declared:
        est = f", ω_b = {values.get('estimator_bandwidth') or DEFAULT_BANDWIDTH:.3g} rad/s"
    from .scenarios import get_scenario
    parts = [f"k = {get_scenario('fig5').k:g} N m"] if "k" in declared else []
    parts += [law] if "boundary" in declared else []
    parts.append(f"δ = {values['delta_ms']:.3g} ms")
    return (f"{values['controller']}: {', '.join(parts)}{est}\n"
            f"d = {values['amplitude']:.3g} sin(2π {values['frequency_hz']:.3g} t) N m")


def metrics_html(metrics: dict) -> str:
    """The explorer's metrics panel."""
    def show(value, unit):
        label, scale = readable_unit(np.array([value]), unit)
        return f"{scale * value:.3g} {label}"

    rows = [("vibration RMS", show(metrics["vibration_rms"], "m")),
            ("tip RMS", show(metrics["tip_rms"], "m")),
            ("estimation error RMS (continuous)", show(metrics["est_error_rms"], "N m")),
            ("estimation error RMS (at samples)", show(metrics["est_error_samples_rms"], "N m")),
            ("torque RMS", f"{metrics['u_rms']:.3f} N m"),
            ("chattering", f"{metrics['chattering']:.1f} N m/s")]
    body = "".join(f"<tr><td>{a}</td><td style='text-align:right'><b>{b}</b></td></tr>" for a, b in rows)
    return (f"<table class='flexarm-metrics'><caption>metrics over {EXPLORER_WINDOW[0]:g}-"
            f"{EXPLORER_WINDOW[1]:g} s</caption>{body}</table>")


class DeltaFrequencyExplorer(Explorer):
    """Sliders for delta, the disturbance frequency and amplitude, the Taylor order, the
    boundary width and the controller; four panels (tip, torque, estimate, error) updated in
    place, and a metrics table."""

    def __init__(self, **initial):
        unknown = set(initial) - set(EXPLORER_DEFAULTS) - {"estimator_bandwidth"}
        if unknown:
            raise UnknownSettingError(f"unknown explorer setting(s) {sorted(unknown)}; the settings "
                                      f"are {', '.join(EXPLORER_DEFAULTS)}, estimator_bandwidth")
        super().__init__()
        v = {**EXPLORER_DEFAULTS, **initial}
        # the sliders' own ranges (a widget would clip a value outside them without a word)
        for name in ("delta_ms", "frequency_hz", "amplitude", "boundary"):
            v[name] = slider_value(name, v[name], *EXPLORER_RANGES[name])
        v["taylor_order"] = integer("taylor_order", v["taylor_order"], 0, 3)
        v["controller"] = choice("controller", v["controller"], CONTROLLERS)
        style = {"description_width": "initial"}
        cu = False
        self.controls = {
            "delta_ms": W.FloatLogSlider(value=v["delta_ms"], base=10, min=np.log10(EXPLORER_RANGES["delta_ms"][0]),
                                         max=np.log10(EXPLORER_RANGES["delta_ms"][1]), step=0.02,
                                         description="δ [ms]", readout_format=".3g",
                                         continuous_update=cu, style=style),
            "frequency_hz": W.FloatSlider(value=v["frequency_hz"], min=EXPLORER_RANGES["frequency_hz"][0],
                                          max=EXPLORER_RANGES["frequency_hz"][1], step=0.05,
                                          description="f [Hz]", continuous_update=cu, style=style),
            "amplitude": W.FloatSlider(value=v["amplitude"], min=EXPLORER_RANGES["amplitude"][0],
                                       max=EXPLORER_RANGES["amplitude"][1], step=0.05,
                                       description="A [N m]", continuous_update=cu, style=style),
            "taylor_order": W.IntSlider(value=v["taylor_order"], min=0, max=3, description="Taylor n",
                                        continuous_update=cu, style=style),
            "boundary": W.FloatSlider(value=v["boundary"], min=EXPLORER_RANGES["boundary"][0],
                                      max=EXPLORER_RANGES["boundary"][1], step=0.005,
                                      description="Φ (0 = sgn)", readout_format=".3f",
                                      continuous_update=cu, style=style),
            "controller": W.ToggleButtons(options=list(CONTROLLERS), value=v["controller"],
                                          description="", style={"button_width": "70px"}),
        }
        for name, w in self.controls.items():
            w.add_class(f"flexarm-{name.replace('_', '-')}")
        self.metrics_box = W.HTML()
        self.metrics_box.add_class("flexarm-metrics-box")
        self.presets = {}
        for label, (delta, f_hz) in operating_points().items():
            button = W.Button(description=label, tooltip=f"the paper's {label}: delta = {delta * 1e3:g} ms, "
                              f"{f_hz:g} Hz, A = 0.5 N m, SMCDE order 1, boundary 0.05",
                              layout=W.Layout(width="80px"))
            button.add_class(f"flexarm-preset-{label.lower().replace('. ', '')}")
            button.on_click(lambda _, d=delta, f=f_hz: self.set(**{**EXPLORER_DEFAULTS, "delta_ms": d * 1e3,
                                                                  "frequency_hz": f}))
            self.presets[label] = button
        # fixed margins, no layout engine: a constrained layout recomputed on every redraw
        # would double the time a slider takes to answer
        self.fig, self.axes = plt.subplots(4, 1, figsize=(9.6, 6.4), sharex=True)
        self.fig.subplots_adjust(left=0.10, right=0.985, top=0.92, bottom=0.08, hspace=0.12)
        plt.close(self.fig)
        result, metrics = explorer_run(**v)
        self._make_artists(result)
        self._apply(result, metrics, v)

    def _make_artists(self, result):
        ax = self.axes
        # the paper's panels, drawn by the same function as every static figure
        _, lines = plot_run(result, axes=ax, elastic=False)
        (self.line_tip,), (self.line_u,) = lines["tip"], lines["u"]
        self.line_d, self.line_de = lines["d_est"]
        (self.line_err,) = lines["error"]
        self.title = ax[0].set_title("", fontsize=9, y=1.0, pad=4)   # fixed: blitting draws it alone

    def _apply(self, result, metrics, values):
        stride = max(1, int(np.ceil(len(result.t) / _MAX_POINTS)))
        t = result.t[::stride]
        tip_unit, tip_scale = readable_unit(result.tip, "m")
        err = result.d - result.d_est
        err_unit, err_scale = readable_unit(err, "N m")
        self.line_tip.set_data(t, tip_scale * result.tip[::stride])
        self.line_u.set_data(t, result.u[::stride])
        self.line_d.set_data(t, result.d[::stride])
        self.line_de.set_data(t, result.d_est[::stride])
        self.line_err.set_data(t, err_scale * err[::stride])
        self.axes[0].set_ylabel(f"tip [{tip_unit}]")
        self.axes[3].set_ylabel(rf"$d-d_{{est}}$ [{err_unit}]")
        for a, line in zip(self.axes, (self.line_tip, self.line_u, (self.line_d, self.line_de),
                                       self.line_err)):
            lines = line if isinstance(line, tuple) else (line,)
            lim = nice_limit(max(float(np.max(np.abs(l.get_ydata()))) for l in lines))
            if a.get_ylim() != (-lim, lim):
                a.set_ylim(-lim, lim)
                a.set_yticks([-lim, -lim / 2, 0.0, lim / 2, lim])
        self.axes[-1].set_xlim(0, result.t_final)
        self.title.set_text(explorer_title({**EXPLORER_DEFAULTS, **values}))
        self.metrics = metrics
        self.metrics_box.value = metrics_html(metrics)
        warnings = validity_warnings(metrics)
        self.notice = "".join(f"<div class='flexarm-warning' style='color:#8a5300'>&#9888; {w}.</div>"
                              for w in warnings)

    def stale_parts(self) -> list:
        return [self.image, self.metrics_box]

    def dynamic_artists(self) -> list:
        return [self.line_tip, self.line_u, self.line_d, self.line_de, self.line_err, self.title,
                self.axes[2].get_legend()]


    def draw(self, **values):
        result, metrics = explorer_run(**values)
        self._apply(result, metrics, values)
        return result

    def controls_row(self) -> W.Widget:
        c = self.controls
        left = W.VBox([c["delta_ms"], c["frequency_hz"], c["amplitude"]])
        right = W.VBox([c["taylor_order"], c["boundary"], c["controller"],
                        W.HBox([W.Label("the paper:"), *self.presets.values()])])
        return W.HBox([left, right, self.metrics_box])


class EstimatorExplorer(DeltaFrequencyExplorer):
    """The explorer of notebook 05 with one more slider, the successors' knob (omega_q of DOB,
    omega_o of ESO, omega_f of UDE) [rad/s]; the controller buttons switch between SMCDE and
    its successors on the same runs (notebook 07)."""

    def __init__(self, estimator_bandwidth: float = DEFAULT_BANDWIDTH, **initial):
        initial.setdefault("controller", "ESO")
        super().__init__(estimator_bandwidth=estimator_bandwidth, **initial)   # the first run uses it
        self.controls["estimator_bandwidth"] = W.FloatLogSlider(
            value=estimator_bandwidth, base=10, min=np.log10(EXPLORER_RANGES["estimator_bandwidth"][0]),
            max=np.log10(EXPLORER_RANGES["estimator_bandwidth"][1]), step=0.05,
            description="ω_b [rad/s]", readout_format=".3g", continuous_update=False,
            style={"description_width": "initial"})
        self.controls["estimator_bandwidth"].add_class("flexarm-estimator-bandwidth")

    def controls_row(self) -> W.Widget:
        row = super().controls_row()
        return W.VBox([row, self.controls["estimator_bandwidth"]])


#: the live map's settings and their defaults (Fig. 5's gains and disturbance amplitude)
MAP_DEFAULTS = {"k": defaults.SWITCHING_GAIN, "boundary": defaults.BOUNDARY, "amplitude": 0.5,
                "taylor_order": defaults.TAYLOR_ORDER,
                "controller": "SMCDE"}
#: the live map's grid: delta [s] and frequency [Hz] ranges, as the maps of notebook 05
MAP_DELTA_RANGE = (1e-4, 2e-2)
MAP_FREQUENCY_RANGE = (0.5, 40.0)
MAP_T_FINAL = 2.0
MAP_WINDOW = (1.0, 2.0)
#: colour scales of the two panels (fixed, so that a change of settings reads as a change of colour)
MAP_PANELS = (("est_error_rms", "estimation error RMS(d - d_est) / A", 1e-4, 2.0),
              ("vibration_rms", "vibration RMS, 1-2 s [mm]", 1e-3, 50.0))


def map_grid(n_delta: int = 16, n_frequency: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """The live map's axes: ``n_delta`` periods [s] and ``n_frequency`` frequencies [Hz],
    logarithmically spaced over :data:`MAP_DELTA_RANGE` and :data:`MAP_FREQUENCY_RANGE`.

    Parameters
    ----------
    n_delta, n_frequency : int
        Grid points, 2 .. 64 each.
    """
    n_delta = integer("n_delta", n_delta, 2, 64)
    n_frequency = integer("n_frequency", n_frequency, 2, 64)
    return (np.geomspace(*MAP_DELTA_RANGE, n_delta), np.geomspace(*MAP_FREQUENCY_RANGE, n_frequency))


def map_run(k: float = defaults.SWITCHING_GAIN, boundary: float = defaults.BOUNDARY,
            amplitude: float = 0.5, taylor_order: int = defaults.TAYLOR_ORDER,
            controller: str = "SMCDE", n_delta: int = 16, n_frequency: int = 16, progress=False):
    """The sweep behind :class:`MapExplorer`: Fig. 5's arm at rest on its target under
    ``amplitude sin(2 pi f t)``, 2 s per case, metrics over 1-2 s, on :func:`map_grid`.

    Parameters
    ----------
    k : float
        Switching gain of (6) and (15) [N m], 0.05 .. 2.
    boundary : float
        Boundary-layer width Phi (as s); 0 means the signum, up to 0.5.
    amplitude : float
        Disturbance amplitude A [N m], 0.01 .. 1.
    taylor_order : int
        Order of the extrapolation (14), 0 .. 3 (SMCDE only).
    controller : str
        A name of :data:`~flexarm_lib.controllers.CONTROLLERS`.
    n_delta, n_frequency : int
        Grid points, 2 .. 64 each.

    Returns
    -------
    BatchResult
        Axes ``delta`` [s] and ``frequency_hz``; metrics as :func:`~flexarm_lib.batch.run_batch`.
    """
    from .batch import sweep

    k = slider_value("k", k, 0.05, 2.0)
    boundary = slider_value("boundary", boundary, 0.0, 0.5)
    amplitude = slider_value("amplitude", amplitude, 0.01, 1.0)
    taylor_order = integer("taylor_order", taylor_order, 0, 3)
    controller = choice("controller", controller, CONTROLLERS)
    deltas, freqs = map_grid(n_delta, n_frequency)
    # the sliders the controller declares a setting for (the others do not apply to it)
    offered = {"k": k, "boundary": None if boundary == 0 else boundary,
               "taylor_order": int(taylor_order)}
    declared = setting_names(CONTROLLERS[controller].Settings)
    settings = {"controller": controller, **{n: v for n, v in offered.items() if n in declared}}
    return sweep("fig5", deltas, freqs, amplitude=amplitude, x0_q0=0.0, t_final=MAP_T_FINAL,
                 window=MAP_WINDOW, progress=progress, **settings)


def map_layer_limit(k: float, boundary: float) -> float | None:
    """delta = 2 Phi / (g k) [s], where the sampled boundary-layer loop stops converging
    (notebook 05, Exercise 5.3); None for the signum (Phi = 0)."""
    if boundary == 0:
        return None
    from .scenarios import get_scenario
    sc = get_scenario("fig5")
    _, ctl, _, _ = sc.build()
    return 2.0 * boundary / (ctl.g * k)


class MapExplorer(Explorer):
    """The whole (delta, f) map live: the estimation error and the residual vibration of Fig. 5's
    experiment over a grid of sampling periods and disturbance frequencies, recomputed when the
    switching gain k, the boundary width Phi, the amplitude A, the Taylor order or the controller
    change. The paper's operating points are starred; the Nyquist line f = 1/(2 delta) is dashed
    white; the dotted line is the sampled layer's limit 2 Phi/(g k); diverged cases are grey.

    Parameters
    ----------
    n_delta, n_frequency : int
        Grid points, 2 .. 64 each (default 16 x 16: one update is a few hundred thousand
        case-steps).
    **initial
        Starting values of :data:`MAP_DEFAULTS`.

    Examples
    --------
    >>> from flexarm_lib.widgets import MapExplorer
    >>> m = MapExplorer(n_delta=4, n_frequency=3)
    >>> res = m.update(k=0.9)
    >>> res["vibration_rms"].shape
    (4, 3)
    """

    def __init__(self, n_delta: int = 16, n_frequency: int = 16, **initial):
        unknown = set(initial) - set(MAP_DEFAULTS)
        if unknown:
            raise UnknownSettingError(f"unknown map setting(s) {sorted(unknown)}; the settings "
                                      f"are {', '.join(MAP_DEFAULTS)}")
        super().__init__()
        self.n_delta, self.n_frequency = (integer("n_delta", n_delta, 2, 64),
                                          integer("n_frequency", n_frequency, 2, 64))
        v = {**MAP_DEFAULTS, **initial}
        v["k"] = slider_value("k", v["k"], 0.05, 2.0)
        v["boundary"] = slider_value("boundary", v["boundary"], 0.0, 0.5)
        v["amplitude"] = slider_value("amplitude", v["amplitude"], 0.01, 1.0)
        v["taylor_order"] = integer("taylor_order", v["taylor_order"], 0, 3)
        v["controller"] = choice("controller", v["controller"], CONTROLLERS)
        st = {"description_width": "initial"}
        cu = False
        self.controls = {
            "k": W.FloatSlider(value=v["k"], min=0.05, max=2.0, step=0.05, description="k [N m]",
                               continuous_update=cu, style=st),
            "boundary": W.FloatSlider(value=v["boundary"], min=0, max=0.5, step=0.005,
                                      description="Φ (0 = sgn)", readout_format=".3f",
                                      continuous_update=cu, style=st),
            "amplitude": W.FloatSlider(value=v["amplitude"], min=0.01, max=1.0, step=0.01,
                                       description="A [N m]", continuous_update=cu, style=st),
            "taylor_order": W.IntSlider(value=v["taylor_order"], min=0, max=3, description="Taylor n",
                                        continuous_update=cu, style=st),
            "controller": W.ToggleButtons(options=list(CONTROLLERS), value=v["controller"],
                                          description="", style={"button_width": "70px"}),
        }
        for name, w in self.controls.items():
            w.add_class(f"flexarm-map-{name.replace('_', '-')}")
        self.values = v
        # the map's settings and outcome in words: what a screen reader reads, what a test waits on
        self.summary = W.HTML()
        self.summary.add_class("flexarm-map-summary")
        self.image.add_class("flexarm-map-figure")
        self._build_figure()
        self.draw(**v)

    def _build_figure(self):
        from matplotlib.colors import LogNorm
        deltas, freqs = map_grid(self.n_delta, self.n_frequency)
        self.deltas, self.freqs = deltas, freqs
        self.fig, self.axes = plt.subplots(1, 2, figsize=(10.0, 3.9), sharey=True)
        self.fig.subplots_adjust(left=0.07, right=0.96, top=0.86, bottom=0.14, wspace=0.28)
        plt.close(self.fig)
        d_ms = deltas * 1e3
        self.meshes, self.grey = [], []
        blank = np.full((len(freqs), len(deltas)), np.nan)
        for ax, (_, label, lo, hi) in zip(self.axes, MAP_PANELS):
            mesh = ax.pcolormesh(d_ms, freqs, np.ma.masked_invalid(blank), shading="nearest",
                                 norm=LogNorm(vmin=lo, vmax=hi), cmap="viridis")
            grey = ax.pcolormesh(d_ms, freqs, np.ma.masked_invalid(blank), shading="nearest",
                                 cmap="Greys", vmin=0, vmax=2)
            self.meshes.append(mesh)
            self.grey.append(grey)
            self.fig.colorbar(mesh, ax=ax, label=label, pad=0.02)
            map_axes(ax, d_ms, freqs, operating_points())
        self.axes[0].set_ylabel("f [Hz]")
        self.limit_lines = [ax.axvline(1.0, color=PALETTE[1], lw=2.0, ls=":") for ax in self.axes]
        self.title = self.fig.suptitle("", fontsize=10)

    def render(self) -> bytes:
        """The figure as PNG bytes (a full draw: the meshes cover the panels)."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from PIL import Image
        canvas = FigureCanvasAgg(self.fig)
        canvas.draw()
        buf = io.BytesIO()
        Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).save(buf, format="png",
                                                                        compress_level=1)
        return buf.getvalue()

    def draw(self, **values):
        v = {**self.values, **values}
        result = map_run(n_delta=self.n_delta, n_frequency=self.n_frequency, **v)
        for mesh, grey, (metric, _, _, _) in zip(self.meshes, self.grey, MAP_PANELS):
            z = np.asarray(result[metric], dtype=float) * (1 / v["amplitude"] if metric == "est_error_rms"
                                                           else 1e3)
            z = np.where(result.diverged | ~np.isfinite(z) | (z <= 0), np.nan, z)
            mesh.set_array(np.ma.masked_invalid(z.T).ravel())
            grey.set_array(np.ma.masked_invalid(np.where(result.diverged, 1.0, np.nan).T).ravel())
        limit = map_layer_limit(v["k"], v["boundary"])
        for line in self.limit_lines:
            line.set_visible(limit is not None)
            if limit is not None:
                line.set_xdata([limit * 1e3, limit * 1e3])
        law = "sgn" if v["boundary"] == 0 else f"Φ = {v['boundary']:.3g}"
        order = (f", Taylor order {int(v['taylor_order'])}"
                 if "taylor_order" in setting_names(CONTROLLERS[v["controller"]].Settings) else "")
        text = (f"{v['controller']}: k = {v['k']:.3g} N m, {law}{order}, "
                f"d = {v['amplitude']:.3g} sin(2π f t) N m; {int(result.diverged.sum())} of "
                f"{result.diverged.size} cases diverged (grey)")
        if v["controller"] == "SMC":
            text += "; SMC estimates nothing: its error is d itself"
        self.title.set_text(text)
        self.summary.value = f"<p>{text}</p>"
        self.values = v
        self.result = result
        self.notice = ""
        return result

    def update(self, **settings):
        """Recompute the map for new settings (any of :data:`MAP_DEFAULTS`) and redraw it, as a
        slider move does; returns the new :class:`~flexarm_lib.batch.BatchResult`. A bad value is
        refused (FlexarmError naming it and its range) before anything is computed."""
        unknown = set(settings) - set(MAP_DEFAULTS)
        if unknown:
            raise UnknownSettingError(f"unknown map setting(s) {sorted(unknown)}; the settings "
                                      f"are {', '.join(MAP_DEFAULTS)}")
        result = self.draw(**settings)
        self.n_updates += 1
        self.image.value = self.render()
        return result

    def _safe_update(self, **values):
        if getattr(self, "_holding", False):
            return
        try:
            self.update(**values)
            self.error = None
            self.message.value = ""
        except Exception as exc:  # shown to the student, never raised into the widget loop
            self.error = f"{type(exc).__name__}: {exc}"
            self.message.value = f"<pre style='color:#b00020'>Could not update: {self.error}</pre>"
            self.mark_stale(True)
            return
        self.mark_stale(False)

    def controls_row(self) -> W.Widget:
        c = self.controls
        return W.VBox([W.HBox([W.VBox([c["k"], c["boundary"], c["amplitude"]]),
                               W.VBox([c["taylor_order"], c["controller"]])]), self.summary])

    def stale_parts(self) -> list:
        return [self.image, self.summary]


def explorer_page(n_delta: int = 16, n_frequency: int = 16) -> W.Tab:
    """The explorer page (``make app``): two views in tabs, one run
    (:class:`DeltaFrequencyExplorer`) and the whole map (:class:`MapExplorer`). The map is
    computed the first time its tab is opened, so that the page shows its first view at once.

    Parameters
    ----------
    n_delta, n_frequency : int
        The map's grid, 2 .. 64 each.
    """
    n_delta = integer("n_delta", n_delta, 2, 64)
    n_frequency = integer("n_frequency", n_frequency, 2, 64)
    one = DeltaFrequencyExplorer().widget()
    holder = W.VBox([W.HTML("<p class='flexarm-map-waiting'>Computing the map of "
                            f"{n_delta} x {n_frequency} runs…</p>")])
    tabs = W.Tab(children=[one, holder])
    tabs.titles = ("One run", "The whole (δ, f) map")
    tabs.map_explorer = None

    def open_map(change):
        if change["new"] == 1 and tabs.map_explorer is None:
            tabs.map_explorer = MapExplorer(n_delta=n_delta, n_frequency=n_frequency)
            holder.children = [tabs.map_explorer.widget()]
    tabs.observe(open_map, names="selected_index")
    return tabs
