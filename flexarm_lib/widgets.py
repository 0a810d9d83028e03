"""Interactive explorers for the notebooks.

Each explorer is three layers: explicit ipywidgets (``continuous_update=False``), a plain
function that turns slider values into the data to draw (tested without a browser), and an
``update`` that moves the existing matplotlib artists to that data and shows the figure again.
A callback that fails prints its error in the explorer's output area and the explorer keeps
working.
"""
from __future__ import annotations

import dataclasses
import io

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np

from .modes import hub_beam_modes
from .parameters import ArmParameters


class Explorer:
    """Base: a figure drawn once, widgets, and an error-safe update wired with
    ``interactive_output``. Subclasses define ``controls`` (dict name -> widget),
    ``draw(**values)`` and may override ``layout``."""

    def __init__(self):
        # the figure is shown as a PNG in an Image widget that each update overwrites: one
        # render per change (the inline backend's display() would render twice, for its tight
        # bounding box) and no flicker of a cleared output
        self.image = W.Image(format="png")
        self.image.add_class("flexarm-figure")
        self.message = W.HTML()
        self.error: str | None = None
        self.n_updates = 0
        self._wired = False

    def _safe_update(self, **values):
        try:
            self.draw(**values)
            self.error = None
            self.message.value = ""
        except Exception as exc:  # shown to the student, never raised into the widget loop
            self.error = f"{type(exc).__name__}: {exc}"
            self.message.value = (f"<pre style='color:#b00020'>Could not update: "
                                  f"{self.error}</pre>")
            return
        self.n_updates += 1
        self.image.value = self.render()
        self.image.layout.width = f"{int(self.fig.get_figwidth() * self.fig.dpi)}px"

    def render(self) -> bytes:
        """The figure as PNG bytes, as the Image widget shows it."""
        buf = io.BytesIO()
        self.fig.savefig(buf, format="png")
        return buf.getvalue()

    def widget(self) -> W.Widget:
        """The assembled explorer (controls, message area, figure) wired to ``draw``."""
        out = W.interactive_output(self._safe_update, self.controls)
        self._wired = True
        return W.VBox([W.HBox(list(self.controls.values())), self.message, self.image, out])

    def set(self, **values):
        """Set slider values programmatically (as a student would) and redraw."""
        changed = False
        for name, value in values.items():
            changed |= self.controls[name].value != value
            self.controls[name].value = value
        if not (self._wired and changed):      # a wired widget redraws through its observer
            self._safe_update(**{n: w.value for n, w in self.controls.items()})


def hub_inertia_view(params: ArmParameters, hub_inertia: float, n_modes: int = 3,
                     n_points: int = 200) -> dict:
    """Data of the hub-inertia explorer: mode shapes and frequencies for one hub inertia.

    Returns
    -------
    dict with ``x`` [m], ``shapes`` (n_modes, n_points), ``omega`` [rad/s], ``beta_l``.
    """
    p = dataclasses.replace(params, hub_inertia=float(hub_inertia))
    modes = hub_beam_modes(p, n_modes)
    x = np.linspace(0, p.length, n_points)
    shapes = modes.shape(x) / np.sqrt(p.total_inertia / (p.mass_per_length * p.length))
    return {"x": x, "shapes": shapes, "omega": modes.omega, "beta_l": modes.beta_l}


class HubInertiaExplorer(Explorer):
    """Slide the hub inertia and watch the mode shapes and frequencies move between the
    pinned-free (I_h = 0) and clamped-free (I_h -> infinity) limits."""

    def __init__(self, params: ArmParameters, n_modes: int = 3):
        super().__init__()
        self.params, self.n_modes = params, n_modes
        self.controls = {"hub_inertia": W.FloatLogSlider(
            value=max(params.hub_inertia, 1e-6), base=10, min=-6, max=1, step=0.05,
            description="I_h [kg m²]", readout_format=".2e", continuous_update=False,
            style={"description_width": "initial"}, layout=W.Layout(width="480px"))}
        self.fig, self.ax = plt.subplots(figsize=(6.5, 3.4), layout="constrained")
        plt.close(self.fig)
        data = hub_inertia_view(params, self.controls["hub_inertia"].value, n_modes)
        self.lines = [self.ax.plot(data["x"], s, lw=1.8)[0] for s in data["shapes"]]
        self.ax.axhline(0, color="k", lw=0.6)
        self.ax.set_xlabel("x [m]")
        self.ax.set_ylabel(r"$\phi_i(x)\,/\,\sqrt{I_t/(\rho A l)}$")
        self.ax.set_ylim(-2.5, 2.5)
        self.title = self.ax.set_title("")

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
EXPLORER_T_FINAL = 2.0          # s: long enough for the estimator and a metric window
EXPLORER_WINDOW = (1.0, 2.0)    # s
_MAX_POINTS = 3000              # points per drawn line


def explorer_run(delta_ms: float = 1.0, frequency_hz: float = 4.15, amplitude: float = 0.5,
                 taylor_order: int = 1, boundary: float = 0.05, controller: str = "SMCDE"):
    """The simulation behind the explorer: Fig. 5's arm and gains, the arm at rest on its
    target (so that everything it shows is the disturbance's doing), 2 s.

    Parameters
    ----------
    delta_ms : float
        Estimation and control period [ms], 0.1 .. 20.
    frequency_hz : float
        Disturbance frequency [Hz], 0.5 .. 40.
    amplitude : float
        Disturbance amplitude [N m], 0 .. 2.
    taylor_order : int
        0 .. 3 (SMCDE only).
    boundary : float
        Boundary-layer width; 0 means the signum.
    controller : {"SMC", "SMCDE"}

    Returns
    -------
    (SimulationResult, dict of metrics over the window)
    """
    from .scenarios import run_scenario

    checks = [("delta_ms", delta_ms, 0.1, 20.0), ("frequency_hz", frequency_hz, 0.5, 40.0),
              ("amplitude", amplitude, 0.0, 2.0), ("boundary", boundary, 0.0, 5.0)]
    for name, value, lo, hi in checks:
        if not (isinstance(value, (int, float)) and lo <= value <= hi):
            raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    if controller not in ("SMC", "SMCDE"):
        raise ValueError(f"controller must be 'SMC' or 'SMCDE', got {controller!r}")
    delta = delta_ms * 1e-3
    n = int(EXPLORER_T_FINAL / delta)
    substeps = int(max(1, min(10, 8000 // n)))
    result = run_scenario(
        "fig5", substeps=substeps, controller=controller, delta=delta,
        taylor_order=int(taylor_order), boundary=None if boundary == 0 else float(boundary),
        x0_q0=0.0, t_final=EXPLORER_T_FINAL, window=EXPLORER_WINDOW,
        disturbance={"kind": "sine", "amplitude": float(amplitude), "frequency_hz": float(frequency_hz)})
    return result, result.metrics(window=EXPLORER_WINDOW)


def metrics_html(metrics: dict) -> str:
    """The explorer's metrics panel."""
    rows = [("vibration RMS", f"{1e3 * metrics['vibration_rms']:.3f} mm"),
            ("tip RMS", f"{1e3 * metrics['tip_rms']:.3f} mm"),
            ("estimation error RMS (continuous)", f"{metrics['est_error_rms']:.4f} N m"),
            ("estimation error RMS (at samples)", f"{metrics['est_error_samples_rms']:.4f} N m"),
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
        super().__init__()
        v = {**EXPLORER_DEFAULTS, **initial}
        style = {"description_width": "initial"}
        cu = False
        self.controls = {
            "delta_ms": W.FloatLogSlider(value=v["delta_ms"], base=10, min=-1, max=np.log10(20), step=0.02,
                                         description="δ [ms]", readout_format=".3g",
                                         continuous_update=cu, style=style),
            "frequency_hz": W.FloatSlider(value=v["frequency_hz"], min=0.5, max=40, step=0.05,
                                          description="f [Hz]", continuous_update=cu, style=style),
            "amplitude": W.FloatSlider(value=v["amplitude"], min=0, max=1.0, step=0.05,
                                       description="A [N m]", continuous_update=cu, style=style),
            "taylor_order": W.IntSlider(value=v["taylor_order"], min=0, max=3, description="Taylor n",
                                        continuous_update=cu, style=style),
            "boundary": W.FloatSlider(value=v["boundary"], min=0, max=0.5, step=0.005,
                                      description="Φ (0 = sgn)", readout_format=".3f",
                                      continuous_update=cu, style=style),
            "controller": W.ToggleButtons(options=["SMC", "SMCDE"], value=v["controller"],
                                          description="", style={"button_width": "70px"}),
        }
        for name, w in self.controls.items():
            w.add_class(f"flexarm-{name.replace('_', '-')}")
        self.metrics_box = W.HTML()
        self.metrics_box.add_class("flexarm-metrics-box")
        # fixed margins, no layout engine: a constrained layout recomputed on every redraw
        # would double the time a slider takes to answer
        self.fig, self.axes = plt.subplots(4, 1, figsize=(7.5, 6.4), sharex=True)
        self.fig.subplots_adjust(left=0.12, right=0.98, top=0.92, bottom=0.08, hspace=0.12)
        plt.close(self.fig)
        result, metrics = explorer_run(**v)
        self._make_artists(result)
        self._apply(result, metrics, v)

    def _make_artists(self, result):
        ax = self.axes
        self.line_tip, = ax[0].plot([], [], lw=1.0, color="C0")
        self.line_u, = ax[1].plot([], [], lw=0.7, color="C1")
        self.line_d, = ax[2].plot([], [], lw=1.2, color="0.4", label="d")
        self.line_de, = ax[2].plot([], [], lw=0.9, color="C2", ls="--", label=r"$d_{est}$")
        self.line_err, = ax[3].plot([], [], lw=0.7, color="C4")
        ax[0].set_ylabel("tip [mm]"); ax[1].set_ylabel("u [N m]")
        ax[2].set_ylabel("d [N m]"); ax[3].set_ylabel(r"$d-d_{est}$ [N m]")
        ax[3].set_xlabel("t [s]")
        ax[2].legend(loc="upper right", fontsize=7)
        for a in ax:
            a.grid(alpha=0.3)
        self.title = ax[0].set_title("", fontsize=9)

    def _apply(self, result, metrics, values):
        stride = max(1, int(np.ceil(len(result.t) / _MAX_POINTS)))
        t = result.t[::stride]
        self.line_tip.set_data(t, 1e3 * result.tip[::stride])
        self.line_u.set_data(t, result.u[::stride])
        self.line_d.set_data(t, result.d[::stride])
        self.line_de.set_data(t, result.d_est[::stride])
        self.line_err.set_data(t, (result.d - result.d_est)[::stride])
        for a in self.axes:
            a.relim()
            a.autoscale_view()
        self.axes[-1].set_xlim(0, result.t_final)
        self.title.set_text(result.controller + "\n" + result.disturbance)
        self.metrics = metrics
        self.metrics_box.value = metrics_html(metrics)

    def draw(self, **values):
        result, metrics = explorer_run(**values)
        self._apply(result, metrics, values)
        return result

    def widget(self) -> W.Widget:
        out = W.interactive_output(self._safe_update, self.controls)
        self._wired = True
        c = self.controls
        left = W.VBox([c["delta_ms"], c["frequency_hz"], c["amplitude"]])
        right = W.VBox([c["taylor_order"], c["boundary"], c["controller"]])
        return W.VBox([W.HBox([left, right, self.metrics_box]), self.message, self.image, out])
