"""The "Extending" recipe (docs/extending.md, a page of the site), run as written: a new
controller and a new disturbance kind work in simulate, the batch runner, the explorer and the
command line."""
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.__main__ import main

PAGE = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def recipe_blocks():
    return re.findall(r"```python\n(.*?)```", PAGE.read_text(encoding="utf-8"), flags=re.S)


@pytest.fixture
def recipe(tmp_path, monkeypatch):
    blocks = recipe_blocks()
    assert len(blocks) == 3, "the recipe has a controller block, a disturbance block and a usage block"
    module = tmp_path / "my_controllers.py"
    module.write_text(blocks[0] + "\n" + blocks[1])
    monkeypatch.syspath_prepend(str(tmp_path))
    yield blocks
    fl.CONTROLLERS.pop("SMCLP", None)
    fl.DISTURBANCE_KINDS.pop("ramp", None)
    sys.modules.pop("my_controllers", None)


def test_recipe_controller_and_disturbance_everywhere(recipe, capsys):
    namespace = {}
    exec(recipe[0] + "\n" + recipe[1] + "\n" + recipe[2], namespace)
    r, res = namespace["r"], namespace["res"]
    # simulate: the ramp is integrated exactly, and the low-pass estimate follows it
    assert r.d_k[-1] == pytest.approx(0.1 * r.t_k[-1], rel=1e-12)
    assert abs(r.d_est_k[-1] - r.d_k[-1]) < 0.01
    # the batch runner equals single runs of the new controller
    single = fl.run_scenario("fig5", controller="SMCLP", delta=2e-3, substeps=1)
    mk = (single.t_k >= 3.0) & (single.t_k < 5.0)
    assert res.sel(controller="SMCLP", delta=2e-3)["u_rms"] == pytest.approx(
        np.sqrt(np.mean(single.u_k[mk] ** 2)), rel=1e-9)
    # and the new disturbance kind in a batch
    ramp = fl.run_batch("fig5", {"controller": ["SMCDE", "SMCLP"]}, t_final=1.0, window=(0.5, 1.0),
                        disturbance={"kind": "ramp", "slope": 0.1})
    assert np.all(np.isfinite(ramp["est_error_rms"]))
    # the explorer offers it and runs it
    from flexarm_lib.widgets import DeltaFrequencyExplorer, explorer_run
    assert "SMCLP" in DeltaFrequencyExplorer().controls["controller"].options
    result, metrics = explorer_run(controller="SMCLP")
    assert result.controller.startswith("SMCLP") and math.isfinite(metrics["est_error_rms"])


def test_recipe_on_the_command_line(recipe, capsys):
    assert main(["run", "fig5", "--import", "my_controllers", "--controller", "SMCLP",
                 "--disturbance", '{"kind": "ramp", "slope": 0.1}', "--set", "t_final=1.0"]) == 0
    out = capsys.readouterr().out
    assert "SMCLP" in out and "0.1 t" in out


def test_cli_run_refuses_unknown_names(capsys):
    with pytest.raises(SystemExit):
        main(["run", "fig5", "--controller", "NOPE"])
    assert main(["run", "fig5", "--import", "no_such_module_here"]) == 2
    assert main(["run", "fig5", "--disturbance", '{"kind": "wobble"}']) == 2
    assert "wobble" in capsys.readouterr().err
