"""Every refusal is a FlexarmError (issue 24, item 7; issue 22, item 3).

Two checks: (a) the library's source holds no ``raise`` of a builtin exception (an ast scan,
as python-control's docstring test scans its functions): each refusal is a FlexarmError subclass,
with a builtin mixed in where callers expect one (UnknownNameError is a KeyError); (b) the
public API called with bad inputs of each type (a string, a bool, None, NaN, a negative, a huge
value, a wrong shape) refuses every one of them with a FlexarmError: no traceback from inside
numpy/scipy, no hang, no NaN result, no silently accepted value. The bad values are bad by the
documented ranges of the parameters (docstrings), not by what the code happens to do.
"""

import ast
import builtins
import pathlib
import signal
import warnings

import matplotlib
import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib import widgets

matplotlib.use("Agg")

LIB = pathlib.Path(fl.__file__).parent
BUILTIN_ERRORS = {name for name, obj in vars(builtins).items()
                  if isinstance(obj, type) and issubclass(obj, BaseException)}


def _raised_names(tree):
    """(line, name) of every ``raise X(...)`` / ``raise X`` in a module."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name):
                yield node.lineno, exc.id


def test_scan_finds_a_builtin_raise():
    """The scan itself works: it finds the raise of a builtin in a sample."""
    tree = ast.parse("def f(x):\n    if x:\n        raise ValueError('x')\n    raise Own('y')\n")
    assert [n for _, n in _raised_names(tree) if n in BUILTIN_ERRORS] == ["ValueError"]


def test_library_raises_no_builtin_exception():
    offenders = []
    for path in sorted(LIB.glob("*.py")):
        tree = ast.parse(path.read_text())
        for line, name in _raised_names(tree):
            if name in BUILTIN_ERRORS:
                offenders.append(f"{path.name}:{line} raise {name}")
    assert not offenders, "raise a FlexarmError subclass instead:\n" + "\n".join(offenders)


def test_every_library_error_class_is_a_flexarm_error():
    """Every exception class the library defines (and so raises) derives from FlexarmError."""
    import importlib

    bad = []
    for path in sorted(LIB.glob("*.py")):
        if path.name == "exercises.py":  # the checkers report, they do not refuse input
            continue
        mod = importlib.import_module(f"flexarm_lib.{path.stem}")
        for name, obj in vars(mod).items():
            if (
                isinstance(obj, type)
                and issubclass(obj, BaseException)
                and obj.__module__ == mod.__name__
                and not issubclass(obj, fl.FlexarmError)
            ):
                bad.append(f"{path.name}: {name}")
    assert not bad


def test_mixed_in_builtins_are_kept():
    with pytest.raises(KeyError, match="fig9"):
        fl.get_scenario("fig9")
    with pytest.raises(TypeError, match="foo"):
        fl.get_scenario("fig5", foo=1)
    try:
        fl.get_scenario("fig9")
    except fl.FlexarmError as exc:
        assert str(exc).startswith("unknown scenario 'fig9'")  # not quoted like a key


P = fl.load_parameters("table1_calibrated")
plant = fl.arm_model(P, 3)
cm = fl.control_model(P)
STR, NAN, INF = "a", float("nan"), float("inf")
BAD_NUM = [STR, True, None, NAN, INF, -1.0, 1e300, [1.0, 2.0], {}]
cases = []


def add(label, fn):
    cases.append((label, fn))


def each(label, make, values):
    for v in values:
        add(f"{label}={v!r}", (lambda v=v: make(v)))


# scenarios
each("get_scenario(name)", lambda v: fl.get_scenario(v), ["fig9", None, 3, True])
add("get_scenario(unknown setting)", lambda: fl.get_scenario("fig5", foo=1))
for f in ("k", "delta", "t_final"):
    each(
        f"get_scenario({f})",
        lambda v, f=f: fl.get_scenario("fig5", **{f: v}),
        [x for x in BAD_NUM if x != 1e300 or f == "delta"],
    )
each(
    "get_scenario(x0_q0)",
    lambda v: fl.get_scenario("fig5", x0_q0=v),
    [STR, True, None, NAN, -4.0, 4.0, [1.0, 2.0]],
)
for f in ("boundary", "jump_threshold", "torque_limit", "estimator_bandwidth"):
    each(
        f"get_scenario({f})",
        lambda v, f=f: fl.get_scenario("fig5", **{f: v}),
        [x for x in BAD_NUM if x is not None and x != 1e300] + [0.0],
    )
each(
    "get_scenario(c)",
    lambda v: fl.get_scenario("fig5", c=v),
    [STR, True, None, NAN, [1, 2], {}, [1, 2, 3, "a"]],
)
each(
    "get_scenario(taylor_order)",
    lambda v: fl.get_scenario("fig5", taylor_order=v),
    [STR, True, None, NAN, -1, 4, 2.5, 10**30],
)
each(
    "get_scenario(plant_modes)",
    lambda v: fl.get_scenario("fig5", plant_modes=v),
    [STR, True, None, 0, 10**9, 2.0],
)
each(
    "get_scenario(window)",
    lambda v: fl.get_scenario("fig5", window=v),
    [STR, None, (1,), (2, 1), (NAN, 1), (-1, 2), 3.0, ("a", "b")],
)
each(
    "get_scenario(controller)",
    lambda v: fl.get_scenario("fig5", controller=v),
    ["PID", None, 3, True],
)
each("get_scenario(derivatives)", lambda v: fl.get_scenario("fig5", derivatives=v), ["x", None, 3])
each(
    "get_scenario(parameters)",
    lambda v: fl.get_scenario("fig5", parameters=v).build(),
    ["nope", None, 3, True, ""],
)
each(
    "get_scenario(disturbance)",
    lambda v: fl.get_scenario("fig5", disturbance=v),
    [
        STR,
        3,
        {"kind": "x"},
        {"kind": "sine"},
        {"kind": "sine", "amplitude": "a", "frequency_hz": 1},
        [3],
        {"kind": "sine", "amplitude": 1, "frequency_hz": NAN},
    ],
)
# parameters / modes / models
each("load_parameters", fl.load_parameters, ["nope", None, 3, True, ""])
for f in (
    "length",
    "thickness",
    "width",
    "mass_per_length",
    "youngs_modulus",
    "hub_inertia",
    "zeta1",
    "omega1",
):

    def mk(v, f=f):
        d = {
            k: getattr(P, k)
            for k in (
                "length",
                "thickness",
                "width",
                "mass_per_length",
                "youngs_modulus",
                "hub_inertia",
                "zeta1",
                "omega1",
            )
        }
        d[f] = v
        return fl.ArmParameters(**d)

    each(
        f"ArmParameters({f})",
        mk,
        [STR, True, None, NAN, -1.0, [1.0, 2.0]] + ([] if f in ("hub_inertia", "zeta1") else [0.0]),
    )
each("hub_beam_modes(params)", lambda v: fl.hub_beam_modes(v), [None, STR, 3])
each(
    "hub_beam_modes(n_modes)",
    lambda v: fl.hub_beam_modes(P, v),
    [STR, True, None, 0, -1, 2.5, 10**6],
)
modes = fl.hub_beam_modes(P, 3)
each("ModeSet.shape(x)", modes.shape, [STR, None, NAN, -1.0, 1e3])
each("ModeSet.derivative(order)", lambda v: modes.derivative(0.1, v), [STR, None, 4, -1, 1.5, True])
each("arm_model(params)", lambda v: fl.arm_model(v), [None, STR])
each("arm_model(n_modes)", lambda v: fl.arm_model(P, v), [STR, True, None, 0, 2.5, 10**6])
each(
    "arm_model(zeta)", lambda v: fl.arm_model(P, 3, zeta=v), [STR, True, NAN, -1.0, [0.1, 0.2], {}]
)
each("control_model(params)", fl.control_model, [None, STR, 3])
each(
    "perturbed_model(omega1)",
    lambda v: fl.perturbed_model(cm, omega1=v),
    [STR, True, None, NAN, -1.0, 0.0],
)
each("perturbed_model(model)", lambda v: fl.perturbed_model(v), [None, STR])
each(
    "calibrate_hub_inertia(omega1)",
    lambda v: fl.calibrate_hub_inertia(P, v),
    [STR, True, NAN, -1.0, 1e300],
)
each(
    "fem_frequencies(n_elements)",
    lambda v: fl.fem_frequencies(P, 3, v),
    [STR, True, None, 2, 2.5, 10**9],
)
each("characteristic_roots(ratio)", lambda v: fl.characteristic_roots(v, 3), [STR, None, NAN, -1.0])
each(
    "characteristic_roots(n)", lambda v: fl.characteristic_roots(1.0, v), [STR, None, 0, 2.5, 10**9]
)
each(
    "frequencies_vs_hub_inertia",
    lambda v: fl.frequencies_vs_hub_inertia(P, v),
    [STR, None, [NAN], [-1.0], np.array([])],
)
each(
    "flexible_frequency_response(omega)",
    lambda v: fl.flexible_frequency_response(plant, v),
    [STR, None, [NAN], [-1.0]],
)
each(
    "flexible_frequency_response(output)",
    lambda v: fl.flexible_frequency_response(plant, [1.0], v),
    ["x", None, 3],
)
each("audit_table1(density)", lambda v: fl.audit_table1(P, v), [STR, True, None, NAN, -1.0, 0.0])
# controllers
for cls in (fl.SMC, fl.SMCDE, fl.SMCPE, fl.DOB, fl.ESO, fl.UDE):
    each(f"{cls.__name__}(model)", lambda v, cls=cls: cls(v), [None, STR, P])
    each(f"{cls.__name__}(k)", lambda v, cls=cls: cls(cm, k=v), [x for x in BAD_NUM if x != 1e300])
    each(f"{cls.__name__}(delta)", lambda v, cls=cls: cls(cm, delta=v), BAD_NUM + [0.0])
    each(
        f"{cls.__name__}(boundary)",
        lambda v, cls=cls: cls(cm, boundary=v),
        [STR, True, NAN, -1.0, 0.0, [1.0, 2.0]],
    )
    each(
        f"{cls.__name__}(c)",
        lambda v, cls=cls: cls(cm, c=v),
        [STR, True, None, NAN, [1, 2], {}, [0, -1, 0, 0]],
    )
for cls in (fl.DOB, fl.ESO, fl.UDE):
    each(
        f"{cls.__name__}(bandwidth)",
        lambda v, cls=cls: cls(cm, bandwidth=v),
        [x for x in BAD_NUM if x != 1e300 or cls is fl.UDE] + [0.0],
    )
each(
    "SMCDE(taylor_order)",
    lambda v: fl.SMCDE(cm, taylor_order=v),
    [STR, True, None, NAN, -1, 4, 2.5],
)
each("SMCDE(derivatives)", lambda v: fl.SMCDE(cm, derivatives=v), ["x", None, 3])
each("SMCDE(jump_threshold)", lambda v: fl.SMCDE(cm, jump_threshold=v), [STR, True, NAN, -1.0, 0.0])
each("SlidingSurface", fl.SlidingSurface, [STR, True, None, NAN, [1, 2], {}, [1, 2, 3, "a"]])
each("extrapolation_weights(order)", fl.extrapolation_weights, [STR, True, None, NAN, -1, 4, 2.5])
each("extrapolation_weights(derivatives)", lambda v: fl.extrapolation_weights(1, v), ["x", None, 3])
each(
    "design_surface(poles)",
    lambda v: fl.design_surface(cm, v),
    [STR, None, [1.0], [NAN, -1, -2], [1.0, 2.0, 3.0]],
)
each("damped_surface(zeta)", lambda v: fl.damped_surface(cm, zeta=v), [STR, True, None, NAN, -1.0])
# disturbances
each(
    "sine_disturbance(amplitude)",
    lambda v: fl.sine_disturbance(v, 1.0),
    [STR, True, None, NAN, INF, [1.0, 2.0]],
)
each(
    "sine_disturbance(frequency_hz)",
    lambda v: fl.sine_disturbance(1.0, v),
    [STR, True, None, NAN, -1.0, INF],
)
each(
    "step_disturbance(t_start)", lambda v: fl.step_disturbance(1.0, v), [STR, True, None, NAN, -1.0]
)
each("constant_disturbance", fl.constant_disturbance, [STR, True, None, NAN])
each("as_disturbance", fl.as_disturbance, [STR, 3, [3], {"kind": "x"}])
# simulate
ctl = fl.SMCDE(cm)
each("simulate(t_final)", lambda v: fl.simulate(plant, fl.SMCDE(cm), v), BAD_NUM + [0.0])
each(
    "simulate(x0)",
    lambda v: fl.simulate(plant, fl.SMCDE(cm), 0.05, v),
    [STR, [1.0, 2.0], [NAN] * 8, np.zeros((8, 2))],
)
each(
    "simulate(substeps)",
    lambda v: fl.simulate(plant, fl.SMCDE(cm), 0.05, substeps=v),
    [STR, True, None, 0, 2.5, 10**9],
)
each(
    "simulate(torque_limit)",
    lambda v: fl.simulate(plant, fl.SMCDE(cm), 0.05, torque_limit=v),
    [STR, True, NAN, -1.0, 0.0],
)
each("simulate(controller)", lambda v: fl.simulate(plant, v, 0.05), [None, STR, 3])
each("simulate(plant)", lambda v: fl.simulate(v, fl.SMCDE(cm), 0.05), [None, STR])
each(
    "simulate(disturbance)",
    lambda v: fl.simulate(plant, fl.SMCDE(cm), 0.05, disturbance=v),
    [STR, 3, [3]],
)
each(
    "simulate(measure 3 values)",
    lambda v: fl.simulate(plant, fl.SMCDE(cm), 0.05, measure=v),
    [lambda k, x, u: (1.0, 2.0, 3.0), lambda k, x, u: "a", lambda x: x[:4], 3],
)
r = fl.run_scenario("fig5", t_final=0.5)
each(
    "metrics(window)",
    lambda v: r.metrics(window=v),
    [(10, 20), STR, (1,), (0.3, 0.1), (NAN, 1.0), 3.0],
)
each("modal_rms(window)", lambda v: fl.modal_rms(r, plant, v), [(10, 20), STR, (0.3, 0.1)])
# sensors
for f, vals in {
    "encoder_counts": [STR, True, None, -1, 2.5, NAN],
    "strain_location": [STR, True, None, NAN, -1.0],
    "filter_cutoff_hz": [STR, True, NAN, -1.0, 0.0],
    "strain_noise": [STR, True, None, NAN, -1.0],
    "angle_noise": [STR, True, None, NAN, -1.0],
    "seed": [STR, True, -1, 2.5, None],
}.items():
    each(f"SensorSpec({f})", lambda v, f=f: fl.SensorSpec(**{f: v}), vals)
spec = fl.SensorSpec()
each(
    "SensorChain(strain_location)",
    lambda v: fl.SensorChain(plant, cm, fl.SensorSpec(strain_location=v), 1e-3),
    [0.5, 1e3],
)
each(
    "SensorChain(delta)",
    lambda v: fl.SensorChain(plant, cm, spec, v),
    [STR, True, None, NAN, 0.0, -1.0],
)
each(
    "SensorChain(velocity)",
    lambda v: fl.SensorChain(plant, cm, spec, 1e-3, velocity=v),
    ["x", None, 3],
)
each(
    "SensorChain(disturbance_intensity)",
    lambda v: fl.SensorChain(plant, cm, spec, 1e-3, disturbance_intensity=v),
    [STR, True, None, NAN, -1.0],
)
each(
    "RigObserver(delta)",
    lambda v: fl.RigObserver(plant, cm, spec, v),
    [STR, True, None, NAN, 0.0, -1.0],
)
each(
    "RigObserver(design_modes)",
    lambda v: fl.RigObserver(plant, cm, spec, 1e-3, design_modes=v),
    [STR, True, None, 0, 2.5, 10**6],
)
each(
    "RigObserver(disturbance_intensity)",
    lambda v: fl.RigObserver(plant, cm, spec, 1e-3, disturbance_intensity=v),
    [STR, True, None, NAN, -1.0],
)
# loop
each("loop_matrix(plant)", lambda v: fl.loop_matrix(v, fl.SMCDE(cm)), [None, STR])
each("loop_matrix(controller)", lambda v: fl.loop_matrix(plant, v), [None, STR])
each(
    "loop_matrix(scale)",
    lambda v: fl.loop_matrix(plant, fl.SMCDE(cm, boundary=0.05), scale=v),
    [STR, True, None, NAN, 0.0, -1.0, INF],
)
each(
    "loop_matrix(warmup)",
    lambda v: fl.loop_matrix(plant, fl.SMCDE(cm, boundary=0.05), warmup=v),
    [STR, True, None, -1, 2.5, 10**12],
)
# error law
each(
    "estimation_error_law(amplitude)",
    lambda v: fl.estimation_error_law(v, 10.0, 1e-3),
    [STR, True, None, NAN, -1.0],
)
each(
    "estimation_error_law(omega)",
    lambda v: fl.estimation_error_law(1.0, v, 1e-3),
    [STR, True, None, NAN, -1.0, [[1.0], "a"]],
)
each(
    "estimation_error_law(delta)",
    lambda v: fl.estimation_error_law(1.0, 10.0, v),
    [STR, True, None, NAN, -1.0, 0.0],
)
each(
    "estimation_error_law(taylor_order)",
    lambda v: fl.estimation_error_law(1.0, 10.0, 1e-3, taylor_order=v),
    [STR, True, None, -1, 4, 2.5],
)
each(
    "estimation_error_law(estimator)",
    lambda v: fl.estimation_error_law(1.0, 10.0, 1e-3, estimator=v),
    ["PID", None, 3],
)
each(
    "estimation_error_law(bandwidth)",
    lambda v: fl.estimation_error_law(1.0, 10.0, 1e-3, estimator="UDE", bandwidth=v),
    [STR, True, None, NAN, -1.0, 0.0, 5000.0],
)
each(
    "prediction_filter(name)",
    lambda v: fl.prediction_filter(v, np.exp(-1j), 1e-3),
    ["PID", None, 3],
)
# batch
each(
    "run_batch(grid)",
    lambda v: fl.run_batch("fig5", v, t_final=0.2, window=(0.1, 0.2)),
    [
        None,
        {},
        [1],
        {"foo": [1]},
        {"delta": []},
        {"delta": [STR]},
        {"delta": [NAN]},
        {"k": [STR]},
        {"taylor_order": [9]},
        {"window": [(0.1, 0.2)]},
        {"plant_modes": [STR]},
        {"plant_modes": [2.5]},
        {"k": [[0.4, 0.5]]},
        {"k": [None]},
        {"c": [STR]},
        {"c": [(1.0, 2.0)]},
        {"controller": ["PID"]},
        {"disturbance": [3]},
        {"frequency_hz": [STR]},
        {"frequency_hz": [1e6]},
        {"amplitude": [None]},
        {"t_start": [-1.0]},
        {"estimator_bandwidth": [100.0]},
        {"x0_q0": [10.0]},
        {"delta": [1.0]},
    ],
)
each("run_batch(scenario)", lambda v: fl.run_batch(v, {"k": [0.4]}), ["fig9", None, 3])
res = fl.run_batch("fig5", {"k": [0.4, 0.5]}, t_final=0.2, window=(0.1, 0.2))
each("BatchResult.sel", lambda v: res.sel(**v), [{"k": 0.7}, {"foo": 1}, {"k": STR}])
each("BatchResult[]", lambda v: res[v], ["x", 3, None])
each("BatchResult.attr", lambda v: getattr(res, v), ["nope"])
each("BatchResult.plot", lambda v: res.plot(v), ["x", 3])
each(
    "sweep(delta)",
    lambda v: fl.sweep("fig5", v, [4.15], t_final=0.2, window=(0.1, 0.2)),
    [STR, [NAN], [-1.0], [], None],
)
# widgets
each(
    "explorer_run",
    lambda kw: widgets.explorer_run(**kw),
    [
        {"delta_ms": STR},
        {"delta_ms": 0.0},
        {"frequency_hz": NAN},
        {"amplitude": -1.0},
        {"taylor_order": "2"},
        {"taylor_order": 9},
        {"boundary": 100.0},
        {"controller": "PID"},
        {"estimator_bandwidth": -1.0},
        {"taylor_order": True},
    ],
)
each(
    "DeltaFrequencyExplorer",
    lambda kw: widgets.DeltaFrequencyExplorer(**kw),
    [{"delta_ms": 1e3}, {"controller": "PID"}, {"frequency_hz": STR}, {"foo": 1}],
)
each(
    "EstimatorExplorer",
    lambda kw: widgets.EstimatorExplorer(**kw),
    [{"estimator_bandwidth": -1.0}, {"estimator_bandwidth": STR}, {"foo": 1}],
)
each(
    "HubInertiaExplorer",
    lambda kw: widgets.HubInertiaExplorer(**kw),
    [{"params": None}, {"params": P, "n_modes": 0}, {"params": P, "n_modes": STR}],
)
each("hub_inertia_view", lambda v: widgets.hub_inertia_view(P, v), [STR, NAN, -1.0, 0.0, None])
each("slider_value", lambda v: widgets.slider_value("x", v, 0, 1), [STR, NAN, 2.0, None, True])
each("plot_run(panels)", lambda v: fl.plots.plot_run(r, panels=v), [("x",), "x", None, 3])
each("arm_animation_html(results)", lambda v: fl.arm_animation_html(v, plant), [{}, None, STR])
each(
    "arm_animation_html(fps)",
    lambda v: fl.arm_animation_html({"a": r}, plant, fps=v),
    [STR, 0.0, -1.0, NAN, True],
)


IDS = [label for label, _ in cases]


@pytest.fixture(autouse=True)
def _no_hang():
    """A call that hangs fails (SIGALRM after 60 s) instead of blocking the suite."""

    def alarm(*_):
        raise TimeoutError("the call hung for 60 s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("call", [fn for _, fn in cases], ids=IDS)
def test_bad_input_is_refused_with_a_flexarm_error(call):
    import matplotlib.pyplot as plt

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning from numpy is a crash too
        try:
            out = call()
        except fl.FlexarmError as exc:
            assert str(exc)  # a message, naming the parameter
            return
        finally:
            plt.close("all")
    pytest.fail(f"accepted a bad value, returned {out!r:.200}")


def test_the_scan_covers_each_kind_of_bad_value():
    """The table above holds each kind the issue lists, for many parameters."""
    kinds = {"'a'": 0, "True": 0, "None": 0, "nan": 0, "-1": 0, "1e+300": 0, "[1.0, 2.0]": 0}
    for label in IDS:
        for k in kinds:
            kinds[k] += k in label
    assert all(n >= 5 for n in kinds.values()), kinds
    assert len(IDS) > 600
