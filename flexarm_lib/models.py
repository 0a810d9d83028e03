"""State-space models of the arm: the n-mode model (1)-(2) and the control model (3).

State order (paper's x): x = [q0, q0_dot, q1, q1_dot, ..., qn, qn_dot], with q0 the rigid
rotation [rad] and q_i the modal coordinates of :func:`~flexarm_lib.modes.hub_beam_modes`.
Input: the hub torque u + d [N m] (the disturbance d enters through the same input, as in (3)).
Outputs: tip position y_t = l q0 + sum phi_i(l) q_i [m] and hub angle
y_theta = q0 + sum phi_i'(0) q_i [rad] (the second row of C with the erratum fixed).
"""
from __future__ import annotations

import dataclasses

import control as ct
import numpy as np

from ._checks import finite_number, freeze_arrays, instance, real_array
from .modes import ModeSet, hub_beam_modes
from .parameters import ArmParameters, ParameterError

__all__ = ["ArmModel", "arm_model", "control_model", "participation", "perturbed_model",
           "flexible_frequency_response"]


@dataclasses.dataclass(frozen=True)
class ArmModel:
    """A linear model of the hub-beam arm, x' = A x + B (u + d), y = C x  ((1)-(3)).

    Attributes
    ----------
    params : ArmParameters
    omega, zeta : ndarray, shape (n,)
        Natural frequencies [rad/s] and damping ratios of the flexible modes in the model.
    slope_at_hub, tip_deflection : ndarray, shape (n,)
        phi_i'(0) and phi_i(l) of the same modes.
    total_inertia : float
        I_t [kg m^2].
    A, B, C : ndarray
        (2n+2, 2n+2), (2n+2, 1), (2, 2n+2).
    modes : ModeSet
        The hub-beam modes the shapes came from.
    kind : str
        ``"n-mode"`` (frequencies from the hub-beam modes) or ``"control"`` (paper's (3),
        identified omega_1 and zeta_1).
    """

    params: ArmParameters
    omega: np.ndarray
    zeta: np.ndarray
    slope_at_hub: np.ndarray
    tip_deflection: np.ndarray
    total_inertia: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    modes: ModeSet
    kind: str

    def __post_init__(self):
        freeze_arrays(self)        # shared by the scenarios' cache: read-only (see freeze_arrays)

    @property
    def n_modes(self) -> int:
        """Number of flexible modes n (the state has 2n + 2 entries)."""
        return len(self.omega)

    @property
    def n_states(self) -> int:
        return 2 * self.n_modes + 2

    @property
    def state_names(self) -> list[str]:
        names = []
        for i in range(self.n_modes + 1):
            names += [f"q{i}", f"q{i}_dot"]
        return names

    @property
    def ss(self) -> ct.StateSpace:
        """The model as a python-control StateSpace with named signals."""
        return ct.ss(self.A, self.B, self.C, np.zeros((2, 1)), states=self.state_names,
                     inputs=["torque"], outputs=["tip", "hub_angle"],
                     name=f"{self.kind}_{self.n_modes}")

    def poles(self) -> np.ndarray:
        """Eigenvalues of A [rad/s]: a double pole at 0 (rigid) and -zeta w +/- j w sqrt(1-zeta^2)."""
        return self.ss.poles()

    def tip_residues(self) -> np.ndarray:
        """phi_i(l) phi_i'(0) / I_t: the residue of mode i in the torque-to-tip transfer function."""
        return self.tip_deflection * self.slope_at_hub / self.total_inertia


def _assemble(params, omega, zeta, slope, tip, modes, kind) -> ArmModel:
    n = len(omega)
    nx = 2 * n + 2
    A = np.zeros((nx, nx))
    A[0, 1] = 1.0
    B = np.zeros((nx, 1))
    B[1, 0] = 1.0
    C = np.zeros((2, nx))
    C[0, 0], C[1, 0] = params.length, 1.0
    for i in range(n):
        j = 2 + 2 * i
        A[j, j + 1] = 1.0
        A[j + 1, j] = -omega[i] ** 2
        A[j + 1, j + 1] = -2.0 * zeta[i] * omega[i]
        B[j + 1, 0] = slope[i]
        C[0, j] = tip[i]
        C[1, j] = slope[i]
    It = params.total_inertia
    B /= It
    return ArmModel(params=params, omega=np.asarray(omega, float), zeta=np.asarray(zeta, float),
                    slope_at_hub=np.asarray(slope, float), tip_deflection=np.asarray(tip, float),
                    total_inertia=It, A=A, B=B, C=C, modes=modes, kind=kind)


def arm_model(params: ArmParameters, n_modes: int = 3, zeta=None) -> ArmModel:
    """The n-mode model (1)-(2), with the errata of NOTES.md fixed.

    Parameters
    ----------
    params : ArmParameters
    n_modes : int
        Number of flexible modes, 1..50.
    zeta : float or sequence of float, optional
        Damping ratios of the flexible modes, each in [0, 1). Default: ``params.zeta1`` for every
        mode (the paper identifies only the first one).

    Returns
    -------
    ArmModel
        Frequencies and shapes from :func:`~flexarm_lib.modes.hub_beam_modes`.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> plant = fl.arm_model(fl.load_parameters("table1_calibrated"), n_modes=3)
    >>> plant.n_states, plant.state_names[:4]
    (8, ['q0', 'q0_dot', 'q1', 'q1_dot'])
    """
    modes = hub_beam_modes(params, n_modes)
    if zeta is None:
        zeta = np.full(n_modes, params.zeta1)
    else:
        zeta = real_array("zeta", zeta, ParameterError, ndim=1)
        zeta = np.broadcast_to(zeta, (n_modes,)).copy() if zeta.ndim == 0 else zeta
        if zeta.shape != (n_modes,):
            raise ParameterError(f"zeta must be a number or {n_modes} numbers, got shape {zeta.shape}")
        if not np.all(np.isfinite(zeta)) or np.any(zeta < 0) or np.any(zeta >= 1):
            raise ParameterError(f"zeta must lie in [0, 1), got {zeta.tolist()}")
    return _assemble(params, modes.omega, zeta, modes.slope_at_hub, modes.tip_deflection,
                     modes, "n-mode")


def control_model(params: ArmParameters) -> ArmModel:
    """The paper's control model (3): the rigid mode and the first flexible mode.

    omega_1 and zeta_1 are the identified values of the parameter set (``params.omega1``,
    ``params.zeta1``); phi_1'(0), phi_1(l) and I_t come from the hub-beam mode. For a set whose
    hub-beam omega_1 differs from the identified one (the printed Table 1), the two are not
    consistent; the calibrated set makes them agree.

    Examples
    --------
    >>> import flexarm_lib as fl
    >>> cm = fl.control_model(fl.load_parameters("table1_calibrated"))
    >>> cm.n_states, round(cm.total_inertia, 4), round(float(cm.slope_at_hub[0]), 4)
    (4, 0.0358, 1.9862)
    """
    modes = hub_beam_modes(params, 1)
    return _assemble(params, np.array([params.omega1]), np.array([params.zeta1]),
                     modes.slope_at_hub, modes.tip_deflection, modes, "control")


def perturbed_model(model: ArmModel, omega1: float = 1.0, inertia: float = 1.0,
                    slope1: float = 1.0) -> ArmModel:
    """``model`` with omega_1, I_t and phi_1'(0) scaled by the given factors (notebook 07).

    The robustness question: the controller is designed on the nominal control model, the
    plant differs. Only the three numbers change (A's mode-1 rows, B / I_t, mode 1's row of B and
    the hub-angle output); the mode shapes and the other modes are kept.

    Parameters
    ----------
    model : ArmModel
        The nominal plant (any number of modes).
    omega1, inertia, slope1 : float
        Factors > 0 on omega_1 [rad/s], I_t [kg m^2] and phi_1'(0) [1/m].
    """
    instance("model", model, ArmModel, ParameterError, "an ArmModel (arm_model or control_model)")
    f = {n: finite_number(n, v, ParameterError, positive=True)
         for n, v in (("omega1", omega1), ("inertia", inertia), ("slope1", slope1))}
    omega = model.omega.copy()
    omega[0] *= f["omega1"]
    slope = model.slope_at_hub.copy()
    slope[0] *= f["slope1"]
    A, B, C = model.A.copy(), model.B.copy(), model.C.copy()
    A[3, 2], A[3, 3] = -omega[0] ** 2, -2.0 * model.zeta[0] * omega[0]
    It = model.total_inertia * f["inertia"]
    B[:, 0] = 0.0
    B[1, 0] = 1.0 / It
    B[3::2, 0] = slope / It
    C[1, 2] = slope[0]
    return dataclasses.replace(model, omega=omega, slope_at_hub=slope, total_inertia=It, A=A, B=B, C=C)


# --------------------------------------------------------------------------------------------
# which modes matter
# --------------------------------------------------------------------------------------------
def participation(model: ArmModel) -> dict[str, np.ndarray]:
    """How much each flexible mode contributes to the tip response to a hub torque.

    The torque-to-tip transfer function is l/(I_t s^2) + sum r_i / (s^2 + 2 zeta_i w_i s + w_i^2)
    with residues r_i = phi_i(l) phi_i'(0) / I_t.

    Returns
    -------
    dict
        ``static``: r_i / w_i^2, the quasi-static tip compliance of mode i [m/(N m)];
        ``static_share``: |r_i/w_i^2| / sum_j |r_j/w_j^2|;
        ``resonant``: |r_i| / (2 zeta_i w_i^2), the peak tip compliance at resonance [m/(N m)];
        ``hub_static``: phi_i'(0)^2 / (I_t w_i^2), the same for the hub angle [rad/(N m)].
    """
    r = model.tip_residues()
    w2 = model.omega**2
    static = r / w2
    return {
        "static": static,
        "static_share": np.abs(static) / np.sum(np.abs(static)),
        "resonant": np.abs(r) / (2 * model.zeta * w2),
        "hub_static": model.slope_at_hub**2 / (model.total_inertia * w2),
    }


def flexible_frequency_response(model: ArmModel, omega: np.ndarray, output: str = "tip"
                                ) -> np.ndarray:
    """Complex frequency response of the flexible part only (rigid double integrator removed).

    The rigid term l/(I_t s^2) (or 1/(I_t s^2) for the hub) dominates every magnitude plot; what
    truncation changes is the flexible part. Uses ``control.frequency_response``.

    Parameters
    ----------
    omega : array
        Frequencies [rad/s], > 0.
    output : {"tip", "hub_angle"}
    """
    instance("model", model, ArmModel, ParameterError, "an ArmModel (arm_model or control_model)")
    if not isinstance(output, str) or output not in ("tip", "hub_angle"):
        raise ParameterError(f"output must be 'tip' or 'hub_angle', got {output!r}")
    out = {"tip": 0, "hub_angle": 1}[output]
    omega = real_array("omega", omega, ParameterError, positive=True, unit="rad/s", ndim=1)
    A, B, C = model.A[2:, 2:], model.B[2:], model.C[out:out + 1, 2:]
    sys = ct.ss(A, B, C, np.zeros((1, 1)))
    resp = ct.frequency_response(sys, np.asarray(omega, dtype=float))
    return np.asarray(resp.complex).reshape(-1)
