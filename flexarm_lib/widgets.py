"""Interactive explorers for the notebooks.

Each explorer is three layers: explicit ipywidgets (``continuous_update=False``), a plain
function that turns slider values into the data to draw (tested without a browser), and an
``update`` that moves the existing matplotlib artists to that data and shows the figure again.
A callback that fails prints its error in the explorer's output area and the explorer keeps
working.
"""
from __future__ import annotations

import traceback

import ipywidgets as W
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from .modes import hub_beam_modes
from .parameters import ArmParameters
import dataclasses


class Explorer:
    """Base: a figure drawn once, widgets, and an error-safe update wired with
    ``interactive_output``. Subclasses define ``controls`` (dict name -> widget),
    ``draw(**values)`` and may override ``layout``."""

    def __init__(self):
        self.figure_out = W.Output()
        self.message = W.HTML()
        self.error: str | None = None
        self.n_updates = 0

    def _safe_update(self, **values):
        try:
            self.draw(**values)
            self.error = None
            self.message.value = ""
        except Exception as exc:  # shown to the student, never raised into the widget loop
            self.error = f"{type(exc).__name__}: {exc}"
            self.message.value = (f"<pre style='color:#b00020'>Could not update: "
                                  f"{self.error}</pre>")
            traceback.print_exc(limit=0)
            return
        self.n_updates += 1
        with self.figure_out:
            self.figure_out.clear_output(wait=True)
            display(self.fig)

    def widget(self) -> W.Widget:
        """The assembled explorer (controls, message area, figure) wired to ``draw``."""
        out = W.interactive_output(self._safe_update, self.controls)
        return W.VBox([W.HBox(list(self.controls.values())), self.message, self.figure_out, out])

    def set(self, **values):
        """Set slider values programmatically (as a student would) and redraw."""
        for name, value in values.items():
            self.controls[name].value = value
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
