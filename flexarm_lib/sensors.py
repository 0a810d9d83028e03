"""Sensors as on the paper's rig (Fig. 2), and the states the controller rebuilds from them.

* an optical encoder on the hub: the hub angle y_theta = q0 + sum phi_i'(0) q_i, quantised to
  2 pi / counts;
* a piezofilm strain sensor at x_s near the root: bending strain eps = -(h/2) w''(x_s)
  = -(h/2) sum phi_i''(x_s) q_i, through a first-order analog low-pass filter (the paper's
  "analog filter to eliminate high-frequency components"), plus seeded white noise at the ADC;
* the controller's states, rebuilt under the control model's one-mode assumption:
  q1 = eps / (-(h/2) phi_1''(x_s)), q0 = y_theta - phi_1'(0) q1, and the two velocities by
  backward differences over one sample.

Why finite differences and not an observer: the paper's rig differentiates its two signals, and
the question the paper raises (estimators with or without state derivatives under noise) only
exists when the derivatives are formed from noisy samples. An observer would filter the noise
for every estimator alike.

The filter is advanced once per sample on the current sample, f(T) = a f(T - delta) + (1 - a)
eps(T) with a = exp(-2 pi f_c delta): the continuous filter's pole, and no extra sample of delay
(its transfer function (1 - a) z / (z - a) lags a little *less* than the continuous filter's:
26.7 against 27.4 degrees at 4.15 Hz for an 8 Hz cutoff at delta = 1 ms, notebook 07).

:class:`RigObserver` (notebook 07) replaces the rebuilt states by a Kalman filter that models
this filter, a disturbance state and mode 2: the estimate with which the rig's loop works.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg

from ._checks import finite_number, instance, integer
from .exceptions import FlexarmError
from .metrics import _window_mask
from .models import ArmModel, arm_model

__all__ = ["SensorError", "SensorSpec", "SensorChain", "RigObserver", "modal_rms",
           "simulate_with_sensors", "sensor_chain", "QUANTISED_NOTE"]

#: The line a notebook prints above the numbers of a run with a quantised encoder. Such a run is
#: one realisation of the rounding: a last-bit difference in a sum (a NumPy or SciPy build other
#: than the lock file's: SciPy's matrix exponential, NumPy's hyperbolic functions) moves the
#: angle across an encoder count a sample earlier or later, and from there the run, by a few per
#: cent (notebook 07); the same builds on another CPU do it too. The notebook tests mask the
#: output from this line on (tests/nbval_sanitize.cfg), and the claims are checked in cells of
#: their own.
QUANTISED_NOTE = "[quantised encoder: one realisation of the rounding; read two digits]"


class SensorError(FlexarmError):
    """A sensor setting outside its allowed range."""


@dataclasses.dataclass(frozen=True)
class SensorSpec:
    """Sensor settings (SI units).

    Parameters
    ----------
    encoder_counts : int
        Encoder counts per hub revolution (quantisation 2 pi / counts rad); 0 for a perfect angle.
    strain_location : float
        Position x_s of the strain sensor from the hub [m], in (0, l).
    filter_cutoff_hz : float or None
        Cutoff of the first-order analog low-pass on the strain [Hz]; None for no filter.
    strain_noise : float
        Standard deviation of the white noise on the strain reading [strain, m/m], >= 0.
    angle_noise : float
        Standard deviation of extra white noise on the angle [rad], >= 0.
    seed : int
        Seed of the noise generator (runs are reproducible), 0..2**32 - 1.
    velocity : {"observer", "difference", "rig"}
        How the controller's velocities are rebuilt by default for these sensors, the default of
        :func:`simulate_with_sensors`: "observer" (the one-mode Kalman filter of
        :class:`SensorChain`), "difference" (backward differences), "rig" (the
        :class:`RigObserver` that knows the filter and mode 2). :meth:`rig` sets "rig", the
        only one of the three that works with the rig's 8 Hz filter (notebook 07).
    """

    encoder_counts: int = 40000
    strain_location: float = 0.02
    filter_cutoff_hz: float | None = 100.0
    strain_noise: float = 0.0
    angle_noise: float = 0.0
    seed: int = 0
    velocity: str = "observer"

    @classmethod
    def rig(cls, encoder_lines: int = 1024, adc_bits: int = 12, strain_full_scale: float = 1e-4,
            filter_cutoff_hz: float = 8.0, noise_factor: float = 1.0, seed: int = 0) -> "SensorSpec":
        """The sensors of a teaching lab's rig, the realistic loop of notebook 07.

        * an incremental encoder of ``encoder_lines`` lines read in quadrature: 4 x lines
          counts/rev (1024 lines: 4096 counts, 1.5 mrad);
        * the piezofilm strain through a charge amplifier into an ``adc_bits`` ADC whose range
          +/- ``strain_full_scale`` covers the largest root strain of the course's runs (about
          5e-5 in Fig. 5) with a factor of two to spare; the noise is one least significant bit,
          2 strain_full_scale / 2^bits (the quantisation alone is 1/sqrt(12) of it, the rest is
          the amplifier and the film), times ``noise_factor``;
        * a first-order analog filter at ``filter_cutoff_hz``: 8 Hz lies between mode 1 (4.15 Hz)
          and mode 2 (12.3 Hz), near their geometric mean (7.2 Hz);
        * ``velocity="rig"``: :func:`simulate_with_sensors` rebuilds the state with the
          :class:`RigObserver` by default, the loop of notebook 07 (the one-mode observer
          diverges behind this filter).

        Examples
        --------
        >>> import numpy as np
        >>> import flexarm_lib as fl
        >>> p = fl.load_parameters("table1_calibrated")
        >>> plant, cm = fl.arm_model(p, 3), fl.control_model(p)
        >>> x0 = np.zeros(plant.n_states); x0[0] = 0.1
        >>> r = fl.simulate_with_sensors(plant, cm, fl.SMCDE(cm, boundary=0.05), fl.SensorSpec.rig(),
        ...                              2.0, x0, fl.sine_disturbance(0.5, 4.15))
        >>> bool(r.metrics(window=(1.0, 2.0))["vibration_rms"] < 0.01)     # [m]: the loop works
        True
        """
        lsb = 2 * finite_number("strain_full_scale", strain_full_scale, SensorError, positive=True) \
            / 2 ** integer("adc_bits", adc_bits, 8, 24, SensorError)
        return cls(encoder_counts=4 * integer("encoder_lines", encoder_lines, 1, 10**7, SensorError),
                   filter_cutoff_hz=filter_cutoff_hz,
                   strain_noise=lsb * finite_number("noise_factor", noise_factor, SensorError,
                                                    nonnegative=True),
                   seed=seed, velocity="rig")

    def __post_init__(self):
        set_ = lambda name, v: object.__setattr__(self, name, v)
        set_("encoder_counts", integer("encoder_counts", self.encoder_counts, 0, 10**9, SensorError))
        set_("strain_location", finite_number("strain_location", self.strain_location, SensorError,
                                              positive=True, unit="m (from the hub, inside the arm)"))
        for name in ("strain_noise", "angle_noise"):
            set_(name, finite_number(name, getattr(self, name), SensorError, nonnegative=True,
                                     unit="strain" if name == "strain_noise" else "rad"))
        if self.filter_cutoff_hz is not None:
            set_("filter_cutoff_hz", finite_number("filter_cutoff_hz", self.filter_cutoff_hz,
                                                   SensorError, positive=True, unit="Hz (or None)"))
        if self.seed is None:
            raise SensorError("seed must be an integer in 0..2**32 - 1: runs with noise are "
                              "reproducible only with a fixed seed (for a fresh realisation pass "
                              "a new integer, e.g. secrets.randbelow(2**32))")
        set_("seed", integer("seed", self.seed, 0, 2**32 - 1, SensorError))
        if self.velocity not in ("observer", "difference", "rig"):
            raise SensorError(f"velocity must be 'observer', 'difference' or 'rig', got {self.velocity!r}")


def _strain_row(model: ArmModel, x_s: float) -> np.ndarray:
    """The row r with strain = r . x at x_s [m] for ``model``'s state: -(h/2) phi_i''(x_s) on each
    modal coordinate q_i, 0 elsewhere."""
    row = np.zeros(model.n_states)
    row[2::2] = -(model.params.thickness / 2) * model.modes.curvature(np.array([x_s]))[:, 0]
    return row


def _kalman_gain(F, H, Q, R) -> np.ndarray:
    """The steady-state Kalman gain (current-estimate form) of x+ = F x + w, y = H x + v."""
    P = scipy.linalg.solve_discrete_are(F.T, H.T, Q, R)
    return P @ H.T @ np.linalg.inv(H @ P @ H.T + R)


class SensorChain:
    """``measure(k, x, u_applied)`` for :func:`~flexarm_lib.simulator.simulate`: the controller's
    view of the state, rebuilt from the encoder and the filtered, noisy strain. It needs nothing
    from the controller: the observer's prediction uses the applied torque simulate passes.

    Parameters
    ----------
    plant : ArmModel
        The simulated arm (its modes give the sensors' output rows).
    control : ArmModel
        The control model the states are rebuilt for (phi_1'(0), phi_1''(x_s)).
    spec : SensorSpec
    delta : float
        Sampling period [s].
    velocity : {"observer", "difference"}
        The velocities from the one-mode Kalman filter, or from backward differences.
    disturbance_intensity : float
        The observer's process noise: the unknown torque as white noise of intensity q_d
        [N^2 m^2 / s] (per sample, variance q_d delta), the same unit as :class:`RigObserver`'s.
        The default 1000 N^2 m^2/s (1 N^2 m^2 per sample at delta = 1 ms) makes a fast observer
        that trusts the measurements; :func:`simulate_with_sensors` uses 0.1 N^2 m^2/s.
    """

    memory = ("filtered", "xhat", "prev")
    #: the ``velocity`` settings this class implements
    VELOCITIES = ("observer", "difference")

    def __init__(self, plant: ArmModel, control: ArmModel, spec: SensorSpec, delta: float,
                 velocity: str = "observer", disturbance_intensity: float = 1000.0):
        instance("plant", plant, ArmModel, SensorError, "an ArmModel (arm_model(params, n))")
        instance("control", control, ArmModel, SensorError, "the control model (control_model(params))")
        instance("spec", spec, SensorSpec, SensorError, "a SensorSpec (e.g. SensorSpec.rig())")
        delta = finite_number("delta", delta, SensorError, lo=1e-6, hi=1.0, unit="s")
        if velocity == "observer":
            disturbance_intensity = finite_number("disturbance_intensity", disturbance_intensity,
                                                  SensorError, positive=True, unit="N^2 m^2/s")
        l = plant.params.length
        if not 0 < spec.strain_location < l:
            raise SensorError(f"strain_location must lie in (0, {l}) m, got {spec.strain_location!r}")
        self.spec, self.delta = spec, float(delta)
        self.row_angle = plant.C[1].copy()
        self.row_strain = _strain_row(plant, spec.strain_location)
        self.strain_per_q1 = _strain_row(control, spec.strain_location)[2]
        self.slope1 = control.slope_at_hub[0]
        self.resolution = 0.0 if spec.encoder_counts == 0 else 2 * math.pi / spec.encoder_counts
        self.alpha = 0.0 if spec.filter_cutoff_hz is None else \
            math.exp(-2 * math.pi * spec.filter_cutoff_hz * self.delta)
        if velocity not in self.VELOCITIES:
            raise SensorError(f"velocity must be {' or '.join(map(repr, self.VELOCITIES))} for "
                              f"{type(self).__name__}, got {velocity!r}")
        self.velocity = velocity
        if velocity == "observer":
            self._design_observer(control, disturbance_intensity)
        self.reset()

    def _design_observer(self, control: ArmModel, qd: float) -> None:
        """Steady-state Kalman filter on the control model (3), measurements [q0, q1] rebuilt
        from the sensors; the unknown disturbance is its process noise (intensity qd
        [N^2 m^2 / s], variance qd delta per sample), the sensor noise its measurement noise."""
        from .simulator import zoh
        Phi, Gam = zoh(control.A, control.B, self.delta)
        C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
        r_angle = max(self.resolution**2 / 12 + self.spec.angle_noise**2, 1e-14)
        r_q1 = max((self.spec.strain_noise / self.strain_per_q1) ** 2, 1e-14)
        R = np.diag([r_angle + self.slope1**2 * r_q1, r_q1])
        Q = qd * self.delta * np.outer(Gam, Gam) + 1e-14 * np.eye(4)
        self.obs = (Phi, Gam, C, _kalman_gain(Phi, C, Q, R))

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.spec.seed)
        self.filtered = None
        self.prev = None
        self.xhat = None

    def read(self, x) -> tuple[float, float]:
        """(encoder angle [rad], strain reading [-]) for the full plant state x."""
        angle = float(self.row_angle @ x) + self.spec.angle_noise * self.rng.standard_normal()
        if self.resolution:
            angle = round(angle / self.resolution) * self.resolution
        strain = float(self.row_strain @ x)
        if self.filtered is None:
            self.filtered = strain
        self.filtered = self.alpha * self.filtered + (1 - self.alpha) * strain
        return angle, self.filtered + self.spec.strain_noise * self.rng.standard_normal()

    def __call__(self, k: int, x, u_applied: float = 0.0) -> tuple[float, float, float, float]:
        """The controller's four states at sample k from the full plant state x; the observer
        predicts with ``u_applied``, the torque applied over the last period (simulate passes
        it), not with anything read from the controller."""
        angle, strain = self.read(x)
        q1 = strain / self.strain_per_q1
        q0 = angle - self.slope1 * q1
        if self.velocity == "observer":
            y = np.array([q0, q1])
            Phi, Gam, C, M = self.obs
            if self.xhat is None:
                self.xhat = np.array([q0, 0.0, q1, 0.0])
            else:
                pred = Phi @ self.xhat + Gam * u_applied
                self.xhat = pred + M @ (y - C @ pred)
            return tuple(float(v) for v in self.xhat)
        if self.prev is None:
            v0 = v1 = 0.0
        else:
            v0 = (q0 - self.prev[0]) / self.delta
            v1 = (q1 - self.prev[1]) / self.delta
        self.prev = (q0, q1)
        return (q0, v0, q1, v1)


class RigObserver(SensorChain):
    """The realistic loop's state estimate (notebook 07): a steady-state Kalman filter that
    knows the analog filter, models the disturbance, and carries mode 2.

    Its model, per sample: the arm on a design model of the rigid mode and ``design_modes``
    flexible modes (default 2: mode 2 at 12.3 Hz lies too close to the 10 Hz disturbance for
    any filter to separate them, notebook 07), driven by the applied torque plus a disturbance
    state d (a random walk of intensity ``disturbance_intensity`` [N^2 m^2 / s]), and the strain
    filter's state f, advanced as the :class:`SensorChain` does. Measurements: the encoder angle
    (variance: quantisation resolution^2 / 12 plus angle noise) and the filtered strain (variance:
    the strain noise). Modes above ``design_modes`` are left to the filter. The controller gets
    the first four estimated states [q0, q0', q1, q1'].

    Parameters
    ----------
    plant, control, spec, delta
        As for :class:`SensorChain`.
    design_modes : int
        Flexible modes in the observer's model, 1..plant modes.
    disturbance_intensity : float
        Random-walk intensity of the disturbance state [N^2 m^2 / s], > 0.
    """

    memory = ("filtered", "xi")
    VELOCITIES = ("rig",)

    def __init__(self, plant: ArmModel, control: ArmModel, spec: SensorSpec, delta: float,
                 design_modes: int = 2, disturbance_intensity: float = 0.1):
        super().__init__(plant, control, spec, delta, velocity="rig")
        self.design_modes = integer("design_modes", design_modes, 1, plant.n_modes, SensorError)
        qd = finite_number("disturbance_intensity", disturbance_intensity, SensorError, positive=True,
                           unit="N^2 m^2/s")
        from .simulator import zoh
        om = arm_model(control.params, self.design_modes) if self.design_modes > 1 else control
        nm = om.n_states
        Phi, Gam = zoh(om.A, om.B, self.delta)
        srow = _strain_row(om, spec.strain_location)
        a = self.alpha
        n = nm + 2                                  # [x (nm), d, f(T - delta)]
        F = np.zeros((n, n))
        F[:nm, :nm], F[:nm, nm], F[nm, nm] = Phi, Gam, 1.0
        F[nm + 1, :nm], F[nm + 1, nm + 1] = (1 - a) * srow, a
        G = np.r_[Gam, 0.0, 0.0]
        H = np.zeros((2, n))
        H[0, :nm] = om.C[1]
        H[1, :nm], H[1, nm + 1] = (1 - a) * srow, a
        r_angle = self.resolution**2 / 12 + spec.angle_noise**2 + 1e-16
        r_strain = spec.strain_noise**2 + 1e-20
        R = np.diag([r_angle, r_strain])
        Q = 1e-14 * np.eye(n)
        Q[nm, nm] = qd * self.delta
        self.rig = (F, G, H, _kalman_gain(F, H, Q, R))
        self.design_model = om

    def reset(self) -> None:
        super().reset()
        self.xi = None

    @property
    def disturbance_estimate(self) -> float:
        """The observer's own estimate of d [N m] (no controller here uses it: notebook 07)."""
        return math.nan if self.xi is None else float(self.xi[self.design_model.n_states])

    def __call__(self, k: int, x, u_applied: float = 0.0) -> tuple[float, float, float, float]:
        angle, strain = self.read(x)
        F, G, H, L = self.rig
        if self.xi is None:                         # start at rest at the measured angle
            self.xi = np.zeros(len(G))
            self.xi[0], self.xi[-1] = angle, strain
        else:
            pred = F @ self.xi + G * u_applied
            self.xi = pred + L @ (np.array([angle, strain]) - H @ pred)
        xi = self.xi
        return (float(xi[0]), float(xi[1]), float(xi[2]), float(xi[3]))


def modal_rms(result, plant: ArmModel, window=None) -> np.ndarray:
    """RMS [m] of each flexible mode's contribution phi_i(l) q_i to the tip, over a window."""
    t = result.t
    mask = _window_mask(t, window)
    q = result.x[mask][:, 2::2]
    return np.sqrt(np.mean((q * plant.tip_deflection) ** 2, axis=0))


def simulate_with_sensors(plant: ArmModel, control: ArmModel, controller, spec: SensorSpec,
                          t_final: float, x0, disturbance=None, velocity: str | None = None,
                          disturbance_intensity: float = 0.1, design_modes: int = 2,
                          **kwargs):
    """:func:`~flexarm_lib.simulator.simulate` with the controller seeing the rig's sensors.

    Builds the :class:`SensorChain` for ``controller`` (its delta; simulate passes the applied
    torque for the observer) and passes it as ``measure``; ``velocity="rig"`` builds the
    :class:`RigObserver` of notebook 07 instead.

    Parameters
    ----------
    plant, control : ArmModel
        The simulated arm and the control model the states are rebuilt for.
    controller : DigitalController
    spec : SensorSpec
    t_final, x0, disturbance
        As for :func:`~flexarm_lib.simulator.simulate`.
    velocity : {"observer", "difference", "rig"}, optional
        How the velocities are rebuilt; default ``spec.velocity`` ("rig" for
        :meth:`SensorSpec.rig`, so the obvious call gives the loop that works).
    disturbance_intensity : float
        The observer's process noise [N^2 m^2 / s], the same unit for both observers
        (default 0.1); unused with ``velocity="difference"``.
    design_modes : int
        The RigObserver's flexible modes (ignored by the other chains).

    Raises
    ------
    SimulationError
        If the loop diverges.
    """
    from .simulator import simulate
    chain = sensor_chain(plant, control, spec, controller.delta, velocity, disturbance_intensity,
                         design_modes)
    return simulate(plant, controller, t_final, x0, disturbance, measure=chain, **kwargs)


def sensor_chain(plant: ArmModel, control: ArmModel, spec: SensorSpec, delta: float,
                 velocity: str | None = None, disturbance_intensity: float = 0.1,
                 design_modes: int = 2):
    """The measurement of a loop with the rig's sensors: a :class:`RigObserver` for
    ``velocity="rig"``, else a :class:`SensorChain` (default ``spec.velocity``), for sampling
    period ``delta`` [s]. What :func:`simulate_with_sensors`, a scenario's ``sensors`` and a
    batch's build, each a new chain (its own noise generator, seeded by ``spec.seed``)."""
    instance("spec", spec, SensorSpec, SensorError, "a SensorSpec (e.g. SensorSpec.rig())")
    velocity = spec.velocity if velocity is None else velocity
    if velocity == "rig":
        return RigObserver(plant, control, spec, delta, design_modes=design_modes,
                           disturbance_intensity=disturbance_intensity)
    return SensorChain(plant, control, spec, delta, velocity=velocity,
                       disturbance_intensity=disturbance_intensity)
