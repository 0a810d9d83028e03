"""Declared controller settings: one frozen dataclass per controller class, validated once.

A controller class declares what it can be told in its ``Settings``, a frozen dataclass whose
fields are made with :func:`setting`. Each field's metadata (machine-readable, under the key
``"flexarm"``) says

* ``kind``: ``"number"``, a value that may differ between the cases of one batch (they then run
  as arrays over the cases, :func:`stack_settings`), or ``"structure"``, a value the cases of one
  batch must share (a Taylor order, a choice of derivative);
* ``type``: ``"float"``, ``"int"``, ``"str"`` or ``"surface"`` (one number or four, the
  gradients c_i of (4));
* ``unit``, ``lo``, ``hi`` (inclusive bounds), ``positive`` (> 0), ``choices``, ``optional``
  (None allowed, e.g. no boundary layer: then None-or-not is structure too), ``doc``, and
  ``scenario``, the name of the setting in a scenario or a batch axis when it differs.

:func:`validate_settings` checks an instance against its declarations (the dataclasses made by
:func:`settings_class` call it in ``__post_init__``); every refusal is the class's error type
with the setting's name, range and unit. Everything else that reads settings (the scenarios, the
batch runner's grouping and stacking, the command line, the explorer) reads the declarations.

Examples
--------
>>> import flexarm_lib as fl
>>> [(f.name, fl.settings.declared(f)["kind"]) for f in fl.settings.setting_fields(fl.SMCDE.Settings)][:3]
[('c', 'number'), ('k', 'number'), ('boundary', 'number')]
>>> fl.SMCDE.Settings(taylor_order=4)
Traceback (most recent call last):
...
flexarm_lib.settings.ControllerError: 'taylor_order' must be an integer in 0..3, got 4
"""
from __future__ import annotations

import dataclasses
import math
import numbers

import numpy as np

from ._checks import integer
from .exceptions import FlexarmError, UnknownSettingError

__all__ = ["ControllerError", "SettingsError", "IgnoredSettingError", "ControllerSettings",
           "setting", "declared", "setting_fields", "setting_names", "validate_settings",
           "settings_from", "structure_key", "stack_settings", "take_settings", "take_value",
           "value_key"]

#: the metadata key of a declared field
KEY = "flexarm"


class ControllerError(FlexarmError):
    """A controller was given a gain, period or option outside its allowed range."""


class SettingsError(ControllerError):
    """A controller's settings class that is not a declaration this module can read, or cases
    whose settings cannot run as one batch."""


class IgnoredSettingError(ControllerError, UnknownSettingError):
    """A setting the chosen controller does not declare (unknown, or read only by others);
    also a ``TypeError``, as for an unexpected keyword argument."""


def setting(default, *, kind: str, type: str = "float", unit: str = "", lo=None, hi=None,
            positive: bool = False, optional: bool = False, choices=None, doc: str = "",
            scenario: str | None = None):
    """A field of a controller's ``Settings`` dataclass, with its declaration as metadata.

    Parameters
    ----------
    default
        The default value (from :mod:`flexarm_lib.defaults` for the paper's constants).
    kind : {"number", "structure"}
        Whether the value may differ between the cases of one batch.
    type : {"float", "int", "str", "surface"}
    unit, lo, hi, positive, optional, choices, doc, scenario
        See the module docstring.
    """
    if kind not in ("number", "structure"):
        raise SettingsError(f"kind must be 'number' or 'structure', got {kind!r}")
    if type not in ("float", "int", "str", "surface"):
        raise SettingsError(f"type must be 'float', 'int', 'str' or 'surface', got {type!r}")
    meta = {"kind": kind, "type": type, "unit": unit, "lo": lo, "hi": hi, "positive": positive,
            "optional": optional, "choices": None if choices is None else tuple(choices),
            "doc": doc, "scenario": scenario}
    return dataclasses.field(default=default, metadata={KEY: meta})


@dataclasses.dataclass(frozen=True)
class ControllerSettings:
    """Base of every controller's ``Settings``: validates the declared fields once, at
    construction (:func:`validate_settings`), then calls ``check()``, where a class states a
    rule between fields (UDE: bandwidth delta < 1)."""

    def __post_init__(self):
        validate_settings(self, ControllerError)
        self.check()

    def check(self) -> None:
        """A rule between settings (none here); raise ControllerError naming them."""


def declared(field: dataclasses.Field) -> dict:
    """The declaration of one field (its metadata), or SettingsError for a plain field."""
    meta = field.metadata.get(KEY)
    if meta is None:
        raise SettingsError(f"the settings field {field.name!r} is not declared with "
                            f"flexarm_lib.settings.setting(...)")
    return meta


def setting_fields(settings_cls) -> tuple:
    """The declared fields of a ``Settings`` class (or instance)."""
    if not dataclasses.is_dataclass(settings_cls):
        raise SettingsError(f"Settings must be a frozen dataclass of setting(...) fields, got "
                            f"{settings_cls!r}")
    fields = dataclasses.fields(settings_cls)
    for f in fields:
        declared(f)
    return fields


def setting_names(settings_cls) -> dict:
    """scenario name -> field name, for every declared setting (equal unless ``scenario``
    renames it, as ``estimator_bandwidth`` -> ``bandwidth``)."""
    return {(declared(f)["scenario"] or f.name): f.name for f in setting_fields(settings_cls)}


def _range_text(meta) -> str:
    u = f" {meta['unit']}" if meta["unit"] else ""
    none = " or None" if meta["optional"] else ""
    if meta["choices"] is not None:
        return f"one of {', '.join(map(repr, meta['choices']))}{none}"
    if meta["lo"] is not None and meta["hi"] is not None:
        return f"in [{meta['lo']:g}, {meta['hi']:g}]{u}{none}"
    if meta["positive"]:
        return f"> 0{u}{none}" + (f" and <= {meta['hi']:g}{u}" if meta["hi"] is not None else "")
    if meta["lo"] is not None:
        return f">= {meta['lo']:g}{u}{none}"
    return f"finite{u}{none}"


def _check_one(name: str, value, meta: dict, error):
    """The value of one declared setting, normalised (float, int, str, or a surface: one float
    or a tuple of four), or ``error`` naming it, its range and its unit."""
    if value is None:
        if meta["optional"]:
            return None
        raise error(f"'{name}' must be {_range_text(meta)}, got None")
    t = meta["type"]
    if t == "str":
        if not isinstance(value, str) or value not in meta["choices"]:
            raise error(f"'{name}' must be {_range_text(meta)}, got {value!r}")
        return value
    if t == "int":
        return integer(name, value, meta["lo"], meta["hi"], error)
    if t == "surface":
        from .controllers import SlidingSurface
        if isinstance(value, SlidingSurface):
            return value.c
        try:
            surface = SlidingSurface(value)
        except FlexarmError as exc:
            raise error(f"'{name}': {exc}") from None
        return surface.c[0] if np.ndim(value) == 0 else surface.c
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"'{name}' must be a number ({_range_text(meta)}), got {value!r}")
    v = float(value)
    lo, hi = meta["lo"], meta["hi"]
    if not math.isfinite(v) or (meta["positive"] and not v > 0) or (lo is not None and v < lo) \
            or (hi is not None and v > hi):
        raise error(f"'{name}' must be {_range_text(meta)}, got {value!r}")
    return v


def validate_settings(settings, error=FlexarmError) -> None:
    """Check (and normalise, in place) every declared field of a frozen ``Settings`` instance;
    ``error`` naming the setting, its range and unit for a value outside its declaration."""
    for f in setting_fields(settings):
        meta = declared(f)
        label = f.name if not meta["scenario"] else \
            f"{f.name}' (as a scenario setting '{meta['scenario']}"
        value = _check_one(label, getattr(settings, f.name), meta, error)
        object.__setattr__(settings, f.name, value)


def settings_from(settings_cls, values: dict, owner: str = "the controller", known=()):
    """``settings_cls(**values)``, refusing names it does not declare with an
    :class:`IgnoredSettingError` that names them (and, from ``known``, a mapping of other
    classes' names -> settings, who reads them). Names may be scenario names
    (``estimator_bandwidth``) or field names (``bandwidth``)."""
    names = setting_names(settings_cls)
    fields = set(names.values())
    kwargs, unknown = {}, []
    for key, value in values.items():
        if key in names:
            kwargs[names[key]] = value
        elif key in fields:
            kwargs[key] = value
        else:
            unknown.append(key)
    if unknown:
        readers = {u: [n for n, s in dict(known).items() if u in s] for u in unknown}
        said = "; ".join(f"{u!r} is read by {', '.join(r)}" for u, r in readers.items() if r)
        raise IgnoredSettingError(
            f"{owner} ignores the setting(s) {', '.join(map(repr, sorted(unknown)))}"
            f"{' (' + said + ')' if said else ''}; its settings are "
            f"{', '.join(sorted(names))}")
    return settings_cls(**kwargs)


def structure_key(settings) -> tuple:
    """What the cases of one batch must share: the class of the settings, every structure
    setting's value and, for an optional number, whether it is None."""
    key = [type(settings)]
    for f in setting_fields(settings):
        v = getattr(settings, f.name)
        if declared(f)["kind"] == "structure":
            key.append((f.name, v))
        else:
            key.append((f.name, v is None))
    return tuple(key)


def _stack_values(values):
    v0 = values[0]
    if v0 is None:
        return None
    if isinstance(v0, tuple):
        return tuple(_stack_values([v[i] if isinstance(v, tuple) else v for v in values])
                     for i in range(len(v0)))
    if any(isinstance(v, tuple) for v in values):
        return _stack_values([v if isinstance(v, tuple) else (v,) * 4 for v in values])
    if all(v == v0 for v in values):
        return v0
    return np.array(values, dtype=float)


def stack_settings(settings_list):
    """One ``Settings`` whose number settings are arrays over the cases (a value shared by every
    case stays one value; a surface becomes four such values), from one instance per case. The
    cases must share :func:`structure_key`, else SettingsError naming the setting that differs.
    Not validated again (each case was)."""
    items = list(settings_list)
    first = items[0]
    key = structure_key(first)
    for s in items[1:]:
        other = structure_key(s)
        if other != key:
            diff = [a[0] for a, b in zip(key[1:], other[1:]) if a != b] if len(key) == len(other) \
                else ["class"]
            raise SettingsError(f"these cases cannot run as one batch: they differ in "
                                f"{', '.join(map(repr, diff))} (a structure setting)")
    new = object.__new__(type(first))
    for f in setting_fields(first):
        values = [getattr(s, f.name) for s in items]
        object.__setattr__(new, f.name, values[0] if declared(f)["kind"] == "structure"
                           else _stack_values(values))
    return new


def take_value(value, n_old: int, n: int):
    """The first n of n_old cases of a value (arrays over the cases, and sequences of them)."""
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n_old:
        return value[:n]
    if isinstance(value, (tuple, list)):
        return type(value)(take_value(v, n_old, n) for v in value)
    return value


def take_settings(settings, n_old: int, n: int):
    """The stacked settings of the first n of n_old cases."""
    new = object.__new__(type(settings))
    for f in setting_fields(settings):
        object.__setattr__(new, f.name, take_value(getattr(settings, f.name), n_old, n))
    return new


def value_key(obj):
    """A hashable key equal for objects equal by value (arrays by their bytes, dataclasses
    field by field): what the batch groups plants and control models by, not their identity."""
    if isinstance(obj, np.ndarray):
        return ("array", obj.dtype.str, obj.shape, obj.tobytes())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return (type(obj).__qualname__,) + tuple((f.name, value_key(getattr(obj, f.name)))
                                                 for f in dataclasses.fields(obj))
    if isinstance(obj, (list, tuple)):
        return tuple(value_key(v) for v in obj)
    if isinstance(obj, dict):
        return tuple(sorted((k, value_key(v)) for k, v in obj.items()))
    if isinstance(obj, float) and math.isnan(obj):
        return ("nan",)
    return obj
