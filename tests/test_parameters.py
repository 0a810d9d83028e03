import dataclasses
import json
import math

import pytest

import flexarm_lib as fl
from flexarm_lib.parameters import FIELDS, ParameterError


def test_table1_values_in_si(printed):
    assert printed.length == 0.5
    assert printed.youngs_modulus == 194.6e9
    assert printed.hub_inertia == 6.92e-5
    # derived quantities against their definitions, computed by hand
    assert printed.flexural_rigidity == pytest.approx(194.6e9 * 0.03 * 0.001**3 / 12, rel=1e-14)
    assert printed.beam_inertia == pytest.approx(0.7102 * 0.5**3 / 3, rel=1e-14)
    assert printed.total_inertia == pytest.approx(6.92e-5 + 0.7102 * 0.125 / 3, rel=1e-14)


def test_both_sets_are_listed():
    names = fl.available_parameter_sets()
    assert "table1" in names and "table1_calibrated" in names


def test_calibrated_file_reproduces_identified_frequency(calibrated):
    # The invariant the file must satisfy, whatever number it stores.
    omega = fl.hub_beam_modes(calibrated, 1).omega[0]
    assert omega == pytest.approx(calibrated.omega1, rel=1e-9)
    # and it differs from the printed set only in the hub inertia
    printed = fl.load_parameters("table1")
    for f in FIELDS:
        if f != "hub_inertia":
            assert getattr(printed, f) == getattr(calibrated, f)


def _write(tmp_path, mutate):
    raw = json.loads((fl.parameters.DATA_DIR / "table1.json").read_text())
    mutate(raw["parameters"])
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(raw))
    return path


@pytest.mark.parametrize("field,value", [
    ("length", -0.5), ("length", 0.0), ("length", float("nan")), ("length", float("inf")),
    ("youngs_modulus", 0.0), ("mass_per_length", -1.0), ("hub_inertia", -1e-6),
    ("zeta1", 1.0), ("zeta1", -0.1), ("thickness", 0.05), ("omega1", 0.0),
    ("width", "wide"), ("length", True),
])
def test_bad_values_name_field_and_file(tmp_path, field, value):
    path = _write(tmp_path, lambda p: p[field].__setitem__("value", value))
    with pytest.raises(ParameterError) as err:
        fl.load_parameters(path)
    assert field in str(err.value) and "bad.json" in str(err.value)


def test_nan_in_json_text_is_rejected(tmp_path):
    path = _write(tmp_path, lambda p: None)
    path.write_text(path.read_text().replace('"value": 0.5', '"value": NaN', 1))
    with pytest.raises(ParameterError, match="length"):
        fl.load_parameters(path)


def test_zero_hub_inertia_is_the_pinned_limit(tmp_path):
    path = _write(tmp_path, lambda p: p["hub_inertia"].__setitem__("value", 0.0))
    assert fl.load_parameters(path).hub_inertia == 0.0


def test_missing_field(tmp_path):
    path = _write(tmp_path, lambda p: p.pop("width"))
    with pytest.raises(ParameterError, match="missing field 'width'"):
        fl.load_parameters(path)


def test_unit_typo(tmp_path):
    path = _write(tmp_path, lambda p: p["youngs_modulus"].__setitem__("unit", "GPa"))
    with pytest.raises(ParameterError, match="youngs_modulus.*unit"):
        fl.load_parameters(path)


def test_unknown_field_and_missing_file(tmp_path):
    path = _write(tmp_path, lambda p: p.__setitem__("lenght", {"value": 1, "unit": "m"}))
    with pytest.raises(ParameterError, match="lenght"):
        fl.load_parameters(path)
    with pytest.raises(ParameterError, match="no parameter file"):
        fl.load_parameters("no_such_set")


def test_replace_is_validated(printed):
    with pytest.raises(ParameterError, match="hub_inertia"):
        dataclasses.replace(printed, hub_inertia=-1.0)
    with pytest.raises(ParameterError, match="length"):
        dataclasses.replace(printed, length=math.nan)
    assert dataclasses.replace(printed, hub_inertia=0.0).hub_inertia == 0.0


def test_frozen(printed):
    with pytest.raises(dataclasses.FrozenInstanceError):
        printed.length = 1.0
