"""The paper's experiments (Figs 3-6) as named scenarios, from ``data/scenarios.json``."""
from __future__ import annotations

import dataclasses
import json
import math
from functools import lru_cache

import numpy as np

from . import estimators as _estimators  # noqa: F401  (registers DOB, ESO, UDE)
from ._checks import finite_number, integer
from .controllers import CONTROLLERS, build_controller, declared_settings
from .disturbances import Disturbance, disturbance_from_spec
from .exceptions import FlexarmError, MissingAttributeError, UnknownNameError, UnknownSettingError
from .models import ArmModel, arm_model, control_model
from .parameters import DATA_DIR, load_parameters
from .sensors import SensorSpec, sensor_chain
from .settings import IgnoredSettingError, setting_fields, setting_names, settings_from, value_key
from .simulator import simulate

__all__ = ["SCENARIO_FILE", "GENERAL_FIELDS", "Scenario", "ScenarioError", "UnknownScenarioError",
           "UnknownScenarioSettingError", "MissingScenarioAttributeError", "scenario_names", "get_scenario",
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
    """A scenario setting that does not exist, or that the chosen controller does not declare
    (also a ``TypeError``)."""


class MissingScenarioAttributeError(ScenarioError, MissingAttributeError):
    """A field or setting a scenario does not have (also an ``AttributeError``)."""


def _models(parameters: str, plant_modes: int):
    """(plant, control model) of a parameter set, read from its file each time and built once
    per parameter values: the runs that use them share them (the batch runner groups its cases
    by them)."""
    return _models_of(load_parameters(parameters), plant_modes)


@lru_cache(maxsize=16)
def _models_of(params, plant_modes: int):
    return arm_model(params, plant_modes), control_model(params)


#: the fields of a scenario that are not a controller's settings
GENERAL_FIELDS = ("controller", "disturbance", "parameters", "plant_modes", "x0_q0", "t_final",
                  "window", "torque_limit", "plant", "sensors")


def _controller_class(name):
    if not isinstance(name, str) or name not in CONTROLLERS:
        raise ScenarioError(f"controller must be one of {', '.join(map(repr, CONTROLLERS))}, "
                            f"got {name!r}")
    return CONTROLLERS[name]


def _settings(cls, values: dict):
    """``cls.Settings`` from scenario names or field names; ScenarioError on a bad value,
    UnknownScenarioSettingError naming a setting the controller does not declare."""
    try:
        return settings_from(cls.Settings, values, cls.name, declared_settings())
    except IgnoredSettingError as exc:
        names = setting_names(cls.Settings)
        anywhere = set().union(*declared_settings().values())
        unknown = sorted(k for k in values if k not in names and k not in names.values()
                         and k not in anywhere)
        if unknown:
            raise UnknownScenarioSettingError(
                f"unknown scenario setting(s) {unknown}; the settings are "
                f"{', '.join(GENERAL_FIELDS)} and those of {cls.name}: "
                f"{', '.join(names)}") from None
        raise UnknownScenarioSettingError(
            f"{exc}; the general settings are {', '.join(GENERAL_FIELDS)}") from None
    except FlexarmError as exc:
        raise ScenarioError(str(exc)) from None


def _file_settings(cls) -> dict:
    """The defaults of ``data/scenarios.json`` that ``cls`` declares (by scenario name)."""
    names = setting_names(cls.Settings)
    return {k: v["value"] for k, v in _raw()["defaults"].items() if k in names}


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One experiment: its general fields and the chosen controller's declared settings.

    ``settings`` is an instance of ``CONTROLLERS[controller].Settings`` (validated there, once);
    its fields read as attributes of the scenario (``sc.k``, ``sc.delta``, ``sc.taylor_order``
    for an SMCDE; ``sc.estimator_bandwidth`` for DOB, ESO, UDE). Change fields with
    :meth:`replace` or the keyword arguments of :func:`run_scenario`: a setting the chosen
    controller does not declare is refused, naming it. ``plant``, when given, is the simulated
    arm (e.g. a :func:`~flexarm_lib.models.perturbed_model`) in place of ``arm_model(parameters,
    plant_modes)``; the controller is still designed on ``control_model(parameters)``.
    ``sensors``, when given, is what the controller sees (:meth:`sensor_chain`); None: the exact
    states.
    """

    name: str
    title: str
    controller: str
    disturbance: Disturbance
    parameters: str
    plant_modes: int
    x0_q0: float
    t_final: float
    window: tuple
    torque_limit: float | None = None
    settings: object = None
    plant: ArmModel | None = None
    sensors: SensorSpec | None = None

    def __post_init__(self):
        num = lambda name, **kw: object.__setattr__(
            self, name, finite_number(name, getattr(self, name), ScenarioError, **kw))
        num("x0_q0", lo=-math.pi, hi=math.pi, unit="rad")
        num("t_final", positive=True, unit="s")
        if self.torque_limit is not None:
            num("torque_limit", positive=True, unit="N m")
        object.__setattr__(self, "plant_modes", integer("plant_modes", self.plant_modes, 1, 50,
                                                        ScenarioError))
        try:
            t0, t1 = (finite_number("window", v, ScenarioError) for v in self.window)
        except (TypeError, ValueError):
            raise ScenarioError(f"window must be two times (t0, t1) in s, got {self.window!r}") from None
        if not 0 <= t0 < t1:
            raise ScenarioError(f"window must satisfy 0 <= t0 < t1, got {self.window!r}")
        object.__setattr__(self, "window", (t0, t1))
        if self.plant is not None and not isinstance(self.plant, ArmModel):
            raise ScenarioError(f"plant must be an ArmModel (e.g. perturbed_model(arm_model(...), "
                                f"omega1=0.9)) or None (the arm_model of parameters and "
                                f"plant_modes), got {self.plant!r}")
        if self.sensors is not None and not isinstance(self.sensors, SensorSpec):
            raise ScenarioError(f"sensors must be a SensorSpec (e.g. SensorSpec.rig()) or None "
                                f"(the exact states), got {self.sensors!r}")
        cls = _controller_class(self.controller)
        if self.settings is None or isinstance(self.settings, dict):
            object.__setattr__(self, "settings", _settings(cls, self.settings or {}))
        elif type(self.settings) is not cls.Settings:
            raise ScenarioError(f"settings must be a {cls.Settings.__name__} (the settings of "
                                f"{cls.name}), got {type(self.settings).__name__}")
        if self.settings.delta > self.t_final:
            raise ScenarioError(f"delta must be <= t_final = {self.t_final:g} s (the run must hold a "
                                f"whole period), got {self.settings.delta:g} s")

    def __getattr__(self, name: str):
        settings = self.__dict__.get("settings")
        if settings is not None and not name.startswith("__"):
            fields = setting_names(type(settings))
            if name in fields:
                return getattr(settings, fields[name])
        raise MissingScenarioAttributeError(
            f"a {self.__dict__.get('controller', '')} scenario has no field or setting {name!r}")

    @property
    def setting_values(self) -> dict:
        """The controller's settings by their scenario names (``estimator_bandwidth``)."""
        return {n: getattr(self.settings, f) for n, f in setting_names(type(self.settings)).items()}

    @property
    def model_key(self) -> tuple:
        """What fixes the plant and the control model: (parameters, plant_modes), or, for a
        given ``plant``, (parameters, the plant by value); runs with equal keys share them."""
        if self.plant is None:
            return (self.parameters, self.plant_modes)
        return (self.parameters, value_key(self.plant))

    def replace(self, **changes) -> "Scenario":
        """A copy with general fields and controller settings changed. A new ``controller``
        keeps the settings it declares, and takes the scenarios file's defaults (then its
        class's) for the others; a setting it does not declare is refused, naming it."""
        general = {k: v for k, v in changes.items() if k in GENERAL_FIELDS}
        rest = {k: v for k, v in changes.items() if k not in GENERAL_FIELDS}
        for key in ("name", "title"):
            if key in rest:
                general[key] = rest.pop(key)
        if "disturbance" in general and not isinstance(general["disturbance"], Disturbance):
            general["disturbance"] = disturbance_from_spec(general["disturbance"])
        cls = _controller_class(general.get("controller", self.controller))
        if cls is CONTROLLERS.get(self.controller) and not rest and "controller" not in general:
            return dataclasses.replace(self, **general)
        old = {f.name: getattr(self.settings, f.name) for f in setting_fields(self.settings)}
        if cls.name == self.controller:
            values = old
        else:
            fields = {f.name for f in setting_fields(cls.Settings)}
            values = {**_file_settings(cls), **{k: v for k, v in old.items() if k in fields}}
        settings = _settings(cls, {**values, **rest})
        return dataclasses.replace(self, **general, settings=settings)

    def sensor_chain(self):
        """The measurement of this scenario's controller: None for the exact states, else
        the chain of ``sensors`` (its ``velocity``: a :class:`~flexarm_lib.sensors.RigObserver`
        for "rig", a :class:`~flexarm_lib.sensors.SensorChain` otherwise), a new one per call,
        as :func:`~flexarm_lib.sensors.simulate_with_sensors` builds it."""
        if self.sensors is None:
            return None
        plant, cm = _models(self.parameters, self.plant_modes)
        plant = plant if self.plant is None else self.plant
        return sensor_chain(plant, cm, self.sensors, self.settings.delta)

    def build(self):
        """(plant, controller, x0, disturbance) ready for :func:`~flexarm_lib.simulator.simulate`."""
        plant, cm = _models(self.parameters, self.plant_modes)
        if self.plant is not None:           # a given plant (a perturbed arm), the design's cm
            plant = self.plant
        ctl = build_controller(CONTROLLERS[self.controller], cm, self.settings)
        x0 = np.zeros(plant.n_states)
        x0[0] = self.x0_q0
        return plant, ctl, x0, self.disturbance


def get_scenario(name: str, **overrides) -> Scenario:
    """The named scenario ("fig3" ... "fig6") with optional overrides of its general fields
    and of the chosen controller's settings (a setting it does not declare is refused)."""
    raw = _raw()
    if not isinstance(name, str) or name not in raw["scenarios"]:
        raise UnknownScenarioError(f"unknown scenario {name!r}; available: {', '.join(raw['scenarios'])}")
    spec = raw["scenarios"][name]
    try:
        d = {k: v["value"] for k, v in raw["defaults"].items() if k in GENERAL_FIELDS}
        d["window"] = tuple(d["window"])
        cls = _controller_class(spec["controller"])
        sc = Scenario(name=name, title=spec["title"], controller=spec["controller"],
                      disturbance=disturbance_from_spec(spec["disturbance"]),
                      settings=_file_settings(cls), **d)
    except (KeyError, TypeError) as exc:       # a damaged file, not the caller's input
        raise ScenarioError(f"the scenarios file {SCENARIO_FILE}: scenario {name!r} or its "
                            f"defaults are incomplete ({type(exc).__name__}: {exc})") from None
    return sc.replace(**overrides)


def run_scenario(name: str, substeps: int = 10, on_divergence: str = "raise", **overrides):
    """Simulate a named experiment; returns a :class:`~flexarm_lib.simulator.SimulationResult`.

    ``substeps`` and ``on_divergence`` are those of :func:`~flexarm_lib.simulator.simulate`;
    ``overrides`` are fields and controller settings of the scenario (:meth:`Scenario.replace`).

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
                    torque_limit=sc.torque_limit, on_divergence=on_divergence,
                    measure=sc.sensor_chain())


def operating_points() -> dict[str, tuple[float, float]]:
    """The paper's SMCDE experiments as points (delta [s], disturbance frequency [Hz]):
    ``{"Fig. 5": (0.001, 4.15), "Fig. 6": (0.001, 10.0)}``, read from the scenarios."""
    points = {}
    for name in ("fig5", "fig6"):
        sc = get_scenario(name)
        points[f"Fig. {name[3:]}"] = (sc.delta, sc.disturbance.sines[0][1] / (2 * math.pi))
    return points
