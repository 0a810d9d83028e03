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

The filter is advanced once per sample with the strain held over the period (its exact
discretisation for a held input): at delta = 1 ms and a 100 Hz cutoff that adds about half a
sample of delay to the filter's own lag, which is stated rather than hidden.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg

from .exceptions import FlexarmError
from .models import ArmModel

__all__ = ["SensorError", "SensorSpec", "SensorChain", "modal_rms",
           "simulate_with_sensors"]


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
        Seed of the noise generator (runs are reproducible).
    """

    encoder_counts: int = 40000
    strain_location: float = 0.02
    filter_cutoff_hz: float | None = 100.0
    strain_noise: float = 0.0
    angle_noise: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if not (isinstance(self.encoder_counts, (int, np.integer)) and self.encoder_counts >= 0):
            raise SensorError(f"encoder_counts must be an integer >= 0, got {self.encoder_counts!r}")
        for name in ("strain_noise", "angle_noise"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise SensorError(f"{name} must be finite and >= 0, got {v!r}")
        cutoff = self.filter_cutoff_hz
        if cutoff is not None and not (math.isfinite(cutoff) and cutoff > 0):
            raise SensorError(f"filter_cutoff_hz must be > 0 Hz or None, got {self.filter_cutoff_hz!r}")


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
    """

    def __init__(self, plant: ArmModel, control: ArmModel, spec: SensorSpec, delta: float,
                 velocity: str = "observer", disturbance_intensity: float = 1.0):
        l = plant.params.length
        if not 0 < spec.strain_location < l:
            raise SensorError(f"strain_location must lie in (0, {l}) m, got {spec.strain_location!r}")
        self.spec, self.delta = spec, float(delta)
        h = plant.params.thickness
        xs = np.array([spec.strain_location])
        n = plant.n_states
        self.row_angle = plant.C[1].copy()
        self.row_strain = np.zeros(n)
        self.row_strain[2::2] = -(h / 2) * plant.modes.curvature(xs)[:, 0]
        self.strain_per_q1 = -(h / 2) * control.modes.curvature(xs)[0, 0]
        self.slope1 = control.slope_at_hub[0]
        self.resolution = 0.0 if spec.encoder_counts == 0 else 2 * math.pi / spec.encoder_counts
        self.alpha = 0.0 if spec.filter_cutoff_hz is None else \
            math.exp(-2 * math.pi * spec.filter_cutoff_hz * self.delta)
        if velocity not in ("observer", "difference"):
            raise SensorError(f"velocity must be 'observer' or 'difference', got {velocity!r}")
        self.velocity = velocity
        if velocity == "observer":
            self._design_observer(control, disturbance_intensity)
        self.reset()

    def _design_observer(self, control: ArmModel, qd: float) -> None:
        """Steady-state Kalman filter on the control model (3), measurements [q0, q1] rebuilt
        from the sensors; the unknown disturbance is its process noise (intensity qd [N^2 m^2]
        per sample), the sensor noise its measurement noise."""
        from .simulator import zoh
        Phi, Gam = zoh(control.A, control.B, self.delta)
        C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
        r_angle = max(self.resolution**2 / 12 + self.spec.angle_noise**2, 1e-14)
        r_q1 = max((self.spec.strain_noise / self.strain_per_q1) ** 2, 1e-14)
        R = np.diag([r_angle + self.slope1**2 * r_q1, r_q1])
        Q = qd * np.outer(Gam, Gam) + 1e-14 * np.eye(4)
        P = scipy.linalg.solve_discrete_are(Phi.T, C.T, Q, R)
        self.obs = (Phi, Gam, C, P @ C.T @ np.linalg.inv(C @ P @ C.T + R))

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


def modal_rms(result, plant: ArmModel, window=None) -> np.ndarray:
    """RMS [m] of each flexible mode's contribution phi_i(l) q_i to the tip, over a window."""
    t = result.t
    mask = np.ones_like(t, bool) if window is None else (t >= window[0]) & (t < window[1])
    q = result.x[mask][:, 2::2]
    return np.sqrt(np.mean((q * plant.tip_deflection) ** 2, axis=0))


def simulate_with_sensors(plant: ArmModel, control: ArmModel, controller, spec: SensorSpec,
                          t_final: float, x0, disturbance=None, velocity: str = "observer",
                          disturbance_intensity: float = 1e-4, **kwargs):
    """:func:`~flexarm_lib.simulator.simulate` with the controller seeing the rig's sensors.

    Builds the :class:`SensorChain` for ``controller`` (its delta; simulate passes the applied torque for the
    observer) and passes it as ``measure``. Raises SimulationError if the loop diverges.
    """
    from .simulator import simulate
    chain = SensorChain(plant, control, spec, controller.delta, velocity=velocity,
                        disturbance_intensity=disturbance_intensity)
    return simulate(plant, controller, t_final, x0, disturbance, measure=chain, **kwargs)
