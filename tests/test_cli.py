"""The command line a lecturer uses without Jupyter."""
import csv

import pytest

import flexarm_lib as fl
from flexarm_lib.__main__ import main


def test_reproduce_writes_figures_and_metrics(tmp_path):
    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    for name in fl.scenario_names():
        png = tmp_path / f"{name}.png"
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv")))
    assert [r["scenario"] for r in rows] == fl.scenario_names()
    # the table holds what run_scenario computes
    m = fl.run_scenario("fig5").metrics(window=fl.get_scenario("fig5").window)
    assert float(rows[2]["est_error_rms"]) == pytest.approx(m["est_error_rms"], rel=1e-5)


def test_calibrate_writes_a_consistent_set(tmp_path):
    out = tmp_path / "cal.json"
    assert main(["calibrate", "--omega1", "30.0", "--out", str(out)]) == 0
    p = fl.load_parameters(out)
    assert p.omega1 == 30.0
    assert fl.hub_beam_modes(p, 1).omega[0] == pytest.approx(30.0, rel=1e-9)


def test_calibrate_out_of_range_is_a_clear_error(tmp_path, capsys):
    assert main(["calibrate", "--omega1", "500", "--out", str(tmp_path / "x.json")]) == 2
    assert "omega1" in capsys.readouterr().err


@pytest.mark.parametrize("setting, words", [
    ("c=abc", "c must be one number or four numbers"),
    ("c={}", "c must be one number or four numbers"),
    ("delta=3", "delta"),
    ("foo=1", "unknown scenario setting"),
    ("taylor_order=9", "taylor_order"),
])
def test_run_refuses_bad_settings_in_one_line(setting, words, capsys):
    """Issue 24 item 8: a bad --set is one error line and exit code 2, never a traceback."""
    assert main(["run", "fig5", "--set", setting]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and words in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_run_refuses_a_disturbance_that_is_not_json(capsys):
    assert main(["run", "fig5", "--disturbance", "{kind: sine"]) == 2
    err = capsys.readouterr().err
    assert "--disturbance is not JSON" in err and len(err.strip().splitlines()) == 1


def test_an_import_that_raises_is_one_error_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "flexarm_broken_plugin.py").write_text("raise RuntimeError('broken plugin')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["run", "fig5", "--import", "flexarm_broken_plugin"]) == 2
    err = capsys.readouterr().err
    assert "--import flexarm_broken_plugin" in err and "broken plugin" in err
    assert len(err.strip().splitlines()) == 1


def test_the_cli_catches_library_refusals_only():
    """main() handles FlexarmError (every refusal) and nothing broader: a bug elsewhere shows
    its traceback instead of hiding as a one-line 'error'."""
    import ast
    import inspect

    import flexarm_lib.__main__ as cli
    tree = ast.parse(inspect.getsource(cli.main))
    caught = {ast.unparse(h.type) for h in ast.walk(tree) if isinstance(h, ast.ExceptHandler)}
    assert caught <= {"FlexarmError", "CommandError", "KeyboardInterrupt"}, caught


@pytest.mark.parametrize("args, words", [
    (["--disturbance", '{"kind": "sine", "amplitude": 0.5, "frequency_hz": 1e6}',
      "--set", "t_final=0.05", "--set", "window=[0, 0.05]"], "Nyquist"),
    (["--controller", "SMC", "--disturbance", '{"kind": "sine", "amplitude": 20, "frequency_hz": 4.15}',
      "--set", "t_final=1.2"], "small-deflection"),
])
def test_run_warns_when_the_numbers_are_outside_the_model(args, words, capsys):
    """Issue 24 item 4: the CLI printed metrics for a 1 MHz disturbance or a 2.9 m tip motion of a
    0.5 m arm without a word."""
    assert main(["run", "fig5", *args]) == 0
    out = capsys.readouterr()
    assert "vibration_rms" in out.out
    lines = [line for line in out.err.splitlines() if line.startswith("warning: ")]
    assert len(lines) == 1 and words in lines[0]


def test_run_prints_no_warning_for_the_paper_case(capsys):
    assert main(["run", "fig5", "--set", "t_final=1.0", "--set", "window=[0.5, 1.0]"]) == 0
    assert "warning" not in capsys.readouterr().err


# ------------------------------------------------------------------ files and interrupted commands
@pytest.fixture
def scenario_file(tmp_path, monkeypatch):
    """Point the scenarios module at a file of the test's making (and forget the cached one)."""
    from flexarm_lib import scenarios
    path = tmp_path / "scenarios.json"
    monkeypatch.setattr(scenarios, "SCENARIO_FILE", path)
    scenarios._raw.cache_clear()
    yield path
    scenarios._raw.cache_clear()


@pytest.mark.parametrize("content, words", [
    (None, "is missing"), ("", "is empty"), ('{"defaults": {"k": {"val', "not valid JSON"),
    ("[]", "must hold a 'defaults' object"), ('{"defaults": {}, "scenarios": {"fig5": {}}}', "incomplete"),
])
def test_a_damaged_scenarios_file_is_one_error_naming_it(scenario_file, content, words, capsys):
    """Issue 24 item 8: a raw JSONDecodeError, FileNotFoundError or TypeError (and the CLI then
    blamed --disturbance)."""
    import shutil
    if content is not None:
        scenario_file.write_text(content)
    with pytest.raises(fl.ScenarioError, match=words) as err:
        fl.get_scenario("fig5")
    assert str(scenario_file) in str(err.value)
    assert main(["run", "fig5"]) == 2
    out = capsys.readouterr().err
    assert str(scenario_file) in out and len(out.strip().splitlines()) == 1
    assert "--disturbance" not in out
    # the shipped file, copied, works: the failures above came from the damage
    shutil.copy(fl.scenarios.DATA_DIR / "scenarios.json", scenario_file)
    fl.scenarios._raw.cache_clear()
    assert fl.get_scenario("fig5").controller == "SMCDE"


@pytest.mark.parametrize("content, words", [
    (None, "no parameter file"), ("", "not valid JSON"), ('{"parameters": {"length": ', "not valid JSON"),
])
def test_a_damaged_parameter_file_is_one_error_naming_it(tmp_path, content, words):
    path = tmp_path / "arm.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(fl.ParameterError, match=words) as err:
        fl.load_parameters(path)
    assert str(path) in str(err.value)


def test_a_folder_in_the_working_directory_cannot_shadow_a_shipped_set(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "table1").mkdir()                           # was "is a directory"
    (tmp_path / "table1_calibrated").write_text('{"parameters": {}}')
    assert fl.load_parameters("table1") == fl.load_parameters(fl.parameters.DATA_DIR / "table1.json")
    assert fl.load_parameters("table1_calibrated").omega1 == pytest.approx(26.06)
    # an explicit path still reads the file it names
    with pytest.raises(fl.ParameterError, match="directory"):
        fl.load_parameters(tmp_path / "table1")


def _interrupt_after(monkeypatch, n):
    """run_scenario raises KeyboardInterrupt (Ctrl-C) on its call number n + 1."""
    from flexarm_lib import scenarios
    real, calls = scenarios.run_scenario, []
    def run(name, *args, **kw):
        calls.append(name)
        if len(calls) > n:
            raise KeyboardInterrupt
        return real(name, *args, **kw)
    monkeypatch.setattr(scenarios, "run_scenario", run)


def test_an_interrupted_reproduce_leaves_no_partial_outputs(tmp_path, monkeypatch, capsys):
    out = tmp_path / "figs"
    _interrupt_after(monkeypatch, 2)
    assert main(["reproduce", "--out", str(out)]) == 130
    assert list(out.iterdir()) == []                         # nothing, not two figures
    assert "interrupted" in capsys.readouterr().err


def test_an_interrupted_reproduce_keeps_the_previous_complete_outputs(tmp_path, monkeypatch):
    out = tmp_path / "figs"
    assert main(["reproduce", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert "metrics.csv" in before and len(before) == len(fl.scenario_names()) + 1
    _interrupt_after(monkeypatch, 3)
    assert main(["reproduce", "--out", str(out)]) == 130
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.mark.parametrize("sub", ["", "figures"])
def test_reproduce_refuses_the_shipped_data_folder(sub, monkeypatch, capsys):
    data = fl.parameters.DATA_DIR
    listing = sorted(p.name for p in data.iterdir())
    target = str(data / sub) if sub else str(data)
    assert main(["reproduce", "--out", target]) == 2
    assert "inside the shipped data folder" in capsys.readouterr().err
    # --force passes the guard (interrupted at once: nothing is written into data/)
    _interrupt_after(monkeypatch, 0)
    assert main(["reproduce", "--out", target, "--force"]) == 130
    if sub:
        (data / sub).rmdir()                                  # created empty by --force
    assert sorted(p.name for p in data.iterdir()) == listing
