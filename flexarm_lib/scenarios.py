"""The paper's experiments (Figs 3-6) as named scenarios, from ``data/scenarios.json``."""
from __future__ import annotations

import dataclasses
import json
import math
from functools import lru_cache

import numpy as np

from . import estimators as _estimators  # noqa: F401  (registers DOB, ESO, UDE)
from ._checks import finite_number, integer
from .controllers import CONTROLLERS, SlidingSurface
from .disturbances import Disturbance, disturbance_from_spec
from .exceptions import FlexarmError, UnknownNameError, UnknownSettingError
from .models import arm_model, control_model
from .parameters import DATA_DIR, load_parameters
from .simulator import simulate

__all__ = ["SCENARIO_FILE", "Scenario", "ScenarioError", "UnknownScenarioError",
           "UnknownScenarioSettingError", "scenario_names", "get_scenario",
           "run_scenario", "operating_points", "disturbance_from_spec"]

SCENARIO_FILE = DATA_DIR / "scenarios.json"


@lru_cache(maxsize=1)
def _raw() -> dict:
    """The scenarios file, or a ScenarioError naming it and saying what is wrong (missing,
    empty, truncated, or without its 'defaults' and 'scenarios' objects)."""
    path = SCENARIO_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"the scenarios file {path} is missing (it ships with the "
                            f"toolbox: restore it, e.g. git checkout {path.name})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"the scenarios file {path} cannot be read ({exc})") from None
    if not text.strip():
        raise ScenarioError(f"the scenarios file {path} is empty (restore it, e.g. git checkout)")
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"the scenarios file {path} is not valid JSON (truncated?): {exc}") from None
    if not (isinstance(raw, dict) and isinstance(raw.get("scenarios"), dict)
            and isinstance(raw.get("defaults"), dict) and raw["scenarios"]):
        raise ScenarioError(f"the scenarios file {path} must hold a 'defaults' object and a "
                            f"non-empty 'scenarios' object")
    return raw


def scenario_names() -> list[str]:
    return list(_raw()["scenarios"])


class ScenarioError(FlexarmError):
    """A scenario setting outside its allowed range."""


class UnknownScenarioError(ScenarioError, UnknownNameError):
    """A scenario name not in ``data/scenarios.json`` (also a ``KeyError``)."""


class UnknownScenarioSettingError(ScenarioError, UnknownSettingError):
    """A scenario setting that does not exist (also a ``TypeError``)."""


def _models(parameters: str, plant_modes: int):
    """(plant, control model) of a parameter set, read from its file each time and built once
    per parameter values: the runs that use them share them (the batch runner groups its cases
    by them)."""
    return _models_of(load_parameters(parameters), plant_modes)


@lru_cache(maxsize=16)
def _models_of(params, plant_modes: int):
    return arm_model(params, plant_modes), control_model(params)


@dataclasses.dataclass(frozen=True)
class Scenario:
    """Every setting of one experiment. Override any field with ``dataclasses.replace`` or the
    keyword arguments of :func:`run_scenario`."""

    name: str
    title: str
    controller: str
    disturbance: Disturbance
    parameters: str
    plant_modes: int
    x0_q0: float
    t_final: float
    boundary: float | None
    k: float
    c: float | tuple
    delta: float
    taylor_order: int
    window: tuple
    derivatives: str = "polynomial"
    jump_threshold: float | None = None
    torque_limit: float | None = None
    estimator_bandwidth: float | None = None

    def __post_init__(self):
        num = lambda name, **kw: object.__setattr__(
            self, name, finite_number(name, getattr(self, name), ScenarioError, **kw))
        num("x0_q0", lo=-math.pi, hi=math.pi, unit="rad")
        num("t_final", positive=True, unit="s")
        num("k", nonnegative=True, unit="N m")
        num("delta", positive=True, unit="s")
        if self.delta > self.t_final:
            raise ScenarioError(f"delta must be <= t_final = {self.t_final:g} s (the run must hold a "
                                f"whole period), got {self.delta:g} s")
        if self.boundary is not None:
            num("boundary", positive=True)
        if self.jump_threshold is not None:
            num("jump_threshold", positive=True, unit="N m")
        if self.torque_limit is not None:
            num("torque_limit", positive=True, unit="N m")
        if self.estimator_bandwidth is not None:
            num("estimator_bandwidth", positive=True, unit="rad/s")
        if not isinstance(self.c, SlidingSurface):
            try:
                surface = SlidingSurface(self.c)
            except FlexarmError as exc:
                raise ScenarioError(str(exc)) from None
            object.__setattr__(self, "c", surface.c[0] if np.ndim(self.c) == 0 else surface.c)
        object.__setattr__(self, "taylor_order", integer("taylor_order", self.taylor_order, 0, 3,
                                                         ScenarioError))
        object.__setattr__(self, "plant_modes", integer("plant_modes", self.plant_modes, 1, 50,
                                                        ScenarioError))
        try:
            t0, t1 = (finite_number("window", v, ScenarioError) for v in self.window)
        except (TypeError, ValueError):
            raise ScenarioError(f"window must be two times (t0, t1) in s, got {self.window!r}") from None
        if not 0 <= t0 < t1:
            raise ScenarioError(f"window must satisfy 0 <= t0 < t1, got {self.window!r}")
        object.__setattr__(self, "window", (t0, t1))
        if self.controller not in CONTROLLERS:
            raise ScenarioError(f"controller must be one of {', '.join(map(repr, CONTROLLERS))}, "
                                f"got {self.controller!r}")
        if self.derivatives not in ("polynomial", "backward"):
            raise ScenarioError(f"derivatives must be 'polynomial' or 'backward', got {self.derivatives!r}")

    def build(self):
        """(plant, controller, x0, disturbance) ready for :func:`~flexarm_lib.simulator.simulate`."""
        plant, cm = _models(self.parameters, self.plant_modes)
        ctl = CONTROLLERS[self.controller].from_scenario(cm, self)
        x0 = np.zeros(plant.n_states)
        x0[0] = self.x0_q0
        return plant, ctl, x0, self.disturbance


def get_scenario(name: str, **overrides) -> Scenario:
    """The named scenario ("fig3" ... "fig6") with optional field overrides."""
    raw = _raw()
    if name not in raw["scenarios"]:
        raise UnknownScenarioError(f"unknown scenario {name!r}; available: {', '.join(raw['scenarios'])}")
    spec = raw["scenarios"][name]
    try:
        d = {k: v["value"] for k, v in raw["defaults"].items()}
        d["window"] = tuple(d["window"])
        sc = Scenario(name=name, title=spec["title"], controller=spec["controller"],
                      disturbance=disturbance_from_spec(spec["disturbance"]), **d)
    except (KeyError, TypeError) as exc:       # a damaged file, not the caller's input
        raise ScenarioError(f"the scenarios file {SCENARIO_FILE}: scenario {name!r} or its "
                            f"defaults are incomplete ({type(exc).__name__}: {exc})") from None
    if "disturbance" in overrides and not isinstance(overrides["disturbance"], Disturbance):
        overrides["disturbance"] = disturbance_from_spec(overrides["disturbance"])
    unknown = set(overrides) - {f.name for f in dataclasses.fields(Scenario)}
    if unknown:
        raise UnknownScenarioSettingError(
            f"unknown scenario setting(s) {sorted(unknown)}; the settings are "
            f"{', '.join(f.name for f in dataclasses.fields(Scenario) if f.name not in ('name', 'title'))}")
    return dataclasses.replace(sc, **overrides)


def run_scenario(name: str, substeps: int = 10, **overrides):
    """Simulate a named experiment; returns a :class:`~flexarm_lib.simulator.SimulationResult`.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> r = fl.run_scenario("fig5")                # Fig. 5: SMCDE against 0.5 sin(2 pi 4.15 t) N m
    >>> m = r.metrics(window=(3.0, 5.0))
    >>> round(1e3 * m["vibration_rms"], 3), round(m["est_error_rms"], 4)    # [mm], [N m]
    (1.108, 0.0027)
    """
    sc = get_scenario(name, **overrides)
    plant, ctl, x0, dist = sc.build()
    return simulate(plant, ctl, sc.t_final, x0, dist, substeps=substeps,
                    torque_limit=sc.torque_limit)


def operating_points() -> dict[str, tuple[float, float]]:
    """The paper's SMCDE experiments as points (delta [s], disturbance frequency [Hz]):
    ``{"Fig. 5": (0.001, 4.15), "Fig. 6": (0.001, 10.0)}``, read from the scenarios."""
    points = {}
    for name in ("fig5", "fig6"):
        sc = get_scenario(name)
        points[f"Fig. {name[3:]}"] = (sc.delta, sc.disturbance.sines[0][1] / (2 * math.pi))
    return points
