"""Speed of the toolbox, as ratios against baselines run in the same process.

    make bench                      # or: .venv/bin/python benchmarks/bench.py [--full]

1. One SMCDE run of the Fig. 5 experiment (5 s at delta = 1 ms, three-mode plant) against
   (a) scipy's solve_ivp integrating each held period, what a student writes first, and
   (b) a plain per-step numpy loop (matrix exponential of plant + exosystem, numpy controller).
   All three see the same controller law and the same exact plant; accuracy is the largest
   state difference at the sample instants, relative to the largest state.
2. A 32 x 32 sweep of (delta, frequency) against 1024 single runs (``run_scenario`` +
   ``metrics``). Single-run cost depends on delta, not on the frequency, so by default the
   single runs cover every delta at 4 of the 32 frequencies and the total is scaled by 8;
   ``--full`` runs all 1024.
3. A slider change of each explorer to a redrawn PNG figure (what its Image widget shows), over
   twelve slider positions: the blitted render (background cached, only the changing artists
   drawn) against a full redraw of the same figure, at the default delta and the smallest one.

Times are the best of a few repeats (this machine is shared, so the spread is large).
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import scipy.linalg
from scipy.integrate import solve_ivp

import flexarm_lib as fl
from flexarm_lib.widgets import DeltaFrequencyExplorer


def best(fn, repeat=3):
    times = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def fig5_setup():
    sc = fl.get_scenario("fig5")
    plant, ctl, x0, dist = sc.build()
    return sc, plant, ctl, x0, dist


def run_library(plant, ctl, x0, dist, t_final):
    return fl.simulate(plant, ctl, t_final, x0, dist, substeps=1).x_k


def run_solve_ivp(plant, ctl, x0, dist, t_final):
    ctl.reset()
    N = int(round(t_final / ctl.delta))
    x = x0.copy()
    X = [x]
    A, b = plant.A, plant.B[:, 0]
    for k in range(N):
        u = ctl.step(x[:4])
        T = k * ctl.delta
        sol = solve_ivp(lambda t, y, u=u: A @ y + b * (u + dist(t)), (T, T + ctl.delta), x,
                        method="RK45", rtol=1e-10, atol=1e-13)
        x = sol.y[:, -1]
        X.append(x)
    return np.array(X)


def run_numpy_loop(plant, ctl, x0, dist, t_final):
    """A plain loop: plant and exosystem in one matrix exponential, numpy controller."""
    (a, w, ph), = dist.sines
    n = plant.n_states
    M = np.zeros((n + 3, n + 3))
    M[:n, :n] = plant.A
    M[:n, n] = plant.B[:, 0] * a
    M[:n, n + 2] = plant.B[:, 0]                   # the held torque as a constant state
    M[n, n + 1], M[n + 1, n] = w, -w
    E = scipy.linalg.expm(M * ctl.delta)
    Phi, Gam = E[: n + 2, : n + 2], E[: n + 2, n + 2]
    c = np.array(ctl.surface.c)
    K = np.array(ctl._K)
    wts = [fl.extrapolation_weights(m) for m in range(ctl.taylor_order + 1)]
    z = np.concatenate([x0, [np.sin(ph), np.cos(ph)]])
    N = int(round(t_final / ctl.delta))
    X = [z[:n].copy()]
    s_prev = ueq_prev = u_prev = 0.0
    hist = []
    for k in range(N):
        xc = z[:4]
        s = c @ xc
        ueq = K @ xc
        d_est = 0.0
        if k > 0:
            d_avg = (s - s_prev) / (ctl.g * ctl.delta) - u_prev + 0.5 * (ueq + ueq_prev)
            hist = ([d_avg] + hist)[: ctl.taylor_order + 1]
            d_est = np.dot(wts[len(hist) - 1], hist)
        sw = ctl.k * np.clip(s / ctl.boundary, -1, 1)
        u = ueq - sw - d_est
        z = Phi @ z + Gam * u
        s_prev, ueq_prev, u_prev = s, ueq, u
        X.append(z[:n].copy())
    return np.array(X)


def bench_single():
    sc, plant, ctl, x0, dist = fig5_setup()
    T = sc.t_final
    t_lib, X_lib = best(lambda: run_library(plant, ctl, x0, dist, T), repeat=7)
    t_np, X_np = best(lambda: run_numpy_loop(plant, ctl, x0, dist, T), repeat=3)
    t_ivp, X_ivp = best(lambda: run_solve_ivp(plant, ctl, x0, dist, T), repeat=1)
    t_fine, _ = best(lambda: fl.simulate(plant, ctl, T, x0, dist), repeat=7)
    scale = np.abs(X_lib).max()
    print("1. one SMCDE run, Fig. 5 (5 s, delta = 1 ms, 5000 samples, 3-mode plant)")
    print(f"   library simulate (sample instants)   {1e3 * t_lib:8.1f} ms")
    print(f"   library simulate (10 points/period)  {1e3 * t_fine:8.1f} ms")
    print(f"   plain numpy per-step loop            {1e3 * t_np:8.1f} ms   ratio {t_np / t_lib:6.1f}x"
          f"   max state difference {np.abs(X_np - X_lib).max() / scale:.1e} (relative)")
    print(f"   solve_ivp per held period (RK45)     {1e3 * t_ivp:8.1f} ms   ratio {t_ivp / t_lib:6.1f}x"
          f"   max state difference {np.abs(X_ivp - X_lib).max() / scale:.1e} (relative)")
    return {"vs_solve_ivp": t_ivp / t_lib, "vs_numpy_loop": t_np / t_lib,
            "numpy_per_step": t_np / round(T / ctl.delta)}


def bench_sweep(full: bool):
    deltas = np.logspace(-4, np.log10(2e-2), 32)
    freqs = np.linspace(0.5, 40.0, 32)
    t_sweep, _ = best(lambda: fl.sweep("fig5", delta=deltas, frequency_hz=freqs), repeat=1)
    sub = freqs if full else freqs[::8]
    t0 = time.perf_counter()
    for d in deltas:
        for f in sub:
            r = fl.run_scenario("fig5", delta=float(d),
                                disturbance={"kind": "sine", "amplitude": 0.5, "frequency_hz": float(f)})
            r.metrics(window=(3.0, 5.0))
    t_single = (time.perf_counter() - t0) * (len(freqs) / len(sub))
    label = "1024 single runs" if full else \
        f"1024 single runs (measured {32 * len(sub)}, scaled x{len(freqs) // len(sub)})"
    print("2. a 32 x 32 sweep of (delta 0.1-20 ms, frequency 0.5-40 Hz), Fig. 5 settings")
    print(f"   batch sweep                          {t_sweep:8.2f} s")
    print(f"   {label:37s}{t_single:8.2f} s   ratio {t_single / t_sweep:6.1f}x")
    return {"sweep_vs_single": t_single / t_sweep}


def _slider_changes(ex, changes, full_redraw: bool):
    """Callback times [s] of a sequence of slider changes; ``full_redraw`` drops the cached
    background before each (the baseline: every artist drawn again, as savefig would)."""
    times = []
    for values in changes:
        if full_redraw:
            ex._background = None
        t = time.perf_counter()
        ex._safe_update(**values)
        times.append(time.perf_counter() - t)
        assert ex.error is None, ex.error
    return times


def bench_slider():
    """What a slider change costs in the widget: the callback runs the simulation, moves the
    artists and renders the PNG that the Image widget shows (browser and comm latency aside).
    Twelve different positions of one slider in a row, median and slowest, for the blitted
    render against a full redraw of the same figure in the same process."""
    out = {}
    print("3. explorers: slider change -> simulation -> artists updated -> PNG rendered "
          "(12 positions; median / slowest)")
    from flexarm_lib.widgets import HubInertiaExplorer
    cases = []
    for delta_ms in (1.0, 0.1):
        ex = DeltaFrequencyExplorer(delta_ms=delta_ms)
        ex.widget()
        changes = [dict(EX, delta_ms=delta_ms, frequency_hz=f) for f in np.linspace(2.0, 13.0, 12)]
        cases.append((f"delta/frequency explorer, delta = {delta_ms:g} ms", ex, changes))
    hub = HubInertiaExplorer(fl.load_parameters("table1"))
    hub.widget()
    cases.append(("hub-inertia explorer (notebook 01)", hub,
                  [dict(hub_inertia=v) for v in np.logspace(-5, 0, 12)]))
    for label, ex, changes in cases:
        base = _slider_changes(ex, changes, full_redraw=True)
        blit = _slider_changes(ex, changes, full_redraw=False)
        med, worst, med0 = np.median(blit), max(blit), np.median(base)
        print(f"   {label:48s} {1e3 * med:6.1f} / {1e3 * worst:6.1f} ms   "
              f"(full redraw {1e3 * med0:6.1f} ms: {med0 / med:.1f}x)")
        out[label] = med
    return out


EX = dict(fl.widgets.EXPLORER_DEFAULTS)


def bench_map(per_step_numpy: float):
    """The live map (notebook 05, the explorer's second tab): ``MapExplorer.update`` on its
    16 x 16 grid, six changes of setting, median; its cost per case-step against the plain
    numpy loop's cost per step measured in this process (issue 23's target: 0.5 s per update)."""
    from flexarm_lib.widgets import MAP_T_FINAL, MapExplorer, map_grid
    ex = MapExplorer()
    changes = [dict(k=0.9), dict(k=0.45), dict(boundary=0.0), dict(boundary=0.05),
               dict(taylor_order=2), dict(taylor_order=1)]
    times = []
    for values in changes:
        t = time.perf_counter()
        ex.update(**values)
        times.append(time.perf_counter() - t)
    deltas, freqs = map_grid()
    case_steps = sum(round(MAP_T_FINAL / d) for d in deltas) * len(freqs)
    med = float(np.median(times))
    print(f"4. live map: MapExplorer.update, 16 x 16 grid ({case_steps / 1e6:.2f} million case-steps)")
    print(f"   median / slowest                     {med:8.2f} / {max(times):.2f} s   "
          f"{1e9 * med / case_steps:.0f} ns per case-step, "
          f"{per_step_numpy / (med / case_steps):.0f}x cheaper than a step of the numpy loop")
    return {"map_update": med}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--full", action="store_true", help="run all 1024 single runs")
    args = parser.parse_args(argv)
    r1 = bench_single()
    r2 = bench_sweep(args.full)
    r3 = bench_slider()
    r4 = bench_map(r1["numpy_per_step"])
    print("\nsummary: single run {:.0f}x faster than solve_ivp, {:.1f}x faster than a numpy loop; "
          "sweep {:.0f}x faster than single runs; slowest median slider update {:.0f} ms; "
          "map update {:.2f} s".format(
              r1["vs_solve_ivp"], r1["vs_numpy_loop"], r2["sweep_vs_single"], 1e3 * max(r3.values()),
              r4["map_update"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
