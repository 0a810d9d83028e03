"""The audit of Table 1: is the printed parameter set self-consistent?"""
from __future__ import annotations

import dataclasses

from ._checks import finite_number
from .modes import calibrate_hub_inertia, hub_beam_modes
from .parameters import ArmParameters, ParameterError

__all__ = ["STEEL_DENSITY", "audit_table1"]

#: Density of structural steel [kg/m^3], the assumption behind the mass-per-length check
#: (the paper's E = 194.6 GPa is a steel modulus).
STEEL_DENSITY = 7850.0


def audit_table1(params: ArmParameters, density: float = STEEL_DENSITY) -> dict[str, float]:
    """Compare the printed Table 1 with what its own geometry implies.

    Parameters
    ----------
    params : ArmParameters
        The printed set (``load_parameters("table1")``).
    density : float
        Material density [kg/m^3] assumed for the strip (steel by default).

    Returns
    -------
    dict
        ``omega1_listed`` and ``omega1_hub_beam`` [rad/s] and their ratio; ``rhoA_strip``, the
        mass per length of a ``thickness x width`` strip of that density [kg/m]; the thickness
        [m] that the listed mass per length implies; the hub inertia [kg m^2] that reproduces the
        listed omega1 (printed geometry and mass); and omega1 [rad/s] of two alternative
        readings: the strip's own mass per length, and the implied thickness with the listed mass.
    """
    density = finite_number("density", density, ParameterError, positive=True, unit="kg/m^3")
    w_hb = hub_beam_modes(params, 1).omega[0]
    rhoA_strip = density * params.thickness * params.width
    implied_thickness = params.mass_per_length / (density * params.width)
    as_strip = dataclasses.replace(params, mass_per_length=rhoA_strip)
    as_thick = dataclasses.replace(params, thickness=implied_thickness)
    return {
        "omega1_listed": params.omega1,
        "omega1_hub_beam": w_hb,
        "frequency_ratio": w_hb / params.omega1,
        "rhoA_strip": rhoA_strip,
        "implied_thickness": implied_thickness,
        "calibrated_hub_inertia": calibrate_hub_inertia(params).hub_inertia,
        "hub_inertia_ratio": calibrate_hub_inertia(params).hub_inertia / params.hub_inertia,
        "omega1_strip_mass": hub_beam_modes(as_strip, 1).omega[0],
        "omega1_implied_thickness": hub_beam_modes(as_thick, 1).omega[0],
    }
