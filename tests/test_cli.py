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
