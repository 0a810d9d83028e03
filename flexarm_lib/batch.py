"""Batch runs: one experiment over a grid of any of its settings, all cases at once.

The data flow of a batch (:func:`run_batch`; :func:`sweep` is its short form over delta and the
disturbance frequency):

1. **Cases.** Every point of the grid of named axes is a :class:`~flexarm_lib.scenarios.Scenario`
   (validated like any run), built into its plant, controller and disturbance by the scenario
   itself, so a case is exactly the single run ``run_scenario`` would do.
2. **Groups.** Cases that share their structure run together: their models (the scenario's
   declared key, parameters and plant modes), the controller class and its settings declared as
   structure (:func:`~flexarm_lib.controllers.batch_key`), the kinds of disturbance parts.
3. **Law.** Per group, :func:`~flexarm_lib.controllers.stacked` turns the cases' controllers
   into one whose number settings are arrays over the cases: the control law that runs here is
   the very ``step`` of the single controller, on arrays. A class declared not ``vectorised``
   (any :class:`~flexarm_lib.controllers.DigitalController`) steps one object per case
   (:class:`CaseByCase`).
4. **Plant and disturbance.** Each case carries its plant, all its flexible modes and its
   disturbance's exosystem in one augmented state [x; z], propagated exactly by that case's
   matrix exponential (:func:`~flexarm_lib.simulator.augmented`); steps are placed by
   :meth:`~flexarm_lib.disturbances.Disturbance.step_events`, as in ``simulate``.
5. **Window.** The :class:`~flexarm_lib.metrics.WindowAccumulator` of single runs sums the
   metrics chunk by chunk (memory does not grow with the run length): the same definitions,
   continuous ones integrated exactly over each period (:mod:`flexarm_lib.metrics`).

All cases advance together, one sample per iteration, as numpy arrays over the cases. A case
with a longer period has fewer samples and drops out of the active set when it is done (cases
are sorted by their sample count, so the active set is always a leading slice).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
import time

import numpy as np
import scipy.linalg

from ._checks import check_memory, check_time, finite_number, integer, record_cost
from .closedloop import closed_loop
from .controllers import CONTROLLERS, batch_key, declared_settings, restrict, stacked
from .disturbances import Constant, Sine, Step
from .exceptions import FlexarmError, MissingAttributeError, UnknownNameError, UnknownSettingError
from .metrics import METRICS, WindowAccumulator, held_system, period_gramians, step_correction
from .progress import Progress
from .scenarios import GENERAL_FIELDS, Scenario, get_scenario
from .scenarios import _models as _scenario_models
from .settings import setting_names
from .simulator import DIVERGENCE_LIMIT, augmented, zoh

__all__ = ["BATCH_METRICS", "SWEEP_METRICS", "DISTURBANCE_AXES", "SweepError", "BatchKeyError",
           "BatchAttributeError", "IgnoredBatchSettingError", "CaseByCase", "BatchResult",
           "SweepResult", "WindowAccumulator", "run_batch", "sweep"]

#: metrics of every batch case, each an array over the grid: those of a single run
#: (:data:`flexarm_lib.metrics.METRICS`, one definition each, see :mod:`flexarm_lib.metrics`)
BATCH_METRICS = METRICS
SWEEP_METRICS = BATCH_METRICS
#: metrics that are validity flags (1.0 or 0.0): kept where a run diverged, not set to NaN
_FLAGS = ("aliased", "beyond_small_deflection")
#: grid axes that set a field of the scenario's one disturbance part, -> (part classes, field)
DISTURBANCE_AXES = {"amplitude": ((Sine, Step, Constant), "amplitude"),
                    "frequency_hz": ((Sine,), "omega"),
                    "phase": ((Sine,), "phase"),
                    "t_start": ((Step,), "t_start")}
#: numeric axes with a range the batch checks before building anything
_RANGES = {"delta": (1e-5, 0.1, "s"), "frequency_hz": (0.0, 500.0, "Hz")}
_CHUNK = 128


class SweepError(FlexarmError):
    """Bad batch or sweep input."""


class BatchKeyError(SweepError, UnknownNameError):
    """A metric, axis or grid value a batch result does not have (also a ``KeyError``)."""


class BatchAttributeError(SweepError, MissingAttributeError):
    """An attribute, axis or setting a batch result does not have (also an ``AttributeError``)."""


# --------------------------------------------------------------------------------------------
# the result
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class BatchResult:
    """Metrics over a grid of named axes.

    Attributes
    ----------
    axes : dict
        axis name -> values (a 1-D array: floats, or objects such as None or a controller name),
        in the order of the grid's dimensions. Each axis is also an attribute (``result.delta``).
    metrics : dict
        name -> array of the grid's shape, for every name of
        :data:`~flexarm_lib.metrics.METRICS`: the same definition and, for the same case, the
        same value as ``run_scenario(...).metrics(window=...)`` (the table of
        :mod:`flexarm_lib.metrics`). NaN where the run diverged.
    diverged : ndarray of bool, the grid's shape
        True where a state exceeded the divergence limit: the controller stopped working.
    aliased : ndarray of bool, the grid's shape
        True where a disturbance sine lies above the Nyquist frequency pi / delta: the
        estimator sees an aliased, slower signal (:func:`~flexarm_lib.metrics.aliased`).
    beyond_small_deflection : ndarray of bool, the grid's shape
        True where the elastic tip deflection at a sample anywhere in the run exceeds
        :data:`~flexarm_lib.metrics.SMALL_DEFLECTION` times the length: outside the linear
        model, read the numbers as a sign of failure (:func:`~flexarm_lib.metrics.beyond_small_deflection`).
    scenario : str
    settings : dict
        The settings every case shares (each scenario field that is not an axis, and the
        ``amplitude`` of a one-part disturbance); also attributes (``result.taylor_order``).
    window : (t0, t1) [s]
    """

    axes: dict
    metrics: dict
    diverged: np.ndarray
    scenario: str
    settings: dict
    window: tuple
    aliased: np.ndarray | None = None
    beyond_small_deflection: np.ndarray | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.metrics:
            raise BatchKeyError(f"unknown metric {name!r}; available: {', '.join(self.metrics)}")
        return self.metrics[name]

    def __getattr__(self, name: str):
        axes = self.__dict__.get("axes", {})
        if name in axes:
            return axes[name]
        settings = self.__dict__.get("settings", {})
        if name in settings:
            return settings[name]
        raise BatchAttributeError(f"BatchResult has no attribute, axis or setting {name!r}; axes: "
                             f"{', '.join(axes)}")

    @property
    def shape(self) -> tuple:
        return tuple(len(v) for v in self.axes.values())

    def sel(self, **values) -> "BatchResult":
        """The sub-grid at the given axis values (``result.sel(taylor_order=2, delta=1e-3)``);
        the selected axes are removed. Floats match to 1e-9 relative."""
        index = []
        axes = {}
        for name, vals in self.axes.items():
            if name not in values:
                index.append(slice(None))
                axes[name] = vals
                continue
            index.append(_position(name, vals, values[name]))
        unknown = set(values) - set(self.axes)
        if unknown:
            raise BatchKeyError(f"unknown axis {sorted(unknown)}; axes: {', '.join(self.axes)}")
        idx = tuple(index)
        flag = lambda v: None if v is None else v[idx]
        return BatchResult(axes=axes, metrics={k: v[idx] for k, v in self.metrics.items()},
                           diverged=self.diverged[idx], scenario=self.scenario,
                           settings={**self.settings, **values}, window=self.window,
                           aliased=flag(self.aliased),
                           beyond_small_deflection=flag(self.beyond_small_deflection))

    def to_frame(self) -> np.ndarray:
        """One row per case: a numpy record array with a column per axis, per metric and
        ``diverged`` (``pandas.DataFrame(result.to_frame())`` if you use pandas)."""
        grids = np.meshgrid(*[np.asarray(v, dtype=object) for v in self.axes.values()],
                            indexing="ij")
        columns = {name: g.ravel() for name, g in zip(self.axes, grids)}
        for name, v in columns.items():
            if all(isinstance(e, numbers.Real) and not isinstance(e, bool) for e in v):
                columns[name] = v.astype(float)
        columns.update({name: v.ravel() for name, v in self.metrics.items()})
        columns["diverged"] = self.diverged.ravel()
        for name in ("aliased", "beyond_small_deflection"):
            if getattr(self, name) is not None:
                columns[name] = getattr(self, name).ravel()
        return np.rec.fromarrays(list(columns.values()), names=list(columns))

    def plot(self, metric: str = "vibration_rms", **kwargs):
        """A map of one metric over the two free axes (log colour scale), or a curve over one;
        see :func:`flexarm_lib.plots.plot_batch`. Returns the matplotlib Axes."""
        from .plots import plot_batch
        return plot_batch(self, metric, **kwargs)


SweepResult = BatchResult


def _position(name, values, value):
    for i, v in enumerate(values):
        if v is value or (isinstance(v, str) and v == value):
            return i
        if isinstance(v, numbers.Real) and isinstance(value, numbers.Real) and \
                not isinstance(v, bool) and math.isclose(float(v), float(value), rel_tol=1e-9, abs_tol=0.0):
            return i
    raise BatchKeyError(f"{name} = {value!r} is not on the grid; values: {list(values)}")


# --------------------------------------------------------------------------------------------
# cases
# --------------------------------------------------------------------------------------------
def _axis_length(name, values) -> int:
    """The number of cases an axis holds, without converting it (a huge axis is refused by
    the memory estimate before anything is built)."""
    if isinstance(values, np.ndarray):
        return 1 if values.ndim == 0 else int(values.shape[0])
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__len__"):
        return 1
    return len(values)


def _axis_values(name, values):
    """The cases of one axis: the elements of the top-level sequence, each one case, never
    unpacked further: ``{"c": [(1, 0.8931, 1, 1), (2, 0.8931, 2, 2)]}`` is two surfaces, a
    disturbance value that is a list of specs is one summed disturbance. A single value (a
    number, a string, a dict) is an axis of one case."""
    if name == "window":
        raise SweepError("'window' cannot be an axis: a batch's metrics share one window; pass "
                         "it as a fixed setting, run_batch(..., window=(t0, t1)) [s], or run one "
                         "batch per window")
    if isinstance(values, np.ndarray):
        arr = [values.item()] if values.ndim == 0 else list(values)
    elif isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
        arr = [values]
    else:
        arr = list(values)
    if not arr:
        raise SweepError(f"the axis {name!r} needs at least one value")
    arr = [v.item() if isinstance(v, np.generic) else
           tuple(v.tolist()) if isinstance(v, np.ndarray) else
           tuple(v) if isinstance(v, list) and name != "disturbance" else v for v in arr]
    if name in _RANGES:
        lo, hi, unit = _RANGES[name]
        arr = [finite_number(name, v, SweepError, lo=lo, hi=hi, unit=unit) for v in arr]
    if all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in arr):
        return np.array(arr, dtype=int)
    if all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in arr):
        return np.array(arr, dtype=float)
    out = np.empty(len(arr), dtype=object)
    for i, v in enumerate(arr):
        out[i] = v
    return out


class IgnoredBatchSettingError(SweepError, UnknownSettingError):
    """An axis or fixed setting the batch's controllers do not declare (also a ``TypeError``)."""


def _controller_names(base: Scenario, axes: dict, fixed: dict) -> list:
    if "controller" in axes:
        names = [str(c) for c in axes["controller"]]
    else:
        names = [fixed.get("controller", base.controller)]
    for n in names:
        if n not in CONTROLLERS:
            raise SweepError(f"controller must be one of {', '.join(map(repr, CONTROLLERS))}, "
                             f"got {n!r}")
    return names


def _check_controller_settings(names: list, axes: dict, fixed: dict) -> None:
    """Refuse an axis or a fixed setting that no controller of the batch declares, naming it
    (its cases would be identical without a word). With several controllers (a
    ``controller`` axis) a setting declared by one of them is given to those that declare it,
    and the cases of the others repeat along that axis."""
    declared = {n: setting_names(CONTROLLERS[n].Settings) for n in names}
    ignored = [k for k in list(axes) + list(fixed)
               if k not in GENERAL_FIELDS and k not in DISTURBANCE_AXES
               and k not in ("name", "title") and not any(k in d for d in declared.values())]
    if ignored:
        readers = declared_settings()
        said = "; ".join(f"{k!r} is read by {', '.join(n for n, s in readers.items() if k in s)}"
                         for k in ignored if any(k in s for s in readers.values()))
        kind = lambda k: "an axis" if k in axes else "a fixed setting"
        raise IgnoredBatchSettingError(
            f"{', '.join(f'{k!r} is {kind(k)} of this batch' for k in ignored)}, but "
            f"{' and '.join(names)} ignore{'s' if len(names) == 1 else ''} "
            f"{'it' if len(ignored) == 1 else 'them'}: every case would "
            f"be the same{'. ' + said if said else ''}. The settings of "
            f"{' and '.join(names)}: {', '.join(sorted(set().union(*declared.values())))}; "
            f"the general ones: {', '.join(GENERAL_FIELDS)}")


def _with_disturbance_setting(dist, name, value):
    classes, field = DISTURBANCE_AXES[name]
    idx = [i for i, p in enumerate(dist.parts) if isinstance(p, classes)]
    if len(idx) != 1:
        kinds = [type(p).__name__ for p in dist.parts] or ["no disturbance"]
        raise SweepError(f"the axis {name!r} sets the {field} of the disturbance's one "
                         f"{'/'.join(c.__name__ for c in classes)} part, but this disturbance has "
                         f"{' + '.join(kinds)} ({dist.describe()}); give the disturbance as "
                         f"disturbance={{'kind': ...}} or make 'disturbance' an axis")
    v = finite_number(name, value, SweepError, nonnegative=name in ("frequency_hz", "t_start"))
    if name == "frequency_hz":
        v = 2 * math.pi * v
    parts = list(dist.parts)
    parts[idx[0]] = dataclasses.replace(parts[idx[0]], **{field: v})
    return dataclasses.replace(dist, parts=tuple(parts))


def _case(base: Scenario, point: dict) -> Scenario:
    """The scenario of one grid point: the base with the point's general fields and the
    settings its controller declares (a setting only another controller of the batch declares
    is not its: checked by :func:`_check_controller_settings`)."""
    changes = {k: v for k, v in point.items() if k not in DISTURBANCE_AXES}
    cls = CONTROLLERS[changes.get("controller", base.controller)]
    names = setting_names(cls.Settings)
    changes = {k: v for k, v in changes.items() if k in GENERAL_FIELDS or k in names}
    sc = base.replace(**changes) if changes else base
    dist = sc.disturbance
    for name in DISTURBANCE_AXES:
        if name in point:
            dist = _with_disturbance_setting(dist, name, point[name])
    return dataclasses.replace(sc, disturbance=dist) if dist is not sc.disturbance else sc


# --------------------------------------------------------------------------------------------
# the batch runner
# --------------------------------------------------------------------------------------------
def run_batch(scenario, grid: dict, progress: bool | None = None, allow_long: bool = False,
              **settings) -> BatchResult:
    """Run an experiment over a grid of named axes, all cases at once.

    Parameters
    ----------
    scenario : str or Scenario
        A scenario of ``data/scenarios.json`` ("fig3" ... "fig6") or a Scenario object.
    grid : dict
        axis name -> sequence of values; the result has one dimension per axis, in this order.
        An axis is a general scenario field (``controller`` (a name of
        :data:`~flexarm_lib.controllers.CONTROLLERS`), ``torque_limit``, ``x0_q0``,
        ``plant_modes``, ``disturbance`` (specs), ``plant`` (ArmModels, e.g. perturbed arms:
        the controller stays designed on the control model), ``sensors`` (SensorSpecs: each
        case's controller sees its own sensor chain) ...), any setting a batch controller declares
        (``delta`` [s], ``k`` [N m], ``boundary``, ``c``, ``taylor_order``, ``jump_threshold``,
        ``estimator_bandwidth``, a registered class's own such as the README's ``tau``), or a
        setting of the disturbance's one part: ``amplitude`` [N m], ``frequency_hz`` [Hz] and
        ``phase`` of a sine, ``t_start`` [s] of a step. An axis or fixed setting that no
        controller of the batch declares is refused (IgnoredBatchSettingError, naming it); with
        a ``controller`` axis, a setting goes to the controllers that declare it.
    progress : bool or None
        Show a progress bar; None (default): in a notebook, for a batch estimated above 2 s.
    allow_long : bool
        Run a batch estimated above the time budget (``FLEXARM_TIME_LIMIT_S``, default 300 s)
        instead of refusing it. The estimate is the number of case-steps times the cost per
        case-step measured by the session's earlier batches.
    **settings
        Fixed settings of every case, as for :func:`~flexarm_lib.scenarios.run_scenario`
        (``disturbance={"kind": "step", "amplitude": 0.3, "t_start": 1.0}``, ``t_final`` ...).

    Returns
    -------
    BatchResult

    Raises
    ------
    SweepError
        For an empty axis, a value out of range, or an axis the disturbance has no part for.
    ScenarioError, DisturbanceError
        For a setting a single run would refuse (the case is validated as a Scenario).
    SizeError
        For a grid whose arrays would exceed the memory budget, before anything is allocated,
        or whose run is estimated above the time budget (unless ``allow_long``), before any case
        is built.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> res = fl.run_batch("fig5", {"taylor_order": [0, 1], "delta": [1e-3, 2e-3]},
    ...                    t_final=1.0, window=(0.5, 1.0))
    >>> res.shape
    (2, 2)
    >>> bool(res.sel(taylor_order=1)["est_error_rms"][0] < res.sel(taylor_order=0)["est_error_rms"][0])
    True
    """
    if not isinstance(grid, dict) or not grid:
        raise SweepError("grid must be a non-empty dict of axis name -> values, e.g. "
                         "{'delta': [1e-3, 2e-3], 'frequency_hz': [4.15, 10.0]}")
    overlap = set(grid) & set(settings) if isinstance(grid, dict) else set()
    if overlap:
        raise SweepError(f"{sorted(overlap)} is both an axis and a fixed setting of this batch; "
                         f"give it in one place only (as an axis: a list of its values)")
    general = {k: v for k, v in settings.items() if k in GENERAL_FIELDS}
    fixed = {k: v for k, v in settings.items() if k not in GENERAL_FIELDS}
    if isinstance(scenario, Scenario):
        base = scenario.replace(**general) if general else scenario
        name = scenario.name
    else:
        base = get_scenario(scenario, **general)
        name = scenario
    known = set().union(*(setting_names(c.Settings) for c in CONTROLLERS.values()))
    unknown = set(grid) - set(GENERAL_FIELDS) - known - set(DISTURBANCE_AXES)
    if unknown:
        raise SweepError(f"unknown axis {sorted(unknown)}; an axis is a general scenario setting "
                         f"({', '.join(GENERAL_FIELDS)}), a setting a controller declares "
                         f"({', '.join(sorted(known))}) or {', '.join(DISTURBANCE_AXES)}")
    lengths = [_axis_length(axis, values) for axis, values in grid.items()]
    n_cases = math.prod(lengths)
    na_ = 2 * base.plant_modes + 2 + max(base.disturbance.n_states, 2)
    check_memory(8.0 * n_cases * (na_**2 + (_CHUNK + 2) * (na_ + 4) + 60),
                 f"a batch of {' x '.join(map(str, lengths))} = {n_cases} cases",
                 "use fewer values per axis (or split the grid into several batches)")
    axes = {axis: _axis_values(axis, values) for axis, values in grid.items()}
    names = _controller_names(base, axes, fixed)
    _check_controller_settings(names, axes, fixed)
    if fixed:                # the controller settings every case shares, where it declares them
        own = setting_names(CONTROLLERS[base.controller].Settings)
        mine = {k: v for k, v in fixed.items() if k in own}
        base = base.replace(**mine) if mine else base
        others = {k: v for k, v in fixed.items() if k not in own}
    else:
        others = {}
    shape = tuple(len(v) for v in axes.values())
    n_cases = int(np.prod(shape))
    modes = max([base.plant_modes if base.plant is None else base.plant.n_modes]
                + [integer("plant_modes", v, 1, 50, SweepError) for v in axes.get("plant_modes", [])]
                + [getattr(v, "n_modes", 1) for v in axes.get("plant", [])])
    na_ = 2 * modes + 2 + max(base.disturbance.n_states, 2)
    check_memory(8.0 * n_cases * (na_**2 + (_CHUNK + 2) * (na_ + 4) + 60),
                 f"a batch of {' x '.join(map(str, shape))} = {n_cases} cases",
                 "use fewer values per axis (or split the grid into several batches)")
    cases = [_case(base, {**others, **dict(zip(axes, point))})
             for point in itertools.product(*axes.values())]
    if any(c.disturbance.functions for c in cases):
        raise SweepError("a disturbance given as a function of time has no exosystem and cannot "
                         "be batched; run it with simulate(), which integrates it by quadrature")
    if any(c.delta > c.t_final for c in cases):
        raise SweepError("every delta must be <= t_final (the run holds no whole period)")
    counts = np.array([math.floor(c.t_final / c.delta + 1e-9) for c in cases])
    work = float(np.sum(counts))
    check_time(work, f"a batch of {' x '.join(map(str, shape))} = {n_cases} cases",
               "shorten t_final, lengthen delta, or use fewer values per axis", allow_long)
    started = time.perf_counter()
    built = [c.build() for c in cases]
    groups: dict = {}
    for i, (_, ctl, _, dist) in enumerate(built):
        key = (cases[i].model_key, batch_key(ctl), tuple(type(p) for p in dist.parts),
               cases[i].sensors is None)
        groups.setdefault(key, []).append(i)
    metrics = {m: np.full(n_cases, np.nan) for m in BATCH_METRICS}
    diverged = np.zeros(n_cases, dtype=bool)
    beyond = np.zeros(n_cases, dtype=bool)
    aliased = np.array([c.disturbance.max_frequency > math.pi / c.delta for c in cases])
    steps = sum(int(counts[idx].max()) for idx in groups.values())
    # the bar counts one unit per case set up (its matrix exponentials) and one per sample step
    with Progress(steps + n_cases, f"batch {' x '.join(map(str, shape))}", progress,
                  work / 4e6 + steps * 4e-5) as bar:
        done = 0
        for idx in groups.values():
            out, div = _run_group([cases[i] for i in idx], [built[i] for i in idx], bar, done)
            done += int(counts[idx].max()) + len(idx)
            for m in BATCH_METRICS:
                metrics[m][idx] = out[m] if m in _FLAGS else np.where(div, np.nan, out[m])
            diverged[idx] = div
            beyond[idx] = out["beyond_small_deflection"] > 0.5
    record_cost("batch", time.perf_counter() - started, work)
    return BatchResult(axes=axes, metrics={m: v.reshape(shape) for m, v in metrics.items()},
                       diverged=diverged.reshape(shape), scenario=name,
                       settings=_shared_settings(base, axes, others),
                       window=base.window if "window" not in axes else None,
                       aliased=aliased.reshape(shape),
                       beyond_small_deflection=beyond.reshape(shape))


def _shared_settings(base: Scenario, axes: dict, others: dict) -> dict:
    out = {f.name: getattr(base, f.name) for f in dataclasses.fields(Scenario)
           if f.name not in axes and f.name not in ("name", "title", "settings")}
    out.update({k: v for k, v in {**base.setting_values, **others}.items() if k not in axes})
    if len(base.disturbance.parts) == 1 and "amplitude" not in axes and "disturbance" not in axes:
        out["amplitude"] = getattr(base.disturbance.parts[0], "amplitude", None)
    return out


def _run_group(cases, built, bar, done):
    """One group of cases of one structure; returns (metrics per case, diverged per case, the
    largest elastic tip deflection at a sample of the whole run per case [m])."""
    plant = built[0][0]
    n, ne = plant.n_states, built[0][3].n_states
    na_ = n + ne
    deltas = np.array([c.delta for c in cases])
    counts = np.array([math.floor(c.t_final / c.delta + 1e-9) for c in cases])
    order = np.argsort(-counts, kind="stable")            # longest first: active set = a prefix
    cases = [cases[i] for i in order]
    built = [built[i] for i in order]
    dd, counts = deltas[order], counts[order]
    nc = len(cases)
    B_aug = np.vstack([plant.B, np.zeros((ne, 1))])
    Phi = np.empty((nc, na_, na_))
    Gam = np.empty((nc, na_))
    X = np.zeros((nc, na_))
    pre, post, corr = {}, {}, {}
    C_tip = plant.C[0]
    C_vib = C_tip.copy()
    C_vib[0] -= plant.params.length
    nw = na_ + 2
    rows = np.empty((nc, 4, nw))     # per case: the surface c and the disturbance's h may differ
    Q = np.empty((nc, 4, nw, nw))
    gramians: dict = {}
    memo: dict = {}          # cases that share delta and exosystem share their exponentials
    for i, ((_, ctl, x0, dist), d) in enumerate(zip(built, dd)):
        M = augmented(plant.A, plant.B, dist)
        zkey = (float(d), M.tobytes())
        if zkey not in memo:
            memo[zkey] = zoh(M, B_aug, d)
        Phi[i], Gam[i] = memo[zkey]
        Mw, rows[i] = held_system(plant.A, plant.B, np.asarray(ctl.surface.c, dtype=float), C_vib,
                                  C_tip, dist.generator(), dist.output())
        key = (d, tuple(ctl.surface.c), dist.generator().tobytes(), dist.output().tobytes())
        if key not in gramians:                      # cases that differ only in the law share it
            gramians[key] = period_gramians(Mw, rows[i], d)
        Q[i] = gramians[key]
        if i % 64 == 63:
            bar.update(done + i + 1)
        X[i, :n], X[i, n:] = x0, dist.state(0.0)
        seen = set()
        for k, tau, col in dist.step_events(d, int(counts[i])):
            if tau == 0:
                pre.setdefault(k, []).append((i, col))
                continue
            if k in seen:
                raise SweepError(f"two steps fall inside one period (sample {k}, delta = {d:g} s); "
                                 f"the batch integrates one step per period: run it with simulate()")
            seen.add(k)
            post.setdefault(k, []).append((i, _expm_column(M, d - tau, n + col)))
            corr.setdefault(k, []).append((i, *step_correction(Mw, rows[i], d, [(tau, n + col)])))
    pre = {k: (np.array([i for i, _ in v]), np.array([n + c for _, c in v])) for k, v in pre.items()}
    post = {k: (np.array([i for i, _ in v]), np.array([j for _, j in v])) for k, v in post.items()}
    corr = {k: (np.array([e[0] for e in v]), np.array([e[1] for e in v]),
                np.array([e[2] for e in v])) for k, v in corr.items()}
    t0, t1 = np.array([c.window for c in cases]).T
    k_start = np.ceil(t0 / dd - 1e-9).astype(int)
    k_stop = np.minimum(np.ceil(t1 / dd - 1e-9).astype(int), counts)
    n_window = np.maximum(k_stop - k_start, 0)
    if np.any(n_window == 0):
        raise SweepError(f"the window {cases[0].window} s holds no sample for some delta; widen it")
    acc = WindowAccumulator(rows, Q, k_start, k_stop, dd, corr, plant.params.length, 1e-3,
                            [b[3].max_frequency for b in built])
    lim = np.array([math.inf if c.torque_limit is None else c.torque_limit for c in cases])
    limited = bool(np.isfinite(lim).any())
    cm = _scenario_models(cases[0].parameters, cases[0].plant_modes)[1]   # shared by the group
    law = _law([b[1] for b in built], cm)
    diverged = np.zeros(nc, dtype=bool)
    buf_w = np.empty((_CHUNK, nc, nw))               # [x; z; u; d_est] at the samples
    sensors = [c.sensor_chain() for c in cases] if cases[0].sensors is not None else None
    for chain in sensors or ():
        chain.reset()
    last_u = np.zeros(nc)                            # the torque applied over the last period
    Nmax, k = int(counts[0]), 0
    with np.errstate(over="ignore", invalid="ignore"):
        while k < Nmax:
            na = int(np.sum(counts > k))
            if na != law.n_cases:
                _restrict(law, cm, na)
            seg_end = int(counts[na - 1])
            Pa, Ga, la = Phi[:na], Gam[:na], lim[:na]
            while k < seg_end:
                L = min(_CHUNK, seg_end - k)
                state = [X[:na]]
                bad = _chunk(law, k, k + L, state, Pa, Ga, la if limited else None, pre, post,
                             buf_w, na, na_, sensors and (sensors[:na], n, last_u))
                X[:na] = state[0]
                acc.add(k, buf_w[:L, :na])
                if bad.any():
                    diverged[:na] |= bad
                    X[:na][bad] = 0.0
                k += L
                bar.update(done + nc + k)
    out = acc.result(counts)
    inverse = np.empty(nc, dtype=int)
    inverse[order] = np.arange(nc)
    return {m: v[inverse] for m, v in out.items()}, diverged[inverse]


class _ArrayLaw:
    """A stacked law as :func:`~flexarm_lib.closedloop.closed_loop` steps it (through
    :func:`_step`, which names a law that says vectorised but branches on an array)."""

    __slots__ = ("law",)

    def __init__(self, law):
        self.law = law

    def step(self, rows):
        return _step(self.law, rows)

    def applied(self, u):
        self.law.applied(u)


def _chunk(law, start, stop, state, Pa, Ga, limit, pre, post, buf_w, na, na_, sensors=None):
    """Samples start..stop-1 of the active cases through the one closed loop
    (:func:`~flexarm_lib.closedloop.closed_loop`): the plant propagator is each case's exact
    augmented exponential [x; z], a step on a sample instant or inside a period added where it
    falls; the record is the chunk's buffer of [x; z; u; d_est] at the samples. Returns the
    cases whose state left the divergence limit (checked at the chunk's end: they are set to 0
    and carried on, their metrics NaN). ``sensors``: (the active cases' sensor chains, plant
    states, the torques of the last period), each case's chain given its plant state and the
    torque applied, as in simulate; None: the exact states."""
    bad = np.zeros(na, dtype=bool)

    def measure(m):
        if m in pre:
            i, j = pre[m]
            state[0][i, j] += 1.0                            # a step on this sample instant
        if sensors:
            chains, n, last_u = sensors
            X = state[0]
            return np.array([chain(m, X[i, :n], last_u[i]) for i, chain in enumerate(chains)],
                            dtype=float).T.copy()
        return np.ascontiguousarray(state[0][:, :4].T)

    def record(m, u):
        if sensors:
            sensors[2][:na] = u
        r = m - start
        buf_w[r, :na, :na_] = state[0]
        buf_w[r, :na, na_] = u
        buf_w[r, :na, na_ + 1] = law.d_est

    def propagate(m, u):
        Xa = np.matmul(Pa, state[0][:, :, None])[:, :, 0] + Ga * u[:, None]
        if m in post:
            i, J = post[m]
            Xa[i] += J                                       # a step inside this period
        state[0] = Xa

    def check(m):
        if m == stop - 1:
            X = state[0]
            bad[:] = ~np.all(np.isfinite(X) & (np.abs(X) < DIVERGENCE_LIMIT), axis=1)
        return False                    # a batch carries on: the other cases are still running

    closed_loop(_ArrayLaw(law), start, stop, measure, propagate, limit, record, check)
    return bad


class CaseByCase:
    """The cases of a controller class that is not ``vectorised``, stepped one object each:
    the batch's view of any :class:`~flexarm_lib.controllers.DigitalController` (``step`` on
    the rows of the state returns the array of the cases' torques; ``s``, ``d_est``, ``d_avg``
    are read back as arrays)."""

    def __init__(self, controllers):
        self.cases = list(controllers)
        self.n_cases = len(self.cases)
        for c in self.cases:
            c.reset()

    def step(self, rows):
        cols = rows.T.tolist()
        return np.array([float(c.step(tuple(x))) for c, x in zip(self.cases, cols)])

    def applied(self, u):
        for c, v in zip(self.cases, np.asarray(u).tolist()):
            c.applied(v)

    def restrict(self, n: int) -> None:
        self.cases = self.cases[:n]
        self.n_cases = n

    @property
    def d_est(self):
        return np.array([float(c.d_est) for c in self.cases])


def _law(controllers, cm):
    """One object stepping every case of a group: the stacked law of a ``vectorised`` class
    (:func:`~flexarm_lib.controllers.stacked`, on the group's control model ``cm``), else the
    cases one by one."""
    if not type(controllers[0]).vectorised:
        return CaseByCase(controllers)
    return stacked(controllers, cm)


def _restrict(law, cm, n: int) -> None:
    if isinstance(law, CaseByCase):
        law.restrict(n)
    else:
        restrict(law, cm, n)


#: what numpy says when a law branches on an array (``if s > 0``) or hands one to ``math``
_NOT_ON_ARRAYS = ("truth value of an array", "only length-1 arrays", "only 0-dimensional arrays",
                  "only integer scalar arrays")


def _step(law, rows):
    """The stacked law on the rows of the state. A law declared ``vectorised`` that branches
    on an array (numpy's ambiguity error) is refused, naming the fix; any other error of the
    law is its own and propagates."""
    try:
        u = law.step(rows)
    except (TypeError, ValueError) as exc:
        if not any(m in str(exc) for m in _NOT_ON_ARRAYS):
            raise
        raise SweepError(f"{type(law).__name__} cannot run in a batch as declared: it says "
                         f"vectorised = True but its step does not work on arrays over cases "
                         f"({exc}); write its branches with flexarm_lib.controllers.switching / "
                         f"where, or declare vectorised = False (then each case steps alone)") from None
    u = np.asarray(u, dtype=float)
    if u.shape != (rows.shape[1],):
        raise SweepError(f"{type(law).__name__} cannot run in a batch: its step returned shape "
                         f"{u.shape} for {rows.shape[1]} cases")
    return u


def _expm_column(M, tau, col):
    """Column ``col`` of e^{M tau}."""
    return scipy.linalg.expm(M * tau)[:, col]


def sweep(scenario: str, delta, frequency_hz, amplitude: float | None = None,
          progress: bool | None = None, **overrides) -> BatchResult:
    """Run a named experiment over a grid of estimation periods and sine frequencies.

    The short form of :func:`run_batch` with the axes delta and frequency_hz: the disturbance
    is amplitude sin(2 pi f t).

    Parameters
    ----------
    scenario : str
        A scenario of ``data/scenarios.json`` ("fig3" ... "fig6").
    delta : sequence of float
        Estimation periods [s], 1e-5 .. 0.1.
    frequency_hz : sequence of float
        Disturbance frequencies [Hz], 0 .. 500.
    amplitude : float, optional
        [N m]; default the scenario's sine amplitude (0.5 N m if it has none).
    progress : bool or None
        Show a progress bar; None (default): in a notebook, for a sweep estimated above 2 s.
    **overrides
        Any scenario setting (``controller="SMC"``, ``taylor_order=2``, ``boundary=0.1``, ``k``,
        ``x0_q0``, ``t_final``, ``window`` ...). A ``disturbance`` must have one sine part (its
        frequency is the axis); for other disturbances use :func:`run_batch`.

    Returns
    -------
    BatchResult
        Axes ``delta`` and ``frequency_hz``; ``result["est_error_rms"]`` has shape
        (len(delta), len(frequency_hz)).

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> res = fl.sweep("fig5", delta=[1e-3, 4e-3], frequency_hz=[4.15], t_final=1.0, window=(0.5, 1.0))
    >>> res["est_error_rms"].shape
    (2, 1)
    >>> bool(res["est_error_rms"][1, 0] > res["est_error_rms"][0, 0])
    True
    """
    base = get_scenario(scenario, **overrides)
    sines = base.disturbance.sines
    if "disturbance" in overrides:
        if len(base.disturbance.parts) != 1 or len(sines) != 1:
            raise SweepError(f"sweep varies the frequency of a sine; this disturbance is "
                             f"{base.disturbance.describe()}: use run_batch with your own axes")
        dist = overrides.pop("disturbance")
    else:
        dist = {"kind": "sine", "amplitude": sines[0][0] if len(sines) == 1 else 0.5,
                "frequency_hz": 1.0}
    grid = {"delta": delta, "frequency_hz": frequency_hz}
    if amplitude is None:
        return run_batch(scenario, grid, progress=progress, disturbance=dist, **overrides)
    amplitude = finite_number("amplitude", amplitude, SweepError, unit="N m")
    return run_batch(scenario, {**grid, "amplitude": [amplitude]}, progress=progress,
                     disturbance=dist, **overrides).sel(amplitude=amplitude)
