"""The sliding surface (4)-(5), SMC (6) and SMCDE (7)-(15), as digital controllers.

A controller is an object with explicit state: ``reset()`` clears it, ``step(x)`` takes the
measured control-model state x = [x1, x2, x3, x4] = [q0, q0_dot, q1, q1_dot] at a sample
instant T = k delta and returns the torque u [N m] held until the next instant (zero-order
hold). The same object runs in :func:`~flexarm_lib.simulator.simulate`, in a test that feeds
it hand-made samples, and behind a widget. The arithmetic is plain Python on floats: a step is
a handful of multiplications, and numpy's per-call overhead would dominate it.

Each class declares its settings once, in ``Settings``: a frozen dataclass of
:func:`~flexarm_lib.settings.setting` fields (unit, range, default from
:mod:`flexarm_lib.defaults`, and whether a batch may vary it per case), validated once when it
is made. Constructors take the model, then the settings by keyword only:
``SMCDE(model, k=0.45, boundary=0.05, taylor_order=1)``; a setting the class does not declare is
refused, naming it. :class:`DigitalController` is the whole contract the runners use.

The batch runner (:mod:`flexarm_lib.batch`) runs the *same* ``step`` on arrays over cases:
:func:`stacked` stacks the cases' declared settings (per-case numbers become arrays) and the
class's ``configure`` sets the law up from them; the law is written so that it means the same on
floats and on arrays (:func:`switching` and :func:`where` are its only branches). There is one
description of each law.

The controllers a scenario, a sweep, a widget or the command line can name are in
:data:`CONTROLLERS`; a new one is a class implementing the Protocol (or a subclass of
:class:`SMC`) plus ``@register_controller``.

Examples
--------
>>> import flexarm_lib as fl
>>> cm = fl.control_model(fl.load_parameters("table1_calibrated"))
>>> fl.SMC(cm, k=0.45, boundary=0.05).describe()
'SMC: k = 0.45 N m, sat(s/0.05), delta = 1 ms'
"""
from __future__ import annotations

import dataclasses
import inspect
import math
from math import comb, factorial
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import scipy.linalg

from . import defaults
from ._checks import finite_number
from .exceptions import FlexarmError
from .models import ArmModel
from .settings import (
    ControllerError,
    ControllerSettings,
    setting,
    setting_fields,
    setting_names,
    settings_from,
    stack_settings,
    structure_key,
    take_settings,
    take_value,
    value_key,
)

__all__ = ["ControllerError", "SlidingSurface", "SampledController", "DigitalController",
           "CONTROLLER_MEMBERS", "CONTRACT_MEMBERS",
           "CONTROLLERS", "register_controller", "declared_settings", "build_controller",
           "batch_key", "stacked", "restrict", "switching", "dot", "where", "SMCSettings",
           "SMCDESettings", "SMC", "SMCDE", "SMCPE", "extrapolation_weights", "design_surface",
           "damped_surface"]


def _finite(name: str, value, positive: bool = False, nonnegative: bool = False) -> float:
    return finite_number(name, value, ControllerError, positive=positive, nonnegative=nonnegative)


# --------------------------------------------------------------------------------------------
# sliding surface
# --------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class SlidingSurface:
    """s = c1 x1 + c2 x2 + c3 x3 + c4 x4, the surface (4).

    Parameters
    ----------
    c : sequence of 4 floats, or one float
        Gradients c_i (one number means the same for all four, as in Table 1: 0.8931). The paper
        asks for c_i > 0; any finite values are accepted here so that designed surfaces can be
        compared, and :meth:`input_gain` checks the one condition that matters.
    """

    c: tuple

    def __init__(self, c):
        if isinstance(c, (str, bytes, dict, set)) or c is None or isinstance(c, bool) or \
                (isinstance(c, (list, tuple)) and any(isinstance(v, (bool, str)) for v in c)):
            raise ControllerError(f"c must be one number or four numbers (the gradients c_i), "
                                  f"got {c!r}")
        try:
            arr = np.broadcast_to(np.asarray(c, dtype=float), (4,)) if np.ndim(c) == 0 \
                else np.asarray(c, dtype=float)
        except (TypeError, ValueError):
            raise ControllerError(f"c must be one number or four numbers (the gradients c_i), "
                                  f"got {c!r}") from None
        if arr.shape != (4,):
            raise ControllerError(f"c must be one number or four numbers, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ControllerError(f"c must be finite, got {arr.tolist()}")
        object.__setattr__(self, "c", tuple(float(v) for v in arr))

    @property
    def vector(self) -> np.ndarray:
        return np.array(self.c)

    def value(self, x) -> float:
        """s(x) for the four control-model states."""
        c1, c2, c3, c4 = self.c
        return c1 * x[0] + c2 * x[1] + c3 * x[2] + c4 * x[3]

    def input_gain(self, model: ArmModel) -> float:
        """g = (c2 + c4 phi_1'(0)) / I_t [1/(kg m^2)]: s' = ... + g (u + d), from (7).

        Raises if g <= 0: then the switching term pushes s the wrong way and no k satisfies (5).
        """
        g = (self.c[1] + self.c[3] * model.slope_at_hub[0]) / model.total_inertia
        if not g > 0:
            raise ControllerError(
                f"c2 + c4 phi_1'(0) = {g * model.total_inertia:.4g} must be > 0 for the "
                f"reaching condition (5) to hold with k > 0")
        return float(g)

    def equivalent_control_gains(self, model: ArmModel) -> np.ndarray:
        """K with u_eq = K . x, the equivalent control of (6):
        u_eq = I_t/(c2 + c4 phi_1'(0)) (-c1 x2 + c4 w1^2 x3 + (-c3 + 2 c4 zeta1 w1) x4)."""
        c1, c2, c3, c4 = self.c
        w, z = model.omega[0], model.zeta[0]
        return np.array([0.0, -c1, c4 * w**2, -c3 + 2 * c4 * z * w]) / self.input_gain(model)

    def equivalent_control(self, model: ArmModel, x) -> float:
        """u_eq(x) [N m] of (6)."""
        return float(self.equivalent_control_gains(model) @ np.asarray(x, dtype=float)[:4])

    def sliding_dynamics(self, model: ArmModel) -> np.ndarray:
        """3 x 3 matrix of the motion on s = 0 under u_eq (the reduced sliding dynamics).

        With u = u_eq the closed loop A + B K keeps s constant, so the plane s = 0 is invariant;
        its restriction, in an orthonormal basis N of the plane, is N^T (A + B K) N.
        """
        A, B = model.A[:4, :4], model.B[:4]
        Acl = A + B @ self.equivalent_control_gains(model)[None, :]
        N = scipy.linalg.null_space(self.vector[None, :])
        return N.T @ Acl @ N

    def sliding_poles(self, model: ArmModel) -> np.ndarray:
        """Eigenvalues [1/s] of the sliding dynamics, sorted by magnitude."""
        ev = np.linalg.eigvals(self.sliding_dynamics(model))
        return ev[np.argsort(np.abs(ev))]

    def reaching_margin(self, model: ArmModel, k: float, d_bound: float, eta: float = 0.0) -> float:
        """k - (|d|_max + eta I_t / (c2 + c4 phi_1'(0))): > 0 when (5) holds, from (6) (erratum:
        the bound uses phi_1'(0)). Units N m."""
        return float(k) - (abs(float(d_bound)) + float(eta) / self.input_gain(model))

    def reaching_holds(self, model: ArmModel, k: float, d_bound: float, eta: float = 0.0) -> bool:
        """Whether k is large enough for the reaching condition (5) against |d| <= d_bound."""
        return self.reaching_margin(model, k, d_bound, eta) > 0


# --------------------------------------------------------------------------------------------
# the contract every runner relies on
# --------------------------------------------------------------------------------------------
@runtime_checkable
class SampledController(Protocol):
    """The part of :class:`DigitalController` that :func:`~flexarm_lib.simulator.simulate`
    uses, exactly (so that a class written in an exercise runs there with these alone).

    Per sample the simulator calls ``step(x)`` with the measured control-model state and holds
    the returned torque for ``delta`` seconds; when an actuator limit clips that torque it calls
    ``applied(u)`` with the torque actually applied. After each step it records ``s``,
    ``d_est`` and ``d_avg`` (NaN where there is no average), and it uses ``surface.c`` to
    compute s on the fine output grid and ``describe()`` to label the result. ``reset()`` is
    called once before the run.
    """

    delta: float
    surface: SlidingSurface
    s: float
    d_est: float
    d_avg: float

    def reset(self) -> None: ...

    def step(self, x) -> float: ...

    def applied(self, u_applied: float) -> None: ...

    def describe(self) -> str: ...


@runtime_checkable
class DigitalController(SampledController, Protocol):
    """Everything the runners (:func:`~flexarm_lib.simulator.simulate`, the scenarios, the batch
    runner, :func:`~flexarm_lib.loop.loop_matrix`, the explorer and the command line) use of a
    controller: the whole contract, :class:`SampledController` plus its declaration.

    Class attributes:

    * ``name``: the name scenarios, batches, widgets and the command line use.
    * ``Settings``: a frozen dataclass (a :class:`~flexarm_lib.settings.ControllerSettings`) of
      :func:`~flexarm_lib.settings.setting` fields, the settings it can be told, each with its
      unit, range, default and whether a batch may vary it per case; it must declare ``delta``,
      the sampling period [s]. ``cls(model, **settings)`` builds the controller on the control
      model (3), keyword-only after the model.
    * ``memory``: the attribute names that carry its state from one sample to the next (what
      ``loop_matrix`` perturbs, and what a batch keeps per case).
    * ``vectorised``: True if ``configure`` and ``step`` also work when the number settings are
      arrays over cases and the state is given as rows of arrays (then a batch runs all cases
      as one object); False: the batch steps one object per case.

    Instance members beyond :class:`SampledController`: ``u``, the torque of the last step
    (what an observer of ``loop_matrix`` or the sensors is given), ``settings``, the instance it
    was built from, and ``configure(model, settings)``, which sets the law up from validated
    settings (called by the constructor, and by the batch with array settings when
    ``vectorised``). :class:`SMC` and its subclasses implement it all.
    """

    name: ClassVar[str]
    Settings: ClassVar[type]
    memory: ClassVar[tuple]
    vectorised: ClassVar[bool]
    settings: Any
    u: float

    def configure(self, model: ArmModel, settings) -> None: ...


#: the members of SampledController (what simulate uses), in the order it names missing ones
CONTROLLER_MEMBERS = ("delta", "surface", "s", "d_est", "d_avg", "reset", "step", "applied",
                      "describe")
#: every member of DigitalController
CONTRACT_MEMBERS = ("name", "Settings", "memory", "vectorised", "settings", "u", "configure") + \
    CONTROLLER_MEMBERS
#: the members a class (not yet an instance) must have
CLASS_MEMBERS = ("name", "Settings", "memory", "vectorised", "configure", "reset", "step",
                 "applied", "describe")


# --------------------------------------------------------------------------------------------
# controllers
# --------------------------------------------------------------------------------------------
def switching(s, boundary=None):
    """sgn(s) if boundary is None, else the saturation sat(s / boundary) of the paper's
    practical implementation (the boundary layer of width boundary in s).

    ``s`` is a float (one controller) or an array over cases (a stacked controller of the batch
    runner, :func:`stacked`; then ``boundary`` may be an array too): the one switching law of
    every controller here.
    """
    if isinstance(s, np.ndarray):
        return np.sign(s) if boundary is None else np.minimum(np.maximum(s / boundary, -1.0), 1.0)
    if boundary is None:
        return 1.0 if s > 0 else (-1.0 if s < 0 else 0.0)
    v = s / boundary
    return 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)


def dot(coefficients, x):
    """c1 x[0] + c2 x[1] + c3 x[2] + c4 x[3]: for a state tuple of floats, and for a stacked
    controller's state, a (4, cases) array (then the coefficients are floats or arrays over
    the cases)."""
    if isinstance(coefficients, np.ndarray):       # one set for all cases (see stacked)
        return coefficients @ x
    c1, c2, c3, c4 = coefficients
    return c1 * x[0] + c2 * x[1] + c3 * x[2] + c4 * x[3]


def where(condition, a, b):
    """``a`` where ``condition`` holds, else ``b``: for floats and for arrays over cases."""
    if isinstance(condition, np.ndarray):
        return np.where(condition, a, b)
    return a if condition else b


#: controller name -> class: the names scenarios, sweeps, widgets and the command line accept
CONTROLLERS: dict[str, type] = {}


def register_controller(cls: type) -> type:
    """Add a controller class to :data:`CONTROLLERS` under its ``name`` (use as a decorator).

    The class must have the class members of :class:`DigitalController` (``name``,
    ``Settings`` declaring ``delta``, ``memory``, ``vectorised``, ``configure``, ``reset``,
    ``step``, ``applied``, ``describe``); the subclasses of :class:`SMC` inherit all but the
    name. Refused with ControllerError naming what is missing.
    """
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name:
        raise ControllerError(f"{cls!r} needs a class attribute 'name' (a non-empty string)")
    missing = [m for m in CLASS_MEMBERS if not hasattr(cls, m)]
    if missing:
        raise ControllerError(f"{cls.__name__} lacks {', '.join(missing)}: a controller implements "
                              f"flexarm_lib.DigitalController")
    try:
        names = [f.name for f in setting_fields(cls.Settings)]
    except FlexarmError as exc:
        raise ControllerError(f"{cls.__name__}.Settings: {exc}") from None
    if "delta" not in names:
        raise ControllerError(f"{cls.__name__}.Settings must declare 'delta', the sampling "
                              f"period [s]")
    CONTROLLERS[name] = cls
    return cls


def declared_settings() -> dict:
    """controller name -> the scenario names of its declared settings (for messages saying who
    reads a setting)."""
    return {n: tuple(setting_names(c.Settings)) for n, c in CONTROLLERS.items()}


def build_controller(cls: type, model: ArmModel, settings):
    """The controller ``cls(model, **settings)`` for a validated ``Settings`` instance."""
    return cls(model, **{f.name: getattr(settings, f.name) for f in setting_fields(settings)})


def batch_key(controller) -> tuple:
    """What must be equal for controllers to run as one batch: the class and every setting
    declared as structure (and whether an optional number is None), from
    :func:`~flexarm_lib.settings.structure_key`."""
    return (type(controller),) + structure_key(controller.settings)


def stacked(controllers, model: ArmModel):
    """One controller running many cases at once, from one controller per case on ``model``.

    Every number setting that differs between the cases (k, delta, boundary, the gradients ...)
    becomes an array over the cases (:func:`~flexarm_lib.settings.stack_settings`), and the
    class's own ``configure`` sets the law up from them; ``step`` then takes the state as rows
    x[i] of arrays over the cases and returns an array of torques: the same code as the single
    controller, on arrays (:func:`switching` and :func:`where` are the only operations that
    need to know). Only for ``vectorised`` classes. The cases must share their class and
    structure settings (:func:`batch_key`); else ControllerError naming what differs.
    """
    ctls = list(controllers)
    if not ctls:
        raise ControllerError("stacked needs at least one controller")
    cls = type(ctls[0])
    if any(type(c) is not cls for c in ctls):
        raise ControllerError("stacked needs controllers of one class, got "
                              f"{sorted({type(c).__name__ for c in ctls})}")
    if not cls.vectorised:
        raise ControllerError(f"{cls.__name__} is not vectorised: its cases run one object each")
    settings = stack_settings([c.settings for c in ctls])
    new = object.__new__(cls)
    new.n_cases = len(ctls)
    new.configure(model, settings)
    new.reset()
    return new


def restrict(controller, model: ArmModel, n: int) -> None:
    """Keep the first n cases of a stacked controller (the batch drops finished cases): its
    settings through :func:`~flexarm_lib.settings.take_settings` and ``configure``, its
    ``memory`` and recorded values (``s``, ``d_est``, ``d_avg``, ``u``) cut to n."""
    n_old = controller.n_cases
    names = tuple(dict.fromkeys(tuple(controller.memory) + ("s", "d_est", "d_avg", "u")))
    state = {m: take_value(getattr(controller, m), n_old, n) for m in names
             if hasattr(controller, m)}
    controller.n_cases = n
    controller.configure(model, take_settings(controller.settings, n_old, n))
    for m, v in state.items():
        setattr(controller, m, v)


def _surface_vector(c):
    """The four gradients of a surface setting (one number or four; floats or arrays)."""
    return c if isinstance(c, tuple) else (c, c, c, c)


@dataclasses.dataclass(frozen=True)
class SMCSettings(ControllerSettings):
    """The settings of :class:`SMC`: the surface (4) and the law (6)."""

    c: object = setting(defaults.C_GRADIENT, kind="number", type="surface",
                        doc="gradients c_i of the surface (4): one number for all four, or four")
    k: float = setting(defaults.SWITCHING_GAIN, kind="number", unit="N m", lo=0.0,
                       doc="switching gain k of (6)")
    boundary: float | None = setting(None, kind="number", positive=True, optional=True,
                                     doc="boundary-layer width Phi of sat(s / Phi); None: sgn(s)")
    delta: float = setting(defaults.DELTA, kind="number", unit="s", positive=True, hi=1.0,
                           doc="sampling period delta of (13) (also the control period)")


class SMC:
    """Sliding mode controller (6), u = u_eq - k switch(s), run digitally every delta seconds.

    Parameters
    ----------
    model : ArmModel
        The control model (3) the law is designed on (``control_model(params)``).
    **settings
        Keyword-only, declared in :attr:`Settings` (:class:`SMCSettings`): ``c`` (float or 4
        floats, or a SlidingSurface; default 0.8931, Table 1), ``k`` [N m] >= 0 (default 0.45,
        Table 1), ``boundary`` (None for sgn, the default; a width Phi > 0 for sat(s / Phi)),
        ``delta`` [s] in (0, 1] (default 1 ms, Table 1).
    """

    name = "SMC"
    Settings = SMCSettings
    vectorised = True
    #: the attributes that carry the controller's state from one sample to the next (what
    #: :func:`~flexarm_lib.loop.loop_matrix` perturbs to linearise a closed loop)
    memory = ("s", "u_eq", "u")

    def __init__(self, model: ArmModel, /, *positional, **settings):
        if positional:
            raise ControllerError(
                f"{type(self).__name__}'s settings are keyword-only after the model, e.g. "
                f"{type(self).__name__}(model, k=0.45, boundary=0.05); got {len(positional)} "
                f"positional value(s) {positional!r}. Its settings: "
                f"{', '.join(f.name for f in setting_fields(self.Settings))}")
        if not isinstance(model, ArmModel):
            raise ControllerError(f"model must be the control model, control_model(params) (an "
                                  f"ArmModel), got {model!r}")
        values = settings_from(self.Settings, settings, type(self).__name__, declared_settings())
        self.configure(model, values)
        self.reset()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls.__signature__ = _signature(cls)

    def configure(self, model: ArmModel, settings) -> None:
        """Set the law up from validated settings. On a stacked object (``n_cases`` set, see
        :func:`stacked`) the numbers may be arrays over the cases: then the input gain g and
        the gains K of u_eq are arrays too, and a surface shared by all cases is one vector."""
        self.model = model
        self.settings = settings
        c = _surface_vector(settings.c)
        self.k, self.boundary, self.delta = settings.k, settings.boundary, settings.delta
        if all(np.ndim(v) == 0 for v in c):
            self.surface = SlidingSurface(c)
            self.g = float(self.surface.input_gain(model))              # checks g > 0
        else:
            self.surface = None                 # a stacked law: the cases' surfaces differ
            self.g = (c[1] + c[3] * float(model.slope_at_hub[0])) / model.total_inertia
        c1, _, c3, c4 = c
        w, z = float(model.omega[0]), float(model.zeta[0])
        K = (0.0, -c1 / self.g, c4 * w**2 / self.g, (-c3 + 2 * c4 * z * w) / self.g)
        self._c, self._K = tuple(c), K
        if getattr(self, "n_cases", None) is not None:
            for name in ("_c", "_K"):            # shared by every case: one vector, c @ x
                v = getattr(self, name)
                if all(np.ndim(e) == 0 for e in v):
                    setattr(self, name, np.array(v, dtype=float))
        else:
            self._K = tuple(float(v) for v in K)

    @classmethod
    def stacked(cls, controllers) -> "SMC":
        """:func:`stacked` on the controllers' shared control model."""
        ctls = list(controllers)
        if not ctls:
            raise ControllerError("stacked needs at least one controller")
        key = value_key(getattr(ctls[0], "model", None))
        if any(value_key(getattr(c, "model", None)) != key for c in ctls[1:]):
            raise ControllerError("stacked needs controllers on one control model (equal by "
                                  "value); these differ in 'model'")
        return stacked(ctls, ctls[0].model)

    def batch_key(self) -> tuple:
        """:func:`batch_key` of this controller."""
        return batch_key(self)

    def reset(self) -> None:
        """Forget the past: the next step is the first sample."""
        self.k_step = 0
        self.s = 0.0
        self.u_eq = 0.0
        self.switch_term = 0.0
        self.d_est = 0.0
        self.d_avg = math.nan
        self.u = 0.0

    def step(self, x) -> float:
        """Torque [N m] for the next period, from the measured x = [x1, x2, x3, x4] at T.

        u = u_eq - k switch(s) - d_estimated: (6) for SMC (no estimate), (15) for the
        estimators, whose ``_estimate`` sets d_estimated first.
        """
        s = dot(self._c, x)                                              # (4)
        u_eq = dot(self._K, x)                                           # (6)
        if self.k_step > 0:
            self._estimate(x, s, u_eq)
        sw = self.k * switching(s, self.boundary)
        self.s, self.u_eq, self.switch_term = s, u_eq, sw
        self.u = u = u_eq - sw - self.d_est
        self.k_step += 1
        return u

    def _estimate(self, x, s: float, u_eq: float) -> None:
        """Update ``d_est`` (and ``d_avg``) at a sample after the first; SMC has no estimate."""

    def _average(self, s, u_eq):
        """d_average(T) [N m], (13), written with the torque held over the last period: the mean
        of d over [T - delta, T) that the increment of s reveals (s' = g (u - u_eq + d), with the
        trapezoid for u_eq). Every estimator on the sliding variable starts from it."""
        return (s - self.s) / (self.g * self.delta) - self.u + 0.5 * (u_eq + self.u_eq)

    def applied(self, u_applied: float) -> None:
        """Tell the controller the torque actually applied (after an actuator limit)."""
        self.u = u_applied

    def describe(self) -> str:
        sw = "sgn" if self.boundary is None else f"sat(s/{self.boundary:g})"
        return f"{self.name}: k = {self.k:g} N m, {sw}, delta = {self.delta * 1e3:g} ms"


def _signature(cls) -> inspect.Signature:
    """``cls(model, /, *, <declared settings with their defaults>)``, for help() and editors."""
    params = [inspect.Parameter("model", inspect.Parameter.POSITIONAL_ONLY)]
    params += [inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default)
               for f in dataclasses.fields(cls.Settings)]
    return inspect.Signature(params)


SMC.__signature__ = _signature(SMC)


def extrapolation_weights(order: int, derivatives: str = "polynomial") -> np.ndarray:
    """Weights w_j with d_estimated = sum_j w_j d_average(T - j delta), j = 0..order: (14).

    (14) is the Taylor series sum_i delta^i d_average^(i)(T) / i!. The derivatives have to come
    from the past averages:

    * ``"polynomial"`` (default): d^(i)(T) is the i-th derivative at T of the polynomial through
      the last order+1 averages. Then (14) is exact for polynomial disturbances of that degree,
      equals Newton's backward extrapolation sum_i nabla^i, and the one-step prediction error
      of a sinusoid is |1 - exp(-j w delta)|^(order+1) = (2 sin(w delta / 2))^(order+1).
    * ``"backward"``: d^(i) = nabla^i / delta^i, the i-th backward difference, taken literally.
      The same as "polynomial" for orders 0 and 1; for order >= 2 it is only first-order
      accurate, because nabla^i estimates the derivative at T - i delta / 2, not at T.
    """
    if isinstance(order, bool) or order not in (0, 1, 2, 3):
        raise ControllerError(f"taylor_order must be 0, 1, 2 or 3, got {order!r}")
    if derivatives not in ("polynomial", "backward"):
        raise ControllerError(f"derivatives must be 'polynomial' or 'backward', got {derivatives!r}")
    w = np.zeros(order + 1)
    for i in range(order + 1):
        coef = 1.0 if derivatives == "polynomial" else 1.0 / factorial(i)
        for j in range(i + 1):
            w[j] += coef * (-1) ** j * comb(i, j)
    return w


@dataclasses.dataclass(frozen=True)
class SMCDESettings(SMCSettings):
    """The settings of :class:`SMCDE`: those of SMC and the estimator's (14)."""

    taylor_order: int = setting(defaults.TAYLOR_ORDER, kind="structure", type="int", lo=0, hi=3,
                                doc="n in (14), the Taylor order of the extrapolation")
    derivatives: str = setting("polynomial", kind="structure", type="str",
                               choices=("polynomial", "backward"),
                               doc="how the derivatives in (14) are formed "
                                   "(extrapolation_weights)")
    jump_threshold: float | None = setting(None, kind="number", unit="N m", positive=True,
                                           optional=True,
                                           doc="jump guard (notebook 06): order 0 after a jump "
                                               "of the averages larger than this; None: none")


class SMCDE(SMC):
    """Sliding mode controller with the disturbance estimator, (8)-(15).

    At each sample instant T = k delta (delta is both the control and the estimation period):

    1. s(T) and u_eq(T) from the measured state.
    2. The average of d over the last period, (13), written with the torque u(T - delta)
       actually held over that period::

           d_average(T) = (s(T) - s(T - delta)) / (g delta) - u(T - delta)
                          + (u_eq(T) + u_eq(T - delta)) / 2

       With u(T - delta) = u_eq(T - delta) - k switch(s(T - delta)) - d_estimated(T - delta)
       this is exactly (13): the switching term that enters is the one applied over the last
       period (sgn or the saturation, whichever is in use), and X_c(T) = -(u_eq(T) -
       u_eq(T - delta)) / 2 is the trapezoid for the integral of u_eq in (11). Written this way
       it stays right when an actuator limit clips u.
    3. d_estimated for the next period by (14), from the last taylor_order + 1 averages
       (:func:`extrapolation_weights`). Start-up: at the first sample there is no average and
       d_estimated = 0; while fewer than taylor_order + 1 averages exist the order is lowered to
       what the history allows.
    4. u = u_eq(T) - k switch(s(T)) - d_estimated, (15), held until T + delta.

    d_average(T) is the mean of d over [T - delta, T), so it lags d by about delta / 2; the
    extrapolation predicts the mean over the coming period [T, T + delta), which is what the held
    estimate has to cancel.

    Parameters
    ----------
    model, c, k, boundary, delta
        As for :class:`SMC` (keyword-only after the model, declared in
        :class:`SMCDESettings`).
    taylor_order : int
        n in (14): 0, 1, 2 or 3.
    derivatives : {"polynomial", "backward"}
        How the derivatives in (14) are formed; see :func:`extrapolation_weights`.
    jump_threshold : float or None
        Past the paper (notebook 06): a guard against the overshoot of the Taylor extrapolation
        at a step. When two successive averages differ by more than this [N m], the estimate
        falls back to order 0 (the latest average) until the history holds no such jump.
        None (default) is the paper's estimator.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> cm = fl.control_model(fl.load_parameters("table1_calibrated"))
    >>> ctl = fl.SMCDE(cm, k=0.45, delta=1e-3, taylor_order=1, boundary=0.05)
    >>> ctl.describe()
    'SMCDE: k = 0.45 N m, sat(s/0.05), delta = 1 ms, Taylor order 1'
    >>> ctl.step([0.1, 0.0, 0.0, 0.0])        # torque [N m] held over the first period
    -0.45
    """

    name = "SMCDE"
    Settings = SMCDESettings
    memory = SMC.memory + ("history",)

    def configure(self, model: ArmModel, settings) -> None:
        super().configure(model, settings)
        self.taylor_order = settings.taylor_order
        self.derivatives = settings.derivatives
        self.jump_threshold = settings.jump_threshold
        self._weights = [tuple(float(w) for w in extrapolation_weights(n, self.derivatives))
                         for n in range(self.taylor_order + 1)]

    def reset(self) -> None:
        super().reset()
        self.history: list[float] = []       # past averages, newest first (at most order + 1)

    def _estimate(self, x, s: float, u_eq: float) -> None:
        d_avg = self._average(s, u_eq)
        hist = self.history
        hist.insert(0, d_avg)
        if len(hist) > self.taylor_order + 1:
            del hist[-1]
        order = len(hist) - 1
        w = self._weights[order]
        d_est = w[0] * hist[0]
        for j in range(1, order + 1):                                     # (14)
            d_est = d_est + w[j] * hist[j]
        jt = self.jump_threshold
        if jt is not None and order > 0:                                  # jump guard: order 0
            jump = abs(hist[0] - hist[1]) > jt
            for j in range(1, order):
                jump = jump | (abs(hist[j] - hist[j + 1]) > jt)
            d_est = where(jump, hist[0], d_est)
        self.d_est = d_est
        self.d_avg = d_avg

    def describe(self) -> str:
        guard = "" if self.jump_threshold is None else f", jump guard {self.jump_threshold:g} N m"
        return super().describe() + f", Taylor order {self.taylor_order}" + guard


class SMCPE(SMC):
    """Sliding mode control with perturbation estimation (Elmali and Olgac), for comparison.

    SMCPE estimates the perturbation from the equations of motion at the current sample, using
    the state *derivatives*: for x' = A x + B (u + d) the accelerations x2' and x4' are formed by
    backward differences of the measured velocities, and (Elmali & Olgac, Int. J. Control 56,
    1992, eq. psi_est = x''_calc - f(x) - b u(t - delta), applied to (3))::

        d_PE(T) = [c2 x2' + c4 (x4' + 2 zeta1 w1 x4 + w1^2 x3)] / (c2 + c4 phi_1'(0)) * I_t
                  - u(T - delta),
        x2' ~ (x2(T) - x2(T - delta)) / delta,   x4' ~ (x4(T) - x4(T - delta)) / delta.

    (The c_i-weighted combination is the perturbation as the sliding variable sees it: the same
    projection SMCDE uses.) The estimate is held over the next period, u = u_eq - k switch(s) -
    d_PE: no averaging, no extrapolation.
    """

    name = "SMCPE"
    memory = SMC.memory + ("_x_prev",)

    def configure(self, model: ArmModel, settings) -> None:
        super().configure(model, settings)
        self._w1, self._z1 = float(model.omega[0]), float(model.zeta[0])

    def reset(self) -> None:
        super().reset()
        self._x_prev = None

    def step(self, x) -> float:
        u = super().step(x)
        self._x_prev = (x[0], x[1], x[2], x[3])
        return u

    def _estimate(self, x, s: float, u_eq: float) -> None:
        _, c2, _, c4 = _surface_vector(self.settings.c)
        w, z = self._w1, self._z1
        a1 = (x[1] - self._x_prev[1]) / self.delta
        a3 = (x[3] - self._x_prev[3]) / self.delta
        g_d = c2 * a1 + c4 * (a3 + 2 * z * w * x[3] + w * w * x[2])
        self.d_est = self.d_avg = g_d / self.g - self.u


def design_surface(model: ArmModel, poles, c2: float = defaults.C_GRADIENT) -> SlidingSurface:
    """The surface whose sliding dynamics have the requested poles.

    The sliding poles are the zeros of c (sI - A)^-1 B. For the control model (3), with
    b1 = 1/I_t and b2 = phi_1'(0)/I_t, that numerator is

        b1 (c1 + c2 s)(s^2 + 2 zeta w s + w^2) + b2 s^2 (c3 + c4 s),

    a cubic whose coefficients are linear in c. Matching it to K (s - p1)(s - p2)(s - p3) gives
    four linear equations in c1, c3, c4 and K (= g, the input gain of s) for a given c2.

    Parameters
    ----------
    model : ArmModel
        The control model (rigid + one flexible mode).
    poles : 3 complex numbers
        Requested sliding-mode poles [1/s], in the open left half-plane, complex ones in
        conjugate pairs.
    c2 : float
        Scale of the surface (the paper's 0.8931 by default); s is defined up to a factor.

    Raises
    ------
    ControllerError
        For poles that are not three, not conjugate-closed, not stable, or that need g <= 0.
    """
    bad = ControllerError(f"poles must be three numbers [1/s] (complex ones in conjugate pairs), "
                          f"got {poles!r}")
    if isinstance(poles, (str, bytes, bool, dict)) or poles is None:
        raise bad
    try:
        p = np.asarray(poles, dtype=complex).reshape(-1)
    except (TypeError, ValueError):
        raise bad from None
    if p.size != 3:
        raise ControllerError(f"poles must be three numbers (the sliding dynamics are third order), got {p.size}")
    if not np.all(np.isfinite(p)) or np.any(p.real >= 0):
        raise ControllerError(f"poles must be finite and in the open left half-plane, got {p.tolist()}")
    fastest = 50.0 * float(model.omega[0])
    if np.max(np.abs(p)) > fastest:
        raise ControllerError(
            f"poles must be slower than {fastest:.0f} rad/s (50 omega_1), got |p| up to "
            f"{np.max(np.abs(p)):.3g} rad/s: the control model (3), with one flexible mode, "
            f"describes the arm only well below its higher modes, and such a surface would need "
            f"gradients of wildly different size")
    coeffs = np.poly(p)
    if np.max(np.abs(coeffs.imag)) > 1e-9 * np.max(np.abs(coeffs)):
        raise ControllerError("complex poles must come in conjugate pairs")
    _, a2, a1, a0 = coeffs.real
    c2 = _finite("c2", c2)
    It = model.total_inertia
    b1, b2 = 1.0 / It, model.slope_at_hub[0] / It
    w, z = model.omega[0], model.zeta[0]
    # unknowns [c1, c3, c4, K]; rows: s^3, s^2, s^1, s^0
    M = np.array([[0.0, 0.0, b2, -1.0],
                  [b1, b2, 0.0, -a2],
                  [2 * z * w * b1, 0.0, 0.0, -a1],
                  [w * w * b1, 0.0, 0.0, -a0]])
    rhs = -c2 * np.array([b1, 2 * z * w * b1, w * w * b1, 0.0])
    c1, c3, c4, K = np.linalg.solve(M, rhs)
    surf = SlidingSurface([c1, c2, c3, c4])
    try:
        surf.input_gain(model)
    except ControllerError:
        raise ControllerError(
            f"the poles {np.round(p, 4).tolist()} need c2 + c4 phi_1'(0) <= 0 (c = "
            f"{np.round([c1, c2, c3, c4], 4).tolist()}): no switching gain k > 0 can reach that "
            f"surface; choose slower poles or another c2") from None
    return surf


def damped_surface(model: ArmModel, zeta: float = 0.7, rigid_pole: float = -2.0,
                   c2: float = defaults.C_GRADIENT) -> SlidingSurface:
    """The designed surface of notebook 06: the paper's sliding pair kept at its natural
    frequency (the largest |pole| of the paper's gradients 0.8931 on ``model``) but given the
    damping ratio ``zeta``, and the rigid pole at ``rigid_pole`` [1/s], by :func:`design_surface`."""
    zeta = _finite("zeta", zeta, positive=True)
    if not zeta < 1:
        raise ControllerError(f"zeta must lie in (0, 1) for a complex pair, got {zeta!r}")
    rigid_pole = _finite("rigid_pole", rigid_pole)
    wn = float(np.abs(SlidingSurface(defaults.C_GRADIENT).sliding_poles(model)).max())
    pair = complex(-zeta * wn, wn * math.sqrt(1 - zeta**2))
    return design_surface(model, [rigid_pole, pair, pair.conjugate()], c2=c2)


for _cls in (SMC, SMCDE, SMCPE):
    register_controller(_cls)
