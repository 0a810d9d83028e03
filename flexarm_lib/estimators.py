"""SMCDE's successors: three disturbance estimators on the same sliding surface and u_eq.

Each controller here is the law (15), u = u_eq - k switch(s) - d_estimated, of
:class:`~flexarm_lib.controllers.SMCDE`; only the estimate differs. All three work on the
sliding variable, the one channel through which SMCDE sees the disturbance: from (7),

    s' = g (u - u_eq + d),        g = (c2 + c4 phi_1'(0)) / I_t,

so the increment of s over a period gives the period's average disturbance, d_average of (13)
(:meth:`~flexarm_lib.controllers.SMC._average`). SMCDE extrapolates the last averages with a
Taylor polynomial (14). The successors filter instead:

* :class:`DOB`, the disturbance observer (Ohnishi): the nominal inverse model gives
  d_average, a first-order Q-filter of bandwidth omega_q smooths it,
  d_est(T) = beta d_est(T - delta) + (1 - beta) d_average(T), beta = exp(-omega_q delta).
* :class:`ESO`, the linear extended state observer of ADRC (Gao): an observer of
  [s, d] on the model s' = g (v + d), d' = 0, with both poles at -omega_o (Gao's bandwidth
  parameterisation), discretised so that its poles are exp(-omega_o delta).
* :class:`UDE`, the uncertainty and disturbance estimator (Zhong and Rees): d_est = G_f * (s'/g -
  v) with G_f = 1 / (1 + T s), realised by integration (no derivative of s is formed), with
  T = 1 / omega_f, discretised by the forward Euler rule of its integral.

Each has one knob, ``bandwidth`` [rad/s] (omega_q, omega_o, omega_f), from the scenario field
``estimator_bandwidth``. For each, the estimate applied over the next period is a linear filter
of the averages, d_est(T) = P(z^-1) d_average(T), with P in :func:`prediction_filter`; the error
law of notebook 05 (:func:`~flexarm_lib.errorlaw.estimation_error_law`) holds for any P.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import defaults
from ._checks import finite_number
from .controllers import CONTROLLERS, SMC, ControllerError, SMCSettings, extrapolation_weights, register_controller
from .settings import setting

__all__ = ["DEFAULT_BANDWIDTH", "EstimatorSettings", "UDESettings", "DOB", "ESO", "UDE",
           "ESTIMATORS", "prediction_filter"]

#: default knob [rad/s] of the three successors (:data:`flexarm_lib.defaults.ESTIMATOR_BANDWIDTH`)
DEFAULT_BANDWIDTH = defaults.ESTIMATOR_BANDWIDTH


@dataclasses.dataclass(frozen=True)
class EstimatorSettings(SMCSettings):
    """The settings of :class:`DOB` and :class:`ESO`: those of SMC and the one knob."""

    bandwidth: float = setting(DEFAULT_BANDWIDTH, kind="number", unit="rad/s", positive=True,
                               scenario="estimator_bandwidth",
                               doc="the estimator's bandwidth (omega_q, omega_o, omega_f)")


@dataclasses.dataclass(frozen=True)
class UDESettings(EstimatorSettings):
    """The settings of :class:`UDE`; its integration rule needs bandwidth delta < 1."""

    def check(self) -> None:
        if not self.bandwidth * self.delta < 1:
            raise ControllerError(f"'bandwidth' must lie in (0, 1/delta) = (0, {1 / self.delta:g}) "
                                  f"rad/s for the UDE's integration rule, got {self.bandwidth:g}")


def _exp(v):
    """exp for a float setting, or an array over the cases of a batch."""
    return np.exp(v) if isinstance(v, np.ndarray) else math.exp(v)


class _FilteredEstimator(SMC):
    """SMC plus an estimator with one bandwidth knob [rad/s] (shared set-up of the three).

    A subclass gives ``pole(bandwidth, delta)``, the discrete pole its knob sets, and
    ``prediction(zinv, b)``, its filter of the averages P(z^-1) for that pole: the same two
    functions serve the law (``_estimate``) and the error law (:func:`prediction_filter`).
    """

    memory = SMC.memory + ("d_est",)
    Settings = EstimatorSettings

    def configure(self, model, settings) -> None:
        super().configure(model, settings)
        self.bandwidth = settings.bandwidth

    @staticmethod
    def pole(bandwidth, delta):
        """exp(-bandwidth delta): the continuous pole -bandwidth, sampled (floats or arrays)."""
        return _exp(-bandwidth * delta)

    def describe(self) -> str:
        return super().describe() + f", {self.knob_symbol} = {self.bandwidth:g} rad/s"


@register_controller
class DOB(_FilteredEstimator):
    """SMC with a disturbance observer: d_average of (13) through a first-order Q-filter.

    d_est(T) = b d_est(T - delta) + (1 - b) d_average(T), b = exp(-omega_q delta): the
    exact discretisation of Q(s) = omega_q / (s + omega_q) for an input held over each period.
    With omega_q -> infinity (b -> 0) it is SMCDE of Taylor order 0.

    Parameters
    ----------
    model, c, k, boundary, delta
        As for :class:`~flexarm_lib.controllers.SMC`.
    bandwidth : float
        omega_q, the Q-filter's bandwidth [rad/s], > 0.
    """

    name = "DOB"
    knob_symbol = "omega_q"

    @staticmethod
    def prediction(zinv, b):
        """P(z^-1) = (1 - b) / (1 - b z^-1)."""
        return (1 - b) / (1 - b * zinv)

    def _estimate(self, x, s, u_eq) -> None:
        b = self.pole(self.bandwidth, self.delta)
        self.d_avg = d_avg = self._average(s, u_eq)
        self.d_est = b * self.d_est + (1 - b) * d_avg


@register_controller
class ESO(_FilteredEstimator):
    """SMC with the linear extended state observer of ADRC, on the sliding variable.

    The observer of z = [s_hat, d_est] for s' = g (v + d), d' = 0, v = u - u_eq, run at each
    sample T with the torque of the last period (u_eq by the trapezoid, as in (13))::

        s_pred = s_hat + g delta (v + d_est),   e = s(T) - s_pred,
        s_hat  = s_pred + l1 e,                 d_est = d_est + l2 e,

    with l1 = 1 - p^2, l2 = (1 - p)^2 / (g delta): the two poles of the error dynamics at
    p = exp(-omega_o delta), the images of Gao's double pole at -omega_o. As omega_o -> infinity
    (p -> 0, a deadbeat observer) d_est is the last d_average: SMCDE of Taylor order 0.

    Parameters
    ----------
    model, c, k, boundary, delta
        As for :class:`~flexarm_lib.controllers.SMC`.
    bandwidth : float
        omega_o, the observer bandwidth [rad/s], > 0.
    """

    name = "ESO"
    knob_symbol = "omega_o"
    memory = _FilteredEstimator.memory + ("s_hat",)

    @staticmethod
    def prediction(zinv, p):
        """P(z^-1) = (1 - p)^2 / (1 - p z^-1)^2 (the two update equations, s_hat eliminated)."""
        return (1 - p) ** 2 / (1 - p * zinv) ** 2

    def reset(self) -> None:
        super().reset()
        self.s_hat = 0.0

    def _estimate(self, x, s, u_eq) -> None:
        p = self.pole(self.bandwidth, self.delta)
        gd = self.g * self.delta
        s_hat = self.s if self.k_step == 1 else self.s_hat       # the observer starts on s(0)
        v = self.u - 0.5 * (u_eq + self.u_eq)
        e = s - (s_hat + gd * (v + self.d_est))
        self.s_hat = s - p * p * e                               # s_pred + (1 - p^2) e
        self.d_est = self.d_est + (1 - p) ** 2 / gd * e
        self.d_avg = self._average(s, u_eq)


@register_controller
class UDE(DOB):
    """SMC with the uncertainty and disturbance estimator, filter G_f = 1 / (1 + T s).

    The UDE estimate d_est = G_f * (s'/g - v) is realised by integration, without forming s'
    (Zhong and Rees)::

        d_est(t) = ((s(t) - s(0)) / g - integral_0^t (v + d_est) dt) / T,

    whose forward-Euler rule over one period is d_est(T) = d_est(T - delta) + (delta / T)
    (d_average(T) - d_est(T - delta)): the DOB's update with the pole b = 1 - delta / T instead
    of exp(-delta / T), which is why it is a subclass. T = 1 / omega_f; omega_f delta must be < 1
    (else the rule overshoots each period).

    Parameters
    ----------
    model, c, k, boundary, delta
        As for :class:`~flexarm_lib.controllers.SMC`.
    bandwidth : float
        omega_f = 1 / T [rad/s], in (0, 1 / delta).
    """

    name = "UDE"
    knob_symbol = "omega_f"

    Settings = UDESettings

    @staticmethod
    def pole(bandwidth, delta):
        """1 - bandwidth delta: the forward-Euler rule of the UDE's integral."""
        return 1 - bandwidth * delta


#: the estimators compared in notebook 07, by controller name
ESTIMATORS = ("SMCDE", "DOB", "ESO", "UDE")


def prediction_filter(name: str, zinv, delta: float, taylor_order: int = 1,
                      derivatives: str = "polynomial", bandwidth: float = DEFAULT_BANDWIDTH):
    """P(z^-1): the estimate held over the next period as a filter of the averages,
    d_est(T) = P(z^-1) d_average(T), evaluated at ``zinv`` (e.g. exp(-j omega delta)).

    SMCDE: sum_j w_j z^-j (14). DOB: (1 - b) / (1 - b z^-1), b = exp(-omega_q delta).
    UDE: the same with b = 1 - omega_f delta. ESO: (1 - p)^2 / (1 - p z^-1)^2, p = exp(-omega_o
    delta) (from the observer's two update equations, eliminating s_hat). All have P(1) = 1: a
    constant disturbance is estimated exactly in steady state.
    """
    zinv = np.asarray(zinv, dtype=complex)
    delta = np.asarray(delta, dtype=float)
    if name == "SMCDE":
        w = extrapolation_weights(taylor_order, derivatives)
        return sum(wj * zinv**j for j, wj in enumerate(w))
    if name in ESTIMATORS:
        cls = CONTROLLERS[name]
        bw = finite_number("bandwidth", bandwidth, ControllerError, positive=True, unit="rad/s")
        return cls.prediction(zinv, cls.pole(bw, delta))
    raise ControllerError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {name!r}")
