"""Issue 22, item 1: the declared controller contract.

A controller written to :class:`flexarm_lib.DigitalController` alone (no SMC base) runs in
simulate, the batch, the explorer's update function, loop_matrix and the command line; every
class declares its settings once (machine-readable), with defaults from one module that the data
files agree with; constructors are keyword-only; a setting the chosen controller ignores is
refused, naming it.
"""
import ast
import dataclasses
import importlib
import inspect
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib import defaults
from flexarm_lib.__main__ import main
from flexarm_lib.simulator import zoh

ROOT = Path(__file__).resolve().parents[1]

#: a controller written to the Protocol only: u = -gain s, s = c . x (a linear law, so its
#: closed loop has a closed-form matrix); it does not subclass SMC
PROTOCOL_ONLY = '''
import dataclasses
import math

import flexarm_lib as fl


@dataclasses.dataclass(frozen=True)
class HoldSettings(fl.ControllerSettings):
    gain: float = fl.setting(3.0, kind="number", unit="N m", lo=0.0, doc="u = -gain s")
    delta: float = fl.setting(1e-3, kind="number", unit="s", positive=True, hi=1.0,
                              doc="sampling period")


@fl.register_controller
class Hold:
    name = "HOLD"
    Settings = HoldSettings
    memory = ("u",)
    vectorised = False

    def __init__(self, model, **settings):
        self.configure(model, HoldSettings(**settings))
        self.reset()

    def configure(self, model, settings):
        self.settings = settings
        self.delta = settings.delta
        self.surface = fl.SlidingSurface(0.8931)

    def reset(self):
        self.s = self.d_est = self.u = 0.0
        self.d_avg = math.nan

    def step(self, x):
        self.s = self.surface.value(x)
        self.u = -self.settings.gain * self.s
        return self.u

    def applied(self, u):
        self.u = u

    def describe(self):
        return f"HOLD: gain {self.settings.gain:g} N m"
'''


@pytest.fixture
def hold(tmp_path, monkeypatch):
    (tmp_path / "hold_controller.py").write_text(PROTOCOL_ONLY)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("hold_controller")
    yield module.Hold
    fl.CONTROLLERS.pop("HOLD", None)
    sys.modules.pop("hold_controller", None)


def _models():
    p = fl.load_parameters("table1_calibrated")
    return fl.arm_model(p, 3), fl.control_model(p)


def test_a_protocol_only_controller_runs_in_simulate(hold):
    plant, cm = _models()
    ctl = hold(cm, gain=3.0)
    assert not isinstance(ctl, fl.SMC) and isinstance(ctl, fl.DigitalController)
    assert all(hasattr(ctl, m) for m in fl.controllers.CONTRACT_MEMBERS)
    x0 = np.zeros(plant.n_states)
    x0[0] = 0.1
    r = fl.simulate(plant, ctl, 1.0, x0, fl.sine_disturbance(0.5, 4.15), substeps=1)
    # the law, recomputed from the recorded states (a second computation, not the object's)
    np.testing.assert_allclose(r.u_k, -3.0 * (r.x_k[:-1, :4] @ np.full(4, 0.8931)), rtol=1e-12)
    # the same states by an independent numpy loop: x+ = Phi x + Gamma u + exact disturbance
    free = fl.simulate(plant, hold(cm, gain=0.0), 1.0, x0, fl.sine_disturbance(0.5, 4.15), substeps=1)
    Phi, Gam = zoh(plant.A, plant.B, 1e-3)
    x = np.zeros(plant.n_states)                  # the response to the torques alone
    for u in r.u_k:
        x = Phi @ x + Gam * u
    np.testing.assert_allclose(r.x_k[-1], free.x_k[-1] + x, atol=1e-12)


def test_a_protocol_only_controller_runs_in_the_batch_and_rows_equal_single_runs(hold):
    res = fl.run_batch("fig5", {"gain": [1.0, 3.0], "delta": [1e-3, 2e-3]}, controller="HOLD",
                       t_final=1.0, window=(0.5, 1.0))
    for i, g in enumerate(res.gain):
        for j, d in enumerate(res.delta):
            r = fl.run_scenario("fig5", controller="HOLD", gain=float(g), delta=float(d),
                                t_final=1.0, substeps=1)
            mk = (r.t_k >= 0.5) & (r.t_k < 1.0)
            assert res["u_rms"][i, j] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)), rel=1e-12)
    assert res["u_rms"][0, 0] != pytest.approx(res["u_rms"][1, 0], rel=1e-3)


def test_a_protocol_only_controller_runs_in_the_explorer(hold):
    from flexarm_lib.widgets import DeltaFrequencyExplorer, explorer_run
    result, metrics = explorer_run(controller="HOLD", taylor_order=2, boundary=0.1)
    assert result.controller == "HOLD: gain 3 N m" and math.isfinite(metrics["u_rms"])
    ex = DeltaFrequencyExplorer()
    assert "HOLD" in ex.controls["controller"].options
    before = ex.n_updates
    ex.set(controller="HOLD")                        # the update function
    assert ex.error is None and ex.n_updates == before + 1
    # the title names what the controller declares (HOLD has no k and no boundary layer)
    assert ex.title.get_text().startswith("HOLD: δ = 1 ms\n")


def test_a_protocol_only_controller_runs_on_the_command_line(hold, capsys):
    assert main(["run", "fig5", "--import", "hold_controller", "--controller", "HOLD",
                 "--set", "t_final=1.0", "--set", "gain=2.0"]) == 0
    assert "HOLD: gain 2 N m" in capsys.readouterr().out


def test_a_protocol_only_controller_linearises_to_its_closed_form(hold):
    """loop_matrix reads only memory: for u = -gain c.x the period map is
    [[Phi - Gamma gain c, 0], [-gain c, 0]] on [x; u]."""
    plant, cm = _models()
    M = fl.loop_matrix(plant, hold(cm, gain=3.0))
    Phi, Gam = zoh(plant.A, plant.B, 1e-3)
    c = np.zeros(plant.n_states)
    c[:4] = 0.8931
    n = plant.n_states
    expected = np.zeros((n + 1, n + 1))
    expected[:n, :n] = Phi - 3.0 * np.outer(Gam, c)
    expected[n, :n] = -3.0 * c
    np.testing.assert_allclose(M, expected, atol=1e-6)


def test_a_setting_the_protocol_only_controller_ignores_is_refused(hold):
    with pytest.raises(fl.scenarios.UnknownScenarioSettingError, match="HOLD ignores.*'taylor_order'"):
        fl.run_scenario("fig5", controller="HOLD", taylor_order=2)
    with pytest.raises(fl.SweepError, match="'k' is an axis.*HOLD ignores it"):
        fl.run_batch("fig5", {"k": [0.3, 0.45]}, controller="HOLD", t_final=0.2, window=(0.1, 0.2))


# ------------------------------------------------------------------ declarations
def all_classes():
    return sorted(fl.CONTROLLERS.items())


@pytest.mark.parametrize("name, cls", all_classes())
def test_every_controller_declares_its_settings_machine_readably(name, cls):
    fields = fl.settings.setting_fields(cls.Settings)
    assert "delta" in [f.name for f in fields]
    for f in fields:
        meta = fl.settings.declared(f)
        assert meta["kind"] in ("number", "structure")
        assert meta["type"] in ("float", "int", "str", "surface")
        json.dumps(meta)                                  # plain data, for a compiler (issue 23)
    defaults_instance = cls.Settings()                    # the defaults are valid
    assert dataclasses.is_dataclass(defaults_instance)
    with pytest.raises(dataclasses.FrozenInstanceError):
        defaults_instance.delta = 2e-3
    sig = inspect.signature(cls)
    kinds = [p.kind for p in sig.parameters.values()]
    assert kinds[0] == inspect.Parameter.POSITIONAL_ONLY
    assert all(k == inspect.Parameter.KEYWORD_ONLY for k in kinds[1:])
    assert [p for p in sig.parameters][1:] == [f.name for f in fields]


@pytest.mark.parametrize("name, cls", all_classes())
def test_the_paper_constants_are_the_declared_defaults(name, cls):
    s = cls.Settings()
    assert (s.c, s.k, s.delta) == (defaults.C_GRADIENT, defaults.SWITCHING_GAIN, defaults.DELTA)


def test_the_data_files_agree_with_the_defaults_module():
    table1 = json.loads((ROOT / "data" / "table1.json").read_text())
    assert {k: v["value"] for k, v in table1["controller"].items()} == defaults.TABLE1_CONTROL
    calibrated = json.loads((ROOT / "data" / "table1_calibrated.json").read_text())
    if "controller" in calibrated:
        assert {k: v["value"] for k, v in calibrated["controller"].items()} == defaults.TABLE1_CONTROL
    scenarios = json.loads((ROOT / "data" / "scenarios.json").read_text())
    assert {k: v["value"] for k, v in scenarios["defaults"].items()} == defaults.SCENARIO_DEFAULTS
    assert fl.load_controller_settings("table1") == defaults.TABLE1_CONTROL


def test_no_paper_constant_is_a_literal_outside_the_defaults_module():
    """0.8931 and 0.45 appear as numbers in the code of the runners and controllers only
    through flexarm_lib.defaults (docstrings may quote them)."""
    lib = Path(fl.__file__).parent
    for module in ("controllers", "estimators", "scenarios", "batch", "simulator", "widgets",
                   "loop", "settings", "errorlaw"):
        tree = ast.parse((lib / f"{module}.py").read_text())
        literals = [n.lineno for n in ast.walk(tree)
                    if isinstance(n, ast.Constant) and n.value in (0.8931, 0.45)]
        assert not literals, f"{module}.py lines {literals}"


def test_constructors_are_keyword_only_after_the_model():
    _, cm = _models()
    with pytest.raises(fl.ControllerError, match="keyword-only"):
        fl.SMC(cm, 0.8931, 0.45, 0.05)
    with pytest.raises(fl.ControllerError, match="keyword-only"):
        fl.SMCDE(cm, 0.8931, 0.45, 0.05)
    # the same keywords mean the same thing in every class (issue 22: SMC's third positional
    # was the boundary, SMCDE's delta)
    for cls in (fl.SMC, fl.SMCDE, fl.SMCPE, fl.DOB, fl.ESO, fl.UDE):
        ctl = cls(cm, k=0.3, boundary=0.05, delta=2e-3)
        assert (ctl.k, ctl.boundary, ctl.delta) == (0.3, 0.05, 2e-3)


def test_a_setting_a_controller_does_not_declare_is_refused_naming_it():
    _, cm = _models()
    with pytest.raises(fl.IgnoredSettingError, match="SMC ignores.*'taylor_order'.*read by SMCDE"):
        fl.SMC(cm, taylor_order=2)
    with pytest.raises(fl.scenarios.UnknownScenarioSettingError, match="'taylor_order'"):
        fl.run_scenario("fig5", controller="SMC", taylor_order=3)
    with pytest.raises(fl.scenarios.UnknownScenarioSettingError, match="'estimator_bandwidth'"):
        fl.get_scenario("fig5", estimator_bandwidth=50.0)
    # the file's defaults a controller does not declare are not its settings (no refusal)
    assert not hasattr(fl.get_scenario("fig3"), "taylor_order")
    assert fl.get_scenario("fig3", controller="SMCDE").taylor_order == defaults.TAYLOR_ORDER


def test_the_issue_example_is_refused_naming_both_ignored_settings():
    """Issue 22: this returned four identical u_rms."""
    with pytest.raises(fl.batch.IgnoredBatchSettingError,
                       match="'taylor_order'.*'estimator_bandwidth'.*SMC ignores them"):
        fl.run_batch("fig5", {"taylor_order": [0, 3], "estimator_bandwidth": [50, 500]},
                     controller="SMC")
    with pytest.raises(fl.batch.IgnoredBatchSettingError, match="'taylor_order' is a fixed setting"):
        fl.run_batch("fig5", {"k": [0.3, 0.45]}, controller="SMC", taylor_order=2)


def test_a_fixed_setting_read_by_one_controller_of_the_axis_goes_to_it_only():
    fixed = fl.run_batch("fig5", {"controller": ["SMC", "DOB"]}, estimator_bandwidth=80.0,
                         t_final=1.0, window=(0.5, 1.0))
    dob = fl.run_scenario("fig5", controller="DOB", estimator_bandwidth=80.0, t_final=1.0, substeps=1)
    smc = fl.run_scenario("fig5", controller="SMC", t_final=1.0, substeps=1)
    for i, r in enumerate((smc, dob)):
        mk = (r.t_k >= 0.5) & (r.t_k < 1.0)
        assert fixed["u_rms"][i] == pytest.approx(np.sqrt(np.mean(r.u_k[mk] ** 2)), rel=1e-12)


def test_scenario_settings_are_the_controllers_declaration():
    sc = fl.get_scenario("fig5", controller="ESO", estimator_bandwidth=120.0)
    assert isinstance(sc.settings, fl.estimators.EstimatorSettings)
    assert sc.estimator_bandwidth == 120.0 and sc.settings.bandwidth == 120.0
    assert sc.setting_values == {"c": 0.8931, "k": 0.45, "boundary": 0.05, "delta": 1e-3,
                                 "estimator_bandwidth": 120.0}
    _, ctl, _, _ = sc.build()
    assert ctl.bandwidth == 120.0
    # a controller switch keeps what the new class declares, the file's defaults for the rest
    back = sc.replace(controller="SMCDE", k=0.3)
    assert (back.k, back.taylor_order, back.boundary) == (0.3, defaults.TAYLOR_ORDER, 0.05)
