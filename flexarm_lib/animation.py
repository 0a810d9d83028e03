"""An animation of the arm that plays without a kernel: a <canvas> and thirty lines of
JavaScript, with the arm's positions embedded as JSON (tens of kilobytes, not a movie).

The drawn arm is the rigid rotation q0 plus the elastic deflection w(x) = sum phi_i(x) q_i,
drawn perpendicular to the rotated line and magnified by ``exaggerate`` so that millimetres
show on a half-metre arm.
"""
from __future__ import annotations

import html
import json
import uuid

import numpy as np

from ._checks import finite_number
from .exceptions import FlexarmError
from .models import ArmModel

__all__ = ["arm_positions", "arm_animation_html", "ARM_COLOURS"]

#: colours of the animated arms: the first four of the course palette (Okabe-Ito,
#: :data:`flexarm_lib.plots.PALETTE`), written out so that this module needs no matplotlib
ARM_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7")


def arm_positions(result, plant: ArmModel, times, n_points: int = 21, exaggerate: float = 1.0):
    """Planar coordinates [m] of points along the arm at the given times.

    Parameters
    ----------
    result : SimulationResult
    plant : ArmModel
        The simulated plant (its mode shapes draw the deflection).
    times : array
        Times [s]; each takes the nearest point of the result's fine grid.
    n_points : int
        Points along the arm, hub to tip.
    exaggerate : float
        Magnification of the elastic deflection (1 = true scale).

    Returns
    -------
    X, Y : ndarrays, shape (len(times), n_points)
    """
    l = plant.params.length
    x = np.linspace(0.0, l, n_points)
    shapes = plant.modes.shape(x)                                   # (n_modes, n_points)
    idx = np.clip(np.searchsorted(result.t, np.asarray(times, float)), 0, len(result.t) - 1)
    state = result.x[idx]
    theta = state[:, 0][:, None]
    w = (state[:, 2::2] @ shapes) * exaggerate
    X = x[None, :] * np.cos(theta) - w * np.sin(theta)
    Y = x[None, :] * np.sin(theta) + w * np.cos(theta)
    return X, Y


def arm_animation_html(results: dict, plant: ArmModel, t_max: float | None = None,
                       fps: float = 25.0, n_points: int = 21, exaggerate: float = 20.0,
                       width: int = 640, height: int = 300) -> str:
    """HTML (canvas + JavaScript) animating several runs side by side.

    Parameters
    ----------
    results : dict
        label -> SimulationResult, all of the same plant.
    plant : ArmModel
    t_max : float, optional
        Duration to animate [s]; default the shortest run.
    fps : float
        Frames per second of the embedded data (and of the playback).
    exaggerate : float
        Magnification of the elastic deflection.
    """
    if not isinstance(results, dict) or not results:
        raise FlexarmError(f"results must be a dict label -> SimulationResult holding at least one "
                           f"run, got {results!r}")
    fps = finite_number("fps", fps, FlexarmError, lo=1.0, hi=100.0, unit="frames/s")
    if t_max is not None:
        t_max = finite_number("t_max", t_max, FlexarmError, positive=True, unit="s")
    t_end = min(r.t_final for r in results.values()) if t_max is None else float(t_max)
    times = np.arange(0.0, t_end + 1e-12, 1.0 / fps)
    data = []
    for label, r in results.items():
        X, Y = arm_positions(r, plant, times, n_points, exaggerate)
        data.append({"label": label, "x": np.round(X, 4).tolist(), "y": np.round(Y, 4).tolist()})
    description = (f"Animation of the arm seen from above, {len(data)} side by side ("
                   + ", ".join(d["label"] for d in data)
                   + f"): the beam swings about the hub over {t_end:g} s, its elastic deflection "
                   f"magnified {exaggerate:g} times; the slider moves through the time.")
    uid = "arm" + uuid.uuid5(uuid.NAMESPACE_URL, json.dumps([d["label"] for d in data])).hex[:8]
    payload = json.dumps({"t": np.round(times, 3).tolist(), "arms": data,
                          "L": plant.params.length, "exaggerate": exaggerate}, separators=(",", ":"))
    return f"""
<div id="{uid}" style="font-family:sans-serif;font-size:12px">
<canvas width="{width}" height="{height}" style="border:1px solid #ccc" role="img"
 aria-label="{html.escape(description, quote=True)}"></canvas><br>
<button>pause</button> <input type="range" min="0" max="{len(times) - 1}" value="0" style="width:300px"
 aria-label="animation time">
<span aria-live="off"></span>
<script>
(function() {{
  const D = {payload};
  const root = document.getElementById("{uid}");
  const cv = root.querySelector("canvas"), ctx = cv.getContext("2d");
  const btn = root.querySelector("button"), sl = root.querySelector("input"), lab = root.querySelector("span");
  const n = D.arms.length, w = cv.width / n, s = 0.8 * Math.min(w, cv.height) / D.L;
  const colors = {json.dumps(list(ARM_COLOURS))};
  let k = 0, playing = true;
  function draw() {{
    ctx.clearRect(0, 0, cv.width, cv.height);
    D.arms.forEach((a, i) => {{
      const ox = i * w + 0.1 * w, oy = cv.height / 2;
      ctx.strokeStyle = "#bbb"; ctx.beginPath(); ctx.moveTo(ox, oy); ctx.lineTo(ox + s * D.L, oy); ctx.stroke();
      ctx.strokeStyle = colors[i % 4]; ctx.lineWidth = 3; ctx.beginPath();
      a.x[k].forEach((x, j) => {{ const X = ox + s * x, Y = oy - s * a.y[k][j];
        if (j === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y); }});
      ctx.stroke(); ctx.lineWidth = 1;
      ctx.fillStyle = "#333"; ctx.beginPath(); ctx.arc(ox, oy, 6, 0, 2 * Math.PI); ctx.fill();
      ctx.fillText(a.label, ox, 16);
    }});
    lab.textContent = "t = " + D.t[k].toFixed(2) + " s   (elastic deflection x" + D.exaggerate + ")";
    sl.value = k;
  }}
  btn.onclick = () => {{ playing = !playing; btn.textContent = playing ? "pause" : "play"; }};
  sl.oninput = () => {{ k = parseInt(sl.value); draw(); }};
  setInterval(() => {{ if (playing) {{ k = (k + 1) % D.t.length; draw(); }} }}, {1000.0 / fps:.1f});
  draw();
}})();
</script>
</div>"""
