"""What students and lecturers actually type: every input below used to get through, crash deep
inside numpy/scipy, or overwrite shipped data. Each now gets a named error (a FlexarmError that
names the parameter and its range), a flag, or a refusal before anything is allocated."""
import dataclasses
import json
import math
import time

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.__main__ import main
from flexarm_lib.progress import Progress, in_notebook


@pytest.fixture(scope="module")
def cm():
    return fl.control_model(fl.load_parameters("table1_calibrated"))


# ------------------------------------------------------------------ inputs that got through
def test_every_library_error_is_a_flexarm_error_and_a_value_error():
    for cls in (fl.ParameterError, fl.ControllerError, fl.DisturbanceError, fl.SimulationError,
                fl.SweepError, fl.SensorError, fl.SizeError):
        assert issubclass(cls, fl.FlexarmError) and issubclass(cls, ValueError)


@pytest.mark.parametrize("order", [-1, 4, 7, 1.0, "1", True])
def test_taylor_order_out_of_range(cm, order):
    with pytest.raises(fl.ControllerError, match=r"'taylor_order' must be an integer in 0\.\.3"):
        fl.SMCDE(cm, taylor_order=order)


def test_sweep_taylor_order_names_the_value_given():
    with pytest.raises(fl.FlexarmError, match=r"taylor_order.*got 7"):
        fl.sweep("fig5", [1e-3], [4.15], taylor_order=7)


@pytest.mark.parametrize("call, name", [
    (lambda cm: fl.SMC(cm, k="0.45"), "'k' must be a number"),
    (lambda cm: fl.SMCDE(cm, delta="0.001"), "'delta' must be a number"),
    (lambda cm: fl.SMC(cm, boundary="0.05"), "'boundary' must be a number"),
    (lambda cm: fl.sine_disturbance("0.5", 4.15), "must be a number"),
])
def test_strings_for_numbers_are_refused(cm, call, name):
    with pytest.raises(fl.FlexarmError, match=name):
        call(cm)


def test_controller_without_a_model():
    with pytest.raises(fl.ControllerError, match="model must be the control model"):
        fl.SMC(None)


def test_simulate_without_a_controller(cm):
    with pytest.raises(fl.SimulationError, match="controller must be a digital controller"):
        fl.simulate(fl.arm_model(fl.load_parameters("table1_calibrated"), 1), None, 1.0)


def test_a_controller_with_only_some_of_the_contract_is_told_what_it_lacks():
    class Partial:                                    # delta, reset and step only
        delta = 1e-3
        def reset(self):
            pass
        def step(self, x):
            return 0.0
    plant = fl.arm_model(fl.load_parameters("table1_calibrated"), 1)
    with pytest.raises(fl.SimulationError, match="lacks surface, s, d_est, d_avg, applied, describe"):
        fl.simulate(plant, Partial(), 0.1)
    assert isinstance(fl.SMCDE(fl.control_model(fl.load_parameters("table1_calibrated"))),
                      fl.controllers.DigitalController)
    # the names simulate reports are exactly the members of the protocol's run part, and the
    # whole contract's names are exactly DigitalController's (its own and the run part's)
    from flexarm_lib.controllers import CONTRACT_MEMBERS, CONTROLLER_MEMBERS, DigitalController, SampledController

    def declared(proto):
        return set(proto.__annotations__) | {
            n for n, v in vars(proto).items() if callable(v) and not n.startswith("_")}
    assert set(CONTROLLER_MEMBERS) == declared(SampledController)
    assert set(CONTRACT_MEMBERS) == declared(DigitalController) | declared(SampledController)


def test_torque_limit_as_a_string(cm):
    plant = fl.arm_model(fl.load_parameters("table1_calibrated"), 1)
    with pytest.raises(fl.SimulationError, match="'torque_limit' must be a number"):
        fl.simulate(plant, fl.SMC(cm), 0.1, torque_limit="1")


def test_sweep_amplitude_and_nan_start():
    with pytest.raises(fl.SweepError, match="'amplitude' must be a number"):
        fl.sweep("fig5", [1e-3], [4.15], amplitude="abc")
    with pytest.raises(fl.FlexarmError, match="'x0_q0' must be finite"):
        fl.sweep("fig5", [1e-3], [4.15], x0_q0=math.nan)


def test_scenario_sine_without_amplitude():
    with pytest.raises(fl.DisturbanceError, match="needs 'amplitude'"):
        fl.run_scenario("fig5", disturbance={"kind": "sine", "frequency_hz": 4.0})
    with pytest.raises(fl.DisturbanceError, match="unknown disturbance kind"):
        fl.run_scenario("fig5", disturbance={"kind": "chirp"})


def test_design_surface_with_poles_too_fast(cm):
    with pytest.raises(fl.ControllerError, match=r"poles must be slower than .* rad/s"):
        fl.design_surface(cm, [-1e6, -2e6, -3e6])


@pytest.mark.parametrize("kwargs, phrase", [
    (dict(amplitude=0.5, omega=26.0, delta=-1e-3), "'delta' must be > 0 s"),
    (dict(amplitude=0.5, omega=-26.0, delta=1e-3), "'omega' must be >= 0 rad/s"),
    (dict(amplitude="0.5", omega=26.0, delta=1e-3), "'amplitude' must be a number"),
])
def test_error_law_refuses_nonsense(kwargs, phrase):
    with pytest.raises(fl.FlexarmError, match=phrase):
        fl.estimation_error_law(**kwargs)


def test_load_parameters_on_a_directory_and_binary(tmp_path):
    with pytest.raises(fl.ParameterError, match="is a directory"):
        fl.load_parameters(tmp_path)
    binary = tmp_path / "x.json"
    binary.write_bytes(b"\xff\xfe\x00\x81 not text")
    with pytest.raises(fl.ParameterError, match="not a UTF-8 text file"):
        fl.load_parameters(binary)
    with pytest.raises(fl.ParameterError, match="a name under data/ or a path"):
        fl.load_parameters(42)


def test_controller_settings_missing_value(tmp_path):
    raw = json.loads((fl.parameters.DATA_DIR / "table1.json").read_text())
    raw["controller"]["k"] = {"unit": "N m"}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(raw))
    with pytest.raises(fl.ParameterError, match="controller field 'k' must be an object with 'value'"):
        fl.load_controller_settings(path)


# ------------------------------------------------------------------ plausible parameter sets
@pytest.mark.parametrize("changes, field, hint", [
    (dict(thickness=1.0, width=30.0), "thickness", "millimetres? 1 millimetres = 0.001 m"),
    (dict(width=30.0), "width", "millimetres? 30 millimetres = 0.03 m"),
    (dict(youngs_modulus=194.6), "youngs_modulus", "GPa? 194.6 GPa = 1.946e+11 Pa"),
])
def test_unit_slips_are_refused_with_the_likely_unit(printed, changes, field, hint):
    """Millimetre numbers for metres gave omega_1 = 2.6e7 rad/s, a GPa number for Pa 0.0008 rad/s."""
    with pytest.raises(fl.ParameterError, match="outside the range of a laboratory arm") as err:
        dataclasses.replace(printed, **changes)
    message = str(err.value)
    assert f"'{field}'" in message and hint in message
    assert "check_plausibility=False" in message


def test_an_unusual_arm_is_accepted_on_purpose(printed):
    odd = dataclasses.replace(printed, thickness=0.08, width=0.3, check_plausibility=False)
    assert odd.thickness == 0.08
    assert fl.hub_beam_modes(odd, 1).omega[0] > fl.hub_beam_modes(printed, 1).omega[0]


def test_plausibility_override_in_the_file(tmp_path):
    raw = json.loads((fl.parameters.DATA_DIR / "table1.json").read_text())
    raw["parameters"]["length"]["value"] = 12.0
    path = tmp_path / "long.json"
    path.write_text(json.dumps(raw))
    with pytest.raises(fl.ParameterError, match="'length'"):
        fl.load_parameters(path)
    raw["check_plausibility"] = False
    path.write_text(json.dumps(raw))
    assert fl.load_parameters(path).length == 12.0


def test_shipped_sets_are_plausible():
    for name in fl.available_parameter_sets():
        assert fl.load_parameters(name).check_plausibility


# ------------------------------------------------------------------ size and time guards
def test_a_run_too_large_is_refused_before_it_allocates():
    t = time.perf_counter()
    with pytest.raises(fl.SizeError, match=r"shorten t_final.*substeps") as err:
        fl.run_scenario("fig5", t_final=2000)
    assert time.perf_counter() - t < 2.0, "refused at once, not after trying"
    assert "GB" in str(err.value) and "FLEXARM_MEMORY_LIMIT_GB" in str(err.value)
    # the same run with a coarser output grid fits the budget's arithmetic (not run here)
    assert 8.0 * 2e6 * 2 * (3 * 8 + 8) < 1e9 * 1.1


def test_a_sweep_too_large_is_refused_before_it_allocates():
    grid = np.logspace(-4, -2, 10_000)
    t = time.perf_counter()
    with pytest.raises(fl.SizeError, match="fewer values per axis"):
        fl.sweep("fig5", grid, np.linspace(1, 40, 10_000), t_final=0.5, window=(0.25, 0.5))
    assert time.perf_counter() - t < 2.0


def test_the_memory_budget_is_configurable(monkeypatch):
    monkeypatch.setenv("FLEXARM_MEMORY_LIMIT_GB", "0.001")
    with pytest.raises(fl.SizeError):
        fl.run_scenario("fig5", t_final=1.0)
    monkeypatch.setenv("FLEXARM_MEMORY_LIMIT_GB", "lots")
    with pytest.raises(fl.SizeError, match="number of gigabytes"):
        fl.run_scenario("fig5", t_final=1.0)


def test_progress_shows_only_when_asked_or_in_a_notebook():
    assert not in_notebook()                        # pytest is no kernel: no bar in tests
    with Progress(10, "x", show=None, estimate_s=100.0) as p:
        assert p.bar is None
        p.update(5)
    with Progress(10, "x", show=True) as p:
        p.update(4)
        assert p.bar.value == 4
    assert p.bar.value == 10 and p.bar.bar_style == "success"


# ------------------------------------------------------------------ validity flags
def test_aliased_flag_above_nyquist():
    below = fl.run_scenario("fig5", t_final=0.5, delta=0.01, window=(0.25, 0.5),
                            disturbance={"kind": "sine", "amplitude": 0.5, "frequency_hz": 40.0})
    above = fl.run_scenario("fig5", t_final=0.5, delta=0.02, window=(0.25, 0.5),
                            disturbance={"kind": "sine", "amplitude": 0.5, "frequency_hz": 30.0})
    assert below.metrics()["aliased"] == 0.0          # 40 Hz < 1/(2 * 10 ms) = 50 Hz
    assert above.metrics()["aliased"] == 1.0          # 30 Hz > 1/(2 * 20 ms) = 25 Hz
    assert "Nyquist" in fl.metrics.validity_warnings(above.metrics())[0]


def test_beyond_small_deflection_flag():
    huge = fl.run_scenario("fig4", t_final=1.0, window=(0.5, 1.0), k=0.0,
                           disturbance={"kind": "sine", "amplitude": 10.0, "frequency_hz": 4.15})
    m = huge.metrics()
    assert np.max(np.abs(huge.vibration)) > 0.1 * huge.length
    assert m["beyond_small_deflection"] == 1.0
    assert fl.run_scenario("fig5", t_final=0.5).metrics()["beyond_small_deflection"] == 0.0


# ------------------------------------------------------------------ commands
def test_calibrate_never_overwrites_shipped_data_by_default(tmp_path, monkeypatch):
    shipped = fl.parameters.DATA_DIR / "table1_calibrated.json"
    before = shipped.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert main(["calibrate", "--omega1", "30"]) == 0
    assert shipped.read_bytes() == before
    written = tmp_path / "out" / "table1_calibrated.json"
    assert fl.load_parameters(written).omega1 == 30.0
    # a calibrated source is not calibrated twice in its name
    assert main(["calibrate", "--source", "table1_calibrated"]) == 0
    assert not (tmp_path / "out" / "table1_calibrated_calibrated.json").exists()


def test_calibrate_refuses_to_replace_another_shipped_set(capsys):
    target = fl.parameters.DATA_DIR / "table1.json"
    before = target.read_bytes()
    assert main(["calibrate", "--out", str(target)]) == 2
    assert "add --force" in capsys.readouterr().err
    assert target.read_bytes() == before


@pytest.mark.parametrize("argv, phrase", [
    (["reproduce", "--out", ""], "empty string"),
    (["calibrate", "--out", ""], "empty string"),
    (["calibrate", "--out", "missing-folder/x.json"], "does not exist"),
    (["reproduce", "--out", "/proc/flexarm-test"], "cannot write"),
    (["calibrate", "--out", "/proc/flexarm-test.json"], "cannot write"),
])
def test_bad_out_is_one_line_and_exit_2(argv, phrase, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert phrase in err and err.count("\n") == 1 and "Traceback" not in err


def test_reproduce_out_on_a_file(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for out in (f, f / "sub"):
        assert main(["reproduce", "--out", str(out)]) == 2
        assert "is a file, not a folder" in capsys.readouterr().err


def test_cached_models_cannot_be_corrupted():
    """Issue 24 item 2: the scenarios' cache hands every run the same plant; an in-place change
    of its arrays must be refused, and later runs must give what they gave before."""
    before = fl.run_scenario("fig5", t_final=1.0).metrics(window=(0.5, 1.0))["vibration_rms"]
    plant, ctl, _, _ = fl.get_scenario("fig5").build()
    for name in ("A", "B", "C", "omega", "zeta", "slope_at_hub", "tip_deflection"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(plant, name)[0] *= 4
    with pytest.raises(ValueError, match="read-only"):
        plant.A[3, 2] *= 4
    with pytest.raises(ValueError, match="read-only"):
        ctl.model.B[1, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        plant.modes.coefficients[0, 0] = 0.0
    after = fl.run_scenario("fig5", t_final=1.0).metrics(window=(0.5, 1.0))["vibration_rms"]
    assert after == before
    # a copy is the way to experiment, and it is writable
    A = plant.A.copy()
    A[3, 2] *= 4
    assert A[3, 2] == 4 * plant.A[3, 2]


def _peak_bytes(call):
    """Peak memory traced while ``call`` runs (numpy reports its buffers to tracemalloc)."""
    import tracemalloc
    tracemalloc.start()
    try:
        call()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return peak


def test_a_huge_batch_is_refused_before_it_converts_its_axes():
    """Issue 24 item 5: a 5e7-case batch was refused only after 100 s and 2.9 GB (the axes were
    converted case by case first). The estimate now comes from the axes' lengths: a view of
    5e7 values (no memory of its own) is refused with almost nothing allocated."""
    k = np.broadcast_to(0.45, (50_000_000,))
    def call():
        with pytest.raises(fl.SizeError, match="50000000 cases"):
            fl.run_batch("fig5", {"k": k}, t_final=0.5, window=(0.25, 0.5))
    assert _peak_bytes(call) < 20e6


def test_the_error_law_on_a_huge_grid_is_refused_before_it_allocates():
    omega = np.broadcast_to(26.0, (50_000_000,))       # peaked at 7.2 GB
    def call():
        with pytest.raises(fl.SizeError, match="error law on 50000000 points"):
            fl.estimation_error_law(0.5, omega, 1e-3)
    assert _peak_bytes(call) < 20e6
    # a small grid still runs and agrees with the closed form of the hold error (A x)^2/24
    x = 26.0 * 1e-3
    hold = fl.estimation_error_law(0.5, np.array([26.0]), 1e-3)["hold"][0]
    assert hold == pytest.approx(0.5 * x / math.sqrt(24), rel=1e-3)


@pytest.mark.parametrize("raw", ["nan", "inf", "0", "-1", "", "lots"])
def test_a_memory_budget_that_is_not_a_positive_number_is_refused(raw, monkeypatch):
    """NaN (and inf) switched every size check off: needed > nan is always False."""
    monkeypatch.setenv("FLEXARM_MEMORY_LIMIT_GB", raw)
    with pytest.raises(fl.SizeError, match="FLEXARM_MEMORY_LIMIT_GB must be a positive"):
        fl.run_scenario("fig5", t_final=0.1)


def test_progress_on_a_terminal_is_one_rewritten_line():
    import io
    stream = io.StringIO()
    with Progress(200, "batch 200", show=None, estimate_s=100.0, stream=stream) as p:
        for done in range(0, 201, 1):
            p.update(done)
    text = stream.getvalue()
    assert text.endswith("100 %\n") and text.count("\n") == 1        # one line, rewritten
    assert text.count("\r") == 102             # once per per cent (0..100), and the closing line
    quiet = io.StringIO()
    with Progress(200, "short", show=None, estimate_s=0.1, stream=quiet) as p:
        p.update(100)
    assert quiet.getvalue() == ""                                     # short work: no bar


def test_a_long_batch_reports_progress_through_setup_and_steps(monkeypatch):
    """Issue 24 item 9: a 60 000-case batch ran 198 s without a bar; the setup of the cases
    (their matrix exponentials) was not counted at all."""
    import io

    from flexarm_lib import batch
    seen = []

    class Recorder(Progress):
        def __init__(self, total, label, show=None, estimate_s=0.0, threshold=2.0, stream=None):
            super().__init__(total, label, None, 100.0, threshold, io.StringIO())
            seen.append(self)

        def update(self, done):
            super().update(done)
            self.values = getattr(self, "values", []) + [done]

    monkeypatch.setattr(batch, "Progress", Recorder)
    fl.run_batch("fig5", {"k": list(np.linspace(0.3, 0.6, 200))}, t_final=0.2, window=(0.1, 0.2))
    (bar,) = seen
    assert bar.values == sorted(bar.values)
    assert bar.values[0] < 200 < bar.values[-1] == bar.total == 200 + 200    # setup, then steps
    assert bar.stream.getvalue().endswith("100 %\n")


def test_modal_rms_refuses_a_window_outside_the_run():
    plant = fl.arm_model(fl.load_parameters("table1_calibrated"), 3)
    r = fl.run_scenario("fig5", t_final=0.5)
    with pytest.raises(fl.FlexarmError, match=r"window \(10, 20\) s contains no sample"):
        fl.modal_rms(r, plant, (10, 20))                  # was NaN
    inside = fl.modal_rms(r, plant, (0.1, 0.5))
    assert inside.shape == (3,) and np.all(np.isfinite(inside)) and np.all(inside > 0)
