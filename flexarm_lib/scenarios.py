"""The paper's experiments (Figs 3-6) as named scenarios, from ``data/scenarios.json``."""
from __future__ import annotations

import dataclasses
import json
import math
from functools import lru_cache

import numpy as np

from .controllers import SMC, SMCDE, ControllerError
from .disturbances import Disturbance, sine_disturbance, step_disturbance
from .models import arm_model, control_model
from .parameters import DATA_DIR, load_parameters
from .simulator import simulate

SCENARIO_FILE = DATA_DIR / "scenarios.json"


@lru_cache(maxsize=1)
def _raw() -> dict:
    return json.loads(SCENARIO_FILE.read_text())


def scenario_names() -> list[str]:
    return list(_raw()["scenarios"])


def disturbance_from_spec(spec) -> Disturbance:
    """{"kind": "sine", "amplitude", "frequency_hz"} / {"kind": "step", "amplitude", "t_start"},
    a list of those (summed), or None."""
    if spec is None:
        return Disturbance()
    if isinstance(spec, list):
        return sum((disturbance_from_spec(s) for s in spec), Disturbance())
    kind = spec.get("kind")
    if kind == "sine":
        return sine_disturbance(spec["amplitude"], spec["frequency_hz"], spec.get("phase", 0.0))
    if kind == "step":
        return step_disturbance(spec["amplitude"], spec.get("t_start", 0.0))
    raise ValueError(f"unknown disturbance kind {kind!r}; use 'sine' or 'step'")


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

    def build(self):
        """(plant, controller, x0, disturbance) ready for :func:`~flexarm_lib.simulator.simulate`."""
        params = load_parameters(self.parameters)
        plant = arm_model(params, self.plant_modes)
        cm = control_model(params)
        if self.controller == "SMC":
            ctl = SMC(cm, c=self.c, k=self.k, boundary=self.boundary, delta=self.delta)
        elif self.controller == "SMCDE":
            ctl = SMCDE(cm, c=self.c, k=self.k, boundary=self.boundary, delta=self.delta,
                        taylor_order=self.taylor_order, derivatives=self.derivatives)
        else:
            raise ControllerError(f"controller must be 'SMC' or 'SMCDE', got {self.controller!r}")
        x0 = np.zeros(plant.n_states)
        x0[0] = self.x0_q0
        return plant, ctl, x0, self.disturbance


def get_scenario(name: str, **overrides) -> Scenario:
    """The named scenario ("fig3" ... "fig6") with optional field overrides."""
    raw = _raw()
    if name not in raw["scenarios"]:
        raise KeyError(f"unknown scenario {name!r}; available: {', '.join(raw['scenarios'])}")
    spec = raw["scenarios"][name]
    d = {k: v["value"] for k, v in raw["defaults"].items()}
    d["window"] = tuple(d["window"])
    sc = Scenario(name=name, title=spec["title"], controller=spec["controller"],
                  disturbance=disturbance_from_spec(spec["disturbance"]), **d)
    if "disturbance" in overrides and not isinstance(overrides["disturbance"], Disturbance):
        overrides["disturbance"] = disturbance_from_spec(overrides["disturbance"])
    unknown = set(overrides) - {f.name for f in dataclasses.fields(Scenario)}
    if unknown:
        raise TypeError(f"unknown scenario setting(s) {sorted(unknown)}")
    return dataclasses.replace(sc, **overrides)


def run_scenario(name: str, substeps: int = 10, **overrides):
    """Simulate a named experiment; returns a :class:`~flexarm_lib.simulator.SimulationResult`."""
    sc = get_scenario(name, **overrides)
    plant, ctl, x0, dist = sc.build()
    return simulate(plant, ctl, sc.t_final, x0, dist, substeps=substeps)


def operating_points() -> dict[str, tuple[float, float]]:
    """The paper's SMCDE experiments as points (delta [s], disturbance frequency [Hz]):
    ``{"Fig. 5": (0.001, 4.15), "Fig. 6": (0.001, 10.0)}``, read from the scenarios."""
    points = {}
    for name in ("fig5", "fig6"):
        sc = get_scenario(name)
        points[f"Fig. {name[3:]}"] = (sc.delta, sc.disturbance.sines[0][1] / (2 * math.pi))
    return points
