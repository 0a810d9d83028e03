"""Command line: ``python -m flexarm_lib {calibrate,reproduce,run} ...``."""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from . import parameters
from .exceptions import FlexarmError
from .modes import calibrate_hub_inertia

__all__ = ["main"]


def _calibrate(args) -> int:
    base = parameters.load_parameters(args.source)
    target = base.omega1 if args.omega1 is None else args.omega1
    cal = calibrate_hub_inertia(base, target)
    src = parameters._resolve(args.source)
    raw = json.loads(src.read_text())
    stem = base.name[:-len("_calibrated")] if base.name.endswith("_calibrated") else base.name
    raw["name"] = f"{stem}_calibrated"
    raw["description"] = (f"{base.name} with the hub inertia calibrated so that the hub-beam "
                          f"eigenproblem gives omega_1 = {target} rad/s; every other entry as in "
                          f"{src.name}.")
    raw["source"] = f"{src.name}; hub_inertia from flexarm_lib.calibrate_hub_inertia"
    raw["parameters"]["hub_inertia"] = {
        "value": round(cal.hub_inertia, 12), "unit": "kg m^2",
        "source": (f"calibrated: flexarm_lib.calibrate_hub_inertia(load_parameters('{base.name}')) "
                   f"solves the characteristic equation for I_h at lambda_1 = "
                   f"sqrt(omega_1 / sqrt(EI/(rho A l^4))); the value in {src.name} is "
                   f"{base.hub_inertia} kg m^2. Regenerate with "
                   f"`python -m flexarm_lib calibrate --out data/{stem}_calibrated.json`.")}
    if args.omega1 is not None:
        raw["parameters"]["omega1"]["value"] = target
        raw["parameters"]["omega1"]["source"] = "calibration target (python -m flexarm_lib calibrate --omega1)"
    if args.out is None:
        # never the shipped data by default: a new file under out/ (git ignores it)
        out = Path("out") / f"{stem}_calibrated.json"
        shipped = parameters.DATA_DIR / out.name
        if args.force:
            out = shipped
        out.parent.mkdir(parents=True, exist_ok=True)
    else:
        out = _output_path(args.out, kind="file")
        if not out.parent.is_dir():
            raise CommandError(f"--out {args.out}: the folder {out.parent} does not exist")
        if out.resolve().parent == parameters.DATA_DIR.resolve() and out.exists() and not args.force \
                and out.name != f"{stem}_calibrated.json":
            raise CommandError(f"--out {args.out} would overwrite the shipped parameter set "
                               f"{out.name}; add --force if that is what you want")
    with _writing(out):
        with open(out, "w") as fh:
            json.dump(raw, fh, indent=2)
            fh.write("\n")
    print(f"wrote {out}: hub_inertia = {cal.hub_inertia:.6e} kg m^2")
    if args.out is None and not args.force:
        print(f"(the shipped {parameters.DATA_DIR.name}/{out.name} is unchanged; "
              f"--out {parameters.DATA_DIR.name}/{out.name} or --force replaces it)")
    return 0


class CommandError(FlexarmError):
    """A command-line problem, reported in one line with exit code 2."""


@contextlib.contextmanager
def _writing(path):
    """Turn a failure to write ``path`` (permissions, a full disk) into a one-line CommandError."""
    try:
        yield
    except OSError as exc:
        where = exc.filename or path
        raise CommandError(f"cannot write {where}: {exc.strerror or exc}") from None


def _output_path(text: str, kind: str) -> Path:
    """The --out argument as a path, refusing the empty string and a file where a folder must be."""
    if not text or not text.strip():
        raise CommandError("--out must name a " + ("folder" if kind == "folder" else "file")
                           + ", got an empty string")
    path = Path(text)
    if kind == "folder":
        for parent in [path, *path.parents]:
            if parent.exists() and not parent.is_dir():
                raise CommandError(f"--out {text}: {parent} is a file, not a folder")
    elif path.is_dir():
        raise CommandError(f"--out {text} is a folder; name the file to write")
    return path


def _inside(path: Path, folder: Path) -> bool:
    """True if ``path`` is ``folder`` or lies under it (both resolved)."""
    path, folder = path.resolve(), folder.resolve()
    return path == folder or folder in path.parents


def _reproduce(args) -> int:
    """Figures and metrics of every scenario, written into a hidden sibling folder first and
    moved into ``--out`` only when all are done: an interrupted run (Ctrl-C, an error) leaves
    the previous outputs as they were and no partial set."""
    import csv
    import shutil
    import tempfile

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import plot_run
    from .scenarios import get_scenario, run_scenario, scenario_names

    out = _output_path(args.out, kind="folder")
    if _inside(out, parameters.DATA_DIR) and not args.force:
        raise CommandError(f"--out {args.out} is inside the shipped data folder "
                           f"{parameters.DATA_DIR}; choose another folder, or add --force")
    with _writing(out):
        out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK):
        raise CommandError(f"--out {args.out}: the folder is not writable")
    names = scenario_names()
    with _writing(out):
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out))
    try:
        rows = []
        for name in names:
            sc = get_scenario(name)
            result = run_scenario(name)
            panels = ("tip", "u", "d_est", "error") if result.d_est_k.any() else ("tip", "u")
            fig, _ = plot_run(result, panels=panels, title=f"{sc.title}\n{result.controller}")
            with _writing(tmp / f"{name}.png"):
                fig.savefig(tmp / f"{name}.png", dpi=110)
            plt.close(fig)
            m = result.metrics(window=sc.window)
            rows.append({"scenario": name, "controller": sc.controller,
                         "disturbance": result.disturbance,
                         "window_s": f"{sc.window[0]}-{sc.window[1]}",
                         **{k: f"{v:.6g}" for k, v in m.items()}})
            print(f"{name}: vibration RMS {m['vibration_rms'] * 1e3:.3f} mm, estimation error RMS "
                  f"{m['est_error_rms']:.4f} N m -> {out / (name + '.png')}")
        with _writing(tmp / "metrics.csv"), open(tmp / "metrics.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        # everything is complete: move it into place (each os.replace is atomic)
        with _writing(out):
            for f in [*(f"{n}.png" for n in names), "metrics.csv"]:
                os.replace(tmp / f, out / f)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"metrics table -> {out / 'metrics.csv'}")
    return 0


def _settings(pairs) -> dict:
    """--set key=value pairs as scenario settings (numbers, None, or text)."""
    out = {}
    for pair in pairs or []:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise CommandError(f"--set {pair!r}: write key=value, e.g. --set delta=0.002")
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = None if text == "None" else text
    return out


def _run(args) -> int:
    from .scenarios import get_scenario, run_scenario

    settings = _settings(args.set)
    if args.controller:
        settings["controller"] = args.controller
    if args.disturbance:
        try:
            settings["disturbance"] = json.loads(args.disturbance)
        except json.JSONDecodeError as exc:
            raise CommandError(f"--disturbance is not JSON: {exc}") from None
    sc = get_scenario(args.scenario, **settings)
    result = run_scenario(args.scenario, **settings)
    window = sc.window if sc.window[0] < sc.t_final else (0.0, sc.t_final)
    try:
        m = result.metrics(window=window)
    except FlexarmError as exc:
        raise CommandError(f"{exc}: with delta = {sc.delta:g} s and t_final = {sc.t_final:g} s the "
                           f"run holds {len(result.t_k)} sample(s); use a smaller delta or a "
                           f"longer t_final (--set t_final=...)") from None
    print(f"{args.scenario} | {result.controller} | d = {result.disturbance} | "
          f"metrics over {window[0]:g}-{min(window[1], sc.t_final):g} s")
    for key in ("vibration_rms", "tip_rms", "est_error_rms", "u_rms", "chattering"):
        print(f"  {key:15s} {m[key]:.6g}")
    from .metrics import validity_warnings
    for warning in validity_warnings(m):
        print(f"warning: {warning}", file=sys.stderr)
    return 0


def _import_plugins(argv) -> None:
    """Import the modules named by --import before the parser is built, so that the
    controllers and disturbance kinds they register are choices of the command line."""
    import importlib
    for i, arg in enumerate(argv):
        name = argv[i + 1] if arg == "--import" and i + 1 < len(argv) else \
            (arg.split("=", 1)[1] if arg.startswith("--import=") else None)
        if name:
            try:
                importlib.import_module(name)
            except Exception as exc:  # the plugin is the user's code: it may raise anything
                raise CommandError(f"--import {name}: {type(exc).__name__}: {exc}") from None


def main(argv=None) -> int:
    from .controllers import CONTROLLERS
    from .disturbances import DISTURBANCE_KINDS

    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        _import_plugins(argv)
    except CommandError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog="python -m flexarm_lib")
    sub = parser.add_subparsers(dest="command", required=True)
    cal = sub.add_parser("calibrate", help="write the hub-inertia-calibrated parameter set")
    cal.add_argument("--source", default="table1")
    cal.add_argument("--omega1", type=float, default=None, help="target omega_1 [rad/s]")
    cal.add_argument("--out", default=None,
                     help="file to write (default: out/<set>_calibrated.json; the shipped data/ "
                          "files are never overwritten by default)")
    cal.add_argument("--force", action="store_true",
                     help="write over the shipped data/<set>_calibrated.json")
    cal.set_defaults(func=_calibrate)
    rep = sub.add_parser("reproduce", help="figures (PNG) and a metrics table (CSV) of Figs 3-6")
    rep.add_argument("--out", default="out/reproduce", help="output folder (created)")
    rep.add_argument("--force", action="store_true",
                     help="allow an --out inside the shipped data folder")
    rep.set_defaults(func=_reproduce)
    run = sub.add_parser("run", help="one scenario with any setting changed; prints its metrics")
    run.add_argument("scenario", help="fig3, fig4, fig5 or fig6")
    run.add_argument("--controller", choices=list(CONTROLLERS),
                     help="a registered controller (add yours with --import)")
    run.add_argument("--disturbance", default=None,
                     help="JSON, e.g. '{\"kind\": \"step\", \"amplitude\": 0.3, \"t_start\": 1}'; "
                          f"kinds: {', '.join(DISTURBANCE_KINDS)}")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="any scenario setting, e.g. --set delta=0.002 --set taylor_order=2")
    run.add_argument("--import", dest="plugins", action="append", metavar="MODULE",
                     help="a module to import first, which registers controllers or disturbances")
    run.set_defaults(func=_run)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except FlexarmError as exc:          # every refusal of the library and of the command line
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"error: interrupted; {args.command} left no partial output", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
