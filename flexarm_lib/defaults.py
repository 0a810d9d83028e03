"""The paper's constants and the course's chosen defaults, in one place.

Every default of a controller setting (:mod:`flexarm_lib.controllers`,
:mod:`flexarm_lib.estimators`) and of a scenario (``data/scenarios.json``) comes from here, and
``data/table1.json`` states the paper's control constants: ``tests/test_controllers.py`` checks
both data files against this module, so a constant changed in one place only fails a test.

* :data:`TABLE1_CONTROL`: Table 1 of the paper, the control parameters: the surface gradient
  c_i of (4) (the same for c1..c4), the switching gain k of (6) [N m] and the estimation
  sampling time delta of (13) [s].
* :data:`SCENARIO_DEFAULTS`: the choices the paper leaves open, as the scenarios make them
  (justified in ``data/scenarios.json`` and notebooks 03 and 04).

Examples
--------
>>> from flexarm_lib import defaults
>>> defaults.C_GRADIENT, defaults.SWITCHING_GAIN, defaults.DELTA
(0.8931, 0.45, 0.001)
"""
from __future__ import annotations

__all__ = ["C_GRADIENT", "SWITCHING_GAIN", "DELTA", "TAYLOR_ORDER", "BOUNDARY",
           "ESTIMATOR_BANDWIDTH", "TABLE1_CONTROL", "SCENARIO_DEFAULTS"]

#: c_i of the surface (4), the same for c1..c4 (Table 1)
C_GRADIENT = 0.8931
#: k, the switching gain of (6) [N m] (Table 1)
SWITCHING_GAIN = 0.45
#: delta, the estimation (and control) sampling time of (13) [s] (Table 1)
DELTA = 0.001
#: n in (14): the paper does not give it; order 1 removes the half-period lag of the average
TAYLOR_ORDER = 1
#: the boundary-layer width Phi of the scenarios' saturation sat(s / Phi) (the paper gives none)
BOUNDARY = 0.05
#: the knob of the successors DOB, ESO, UDE [rad/s]: about 48 Hz, five times the 10 Hz
#: disturbance of Fig. 6 (an observer a few times faster than what it follows)
ESTIMATOR_BANDWIDTH = 300.0

#: Table 1's control parameters, as ``data/table1.json`` states them
TABLE1_CONTROL = {"k": SWITCHING_GAIN, "c": C_GRADIENT, "delta": DELTA}

#: the ``defaults`` of ``data/scenarios.json`` (general fields and controller settings)
SCENARIO_DEFAULTS = {
    "parameters": "table1_calibrated",
    "plant_modes": 3,
    "x0_q0": 0.1,
    "t_final": 5.0,
    "boundary": BOUNDARY,
    "k": SWITCHING_GAIN,
    "c": C_GRADIENT,
    "delta": DELTA,
    "taylor_order": TAYLOR_ORDER,
    "window": [3.0, 5.0],
}
