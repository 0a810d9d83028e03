"""Physical parameters of the hub-beam arm (the paper's Table 1), loaded and validated.

Every parameter set lives in ``data/<name>.json`` (installed with the package as
``flexarm_lib/data``, see :data:`DATA_DIR`); each entry carries its value, its SI unit and
its source. :func:`load_parameters` checks all of them and returns a frozen
:class:`ArmParameters`. A copy made with :func:`dataclasses.replace` is validated again, so an
invalid arm cannot exist in memory.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

from ._checks import finite_number
from .exceptions import FlexarmError

__all__ = ["DATA_DIR", "FIELDS", "ParameterError", "PLAUSIBLE", "ArmParameters",
           "available_parameter_sets", "load_parameters", "load_controller_settings"]


def _data_dir() -> Path:
    """Where the shipped parameter sets and scenarios are.

    An installed package (``pip install .``, not editable) carries them as the package folder
    ``flexarm_lib/data`` (pyproject.toml maps the repository's ``data/`` there), found with
    :mod:`importlib.resources` wherever Python runs; a source checkout or an editable install
    has no such folder and reads ``data/`` beside the package, the one copy in the repository.
    """
    shipped = resources.files(__package__).joinpath("data")
    if shipped.is_dir():
        return Path(str(shipped)).resolve()
    return Path(__file__).resolve().parent.parent / "data"


#: folder of the shipped JSON files: ``flexarm_lib/data`` when installed, else the repository's ``data/``
DATA_DIR = _data_dir()

#: field name -> (SI unit expected in the JSON file, plain description)
FIELDS: dict[str, tuple[str, str]] = {
    "length": ("m", "link length l"),
    "thickness": ("m", "link thickness"),
    "width": ("m", "link width b"),
    "mass_per_length": ("kg/m", "mass per unit length rho*A"),
    "youngs_modulus": ("Pa", "Young's modulus E"),
    "hub_inertia": ("kg m^2", "hub moment of inertia I_h"),
    "zeta1": ("1", "first-mode damping ratio zeta_1"),
    "omega1": ("rad/s", "first-mode natural frequency omega_1 (identified)"),
}


class ParameterError(FlexarmError):
    """A parameter set is missing a field, or a value is outside its allowed range."""


#: field -> (lo, hi): what a laboratory arm can have (SI units). Beyond these a value is almost
#: always a unit slip (millimetres for metres, GPa for Pa); ``check_plausibility=False`` (or
#: ``"check_plausibility": false`` in the JSON file) accepts an unusual arm.
PLAUSIBLE: dict[str, tuple[float, float]] = {
    "length": (0.05, 5.0),
    "thickness": (1e-4, 0.05),
    "width": (1e-3, 0.5),
    "mass_per_length": (1e-3, 50.0),
    "youngs_modulus": (1e8, 1e12),
    "hub_inertia": (0.0, 1e3),
    "omega1": (0.1, 1e4),
}

#: the unit slips worth suggesting: (factor to SI, what the value was probably in)
_SLIPS = {"m": ((1e-3, "millimetres"), (1e-2, "centimetres")),
          "Pa": ((1e9, "GPa"), (1e6, "MPa")),
          "kg/m": ((1e-3, "g/m"),),
          "kg m^2": ((1e-4, "kg cm^2"), (1e-7, "g cm^2")),
          "rad/s": ((2 * math.pi, "Hz"),)}


def _plausibility_message(field: str, value: float, where: str) -> str:
    lo, hi = PLAUSIBLE[field]
    unit, description = FIELDS[field]
    msg = (f"{where}: '{field}' ({description}) = {value:g} {unit} is outside the range of a "
           f"laboratory arm, {lo:g} to {hi:g} {unit}")
    for factor, name in _SLIPS.get(unit, ()):
        if lo <= value * factor <= hi:
            msg += f"; was it given in {name}? {value:g} {name} = {value * factor:g} {unit}"
            break
    return msg + (". For an unusual arm pass check_plausibility=False "
                  "(or set \"check_plausibility\": false in the file).")


def _check_number(name: str, value: Any, where: str) -> float:
    return finite_number(name, value, ParameterError, where=where)


@dataclasses.dataclass(frozen=True)
class ArmParameters:
    """Geometry, material and identified modal data of the single-link arm (SI units).

    Parameters
    ----------
    length : float
        Link length l [m], > 0.
    thickness : float
        Link thickness h [m], > 0 and not larger than the width.
    width : float
        Link width b [m], > 0.
    mass_per_length : float
        rho*A [kg/m], > 0.
    youngs_modulus : float
        E [Pa], > 0.
    hub_inertia : float
        I_h [kg m^2], >= 0 (0 is the pinned limit).
    zeta1 : float
        Identified first-mode damping ratio, in [0, 1).
    omega1 : float
        Identified first-mode natural frequency [rad/s], > 0. Used by the control model (3).
    name : str
        Label of the set (file name without ``.json`` by default).
    """

    length: float
    thickness: float
    width: float
    mass_per_length: float
    youngs_modulus: float
    hub_inertia: float
    zeta1: float
    omega1: float
    name: str = "custom"
    check_plausibility: bool = dataclasses.field(default=True, compare=False, repr=False)

    def __post_init__(self) -> None:
        where = f"parameter set '{self.name}'"
        for field in FIELDS:
            object.__setattr__(self, field, _check_number(field, getattr(self, field), where))
        positive = ("length", "thickness", "width", "mass_per_length", "youngs_modulus", "omega1")
        for field in positive:
            if getattr(self, field) <= 0:
                raise ParameterError(
                    f"{where}: '{field}' ({FIELDS[field][1]}) must be > 0 "
                    f"[{FIELDS[field][0]}], got {getattr(self, field)!r}")
        if self.hub_inertia < 0:
            raise ParameterError(
                f"{where}: 'hub_inertia' must be >= 0 [kg m^2] (0 is the pinned limit), "
                f"got {self.hub_inertia!r}")
        if not 0 <= self.zeta1 < 1:
            raise ParameterError(f"{where}: 'zeta1' must be in [0, 1), got {self.zeta1!r}")
        if self.thickness > self.width:
            raise ParameterError(
                f"{where}: 'thickness' ({self.thickness} m) must not exceed 'width' "
                f"({self.width} m): the beam bends about its weak axis")
        if self.check_plausibility:
            for field, (lo, hi) in PLAUSIBLE.items():
                if not lo <= getattr(self, field) <= hi:
                    raise ParameterError(_plausibility_message(field, getattr(self, field), where))

    # -- derived quantities ------------------------------------------------------------------
    @property
    def second_moment(self) -> float:
        """Second moment of area of the rectangular section, b h^3 / 12 [m^4]."""
        return self.width * self.thickness**3 / 12.0

    @property
    def flexural_rigidity(self) -> float:
        """EI [N m^2]."""
        return self.youngs_modulus * self.second_moment

    @property
    def beam_inertia(self) -> float:
        """Inertia of the link about the hub axis, rho A l^3 / 3 [kg m^2]."""
        return self.mass_per_length * self.length**3 / 3.0

    @property
    def total_inertia(self) -> float:
        """I_t = I_h + rho A l^3 / 3 [kg m^2], the I_t of (2)-(3)."""
        return self.hub_inertia + self.beam_inertia

    @property
    def inertia_ratio(self) -> float:
        """Dimensionless hub inertia I_h / (rho A l^3) of the characteristic equation."""
        return self.hub_inertia / (self.mass_per_length * self.length**3)

    @property
    def frequency_scale(self) -> float:
        """sqrt(EI / (rho A l^4)) [rad/s]: omega_i = (beta_i l)^2 times this."""
        return math.sqrt(self.flexural_rigidity / (self.mass_per_length * self.length**4))


def _resolve(name: str | Path) -> Path:
    """The file of a parameter set: a bare name (``"table1"``: no folder, no ``.json``) is
    always the shipped ``data/<name>.json``, so that a file or folder of that name in the
    working directory cannot shadow it; a ``Path``, a name ending in ``.json`` or holding a
    folder is a path."""
    if isinstance(name, Path) or name.endswith(".json") or "/" in name or os.sep in name:
        return Path(name)
    return DATA_DIR / f"{name}.json"


def available_parameter_sets() -> list[str]:
    """Names of the parameter sets under ``data/`` (files with a ``parameters`` block)."""
    names = []
    for path in sorted(DATA_DIR.glob("*.json")):
        try:
            if "parameters" in json.loads(path.read_text()):
                names.append(path.stem)
        except (OSError, json.JSONDecodeError):
            continue
    return names


def load_parameters(name: str | Path = "table1") -> ArmParameters:
    """Load and validate a parameter set.

    Parameters
    ----------
    name : str or path
        A name under ``data/`` (``"table1"``, ``"table1_calibrated"``) or a path to a JSON file
        of the same form: ``{"parameters": {field: {"value": v, "unit": u, ...}, ...}}``.

    Returns
    -------
    ArmParameters

    Raises
    ------
    ParameterError
        Naming the file and the field: missing file or field, unknown field, a value that is
        not a finite number, a wrong unit, or a value outside its range.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> p = fl.load_parameters("table1_calibrated")
    >>> p.length, p.omega1                    # [m], [rad/s]
    (0.5, 26.06)
    """
    raw, path = _read_json(name)
    block = raw.get("parameters")
    if not isinstance(block, dict):
        raise ParameterError(f"{path}: expected a 'parameters' object")
    unknown = sorted(set(block) - set(FIELDS))
    if unknown:
        raise ParameterError(f"{path}: unknown field(s) {unknown}; allowed: {sorted(FIELDS)}")
    values: dict[str, float] = {}
    for field, (unit, description) in FIELDS.items():
        if field not in block:
            raise ParameterError(f"{path}: missing field '{field}' ({description}, in {unit})")
        entry = block[field]
        if not isinstance(entry, dict) or "value" not in entry:
            raise ParameterError(f"{path}: field '{field}' must be an object with 'value' and 'unit'")
        if entry.get("unit") != unit:
            raise ParameterError(
                f"{path}: field '{field}' has unit {entry.get('unit')!r}; expected {unit!r}")
        values[field] = _check_number(field, entry["value"], str(path))
    plausible = raw.get("check_plausibility", True)
    if not isinstance(plausible, bool):
        raise ParameterError(f"{path}: 'check_plausibility' must be true or false, got {plausible!r}")
    try:
        return ArmParameters(**values, name=raw.get("name", path.stem), check_plausibility=plausible)
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None


def _read_json(name: str | Path) -> tuple[dict, Path]:
    """The JSON object of a parameter file, or ParameterError saying why it cannot be read."""
    if not isinstance(name, (str, Path)):
        raise ParameterError(f"a parameter set is a name under data/ or a path, got {name!r}")
    path = _resolve(name)
    if not path.exists():
        raise ParameterError(
            f"no parameter file {path}; available sets: {', '.join(available_parameter_sets())}")
    if not path.is_file():
        raise ParameterError(f"{path} is a directory, not a parameter file (data/<name>.json)")
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ParameterError(f"{path}: not a UTF-8 text file (a parameter file is JSON)") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not valid JSON ({exc})") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot be read ({exc.strerror})") from None
    if not isinstance(raw, dict):
        raise ParameterError(f"{path}: expected a JSON object")
    return raw, path


def load_controller_settings(name: str | Path = "table1") -> dict[str, float]:
    """The controller block of a parameter file (``k`` [N m], ``c`` [-], ``delta`` [s])."""
    raw, path = _read_json(name)
    block = raw.get("controller", {})
    if not isinstance(block, dict):
        raise ParameterError(f"{path}: 'controller' must be an object")
    out = {}
    for key in ("k", "c", "delta"):
        if key not in block:
            raise ParameterError(f"{path}: controller block is missing '{key}'")
        if not isinstance(block[key], dict) or "value" not in block[key]:
            raise ParameterError(f"{path}: controller field '{key}' must be an object with 'value' and 'unit'")
        out[key] = _check_number(key, block[key]["value"], str(path))
    return out
