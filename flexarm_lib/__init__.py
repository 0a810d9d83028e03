"""flexarm_lib: sliding mode vibration control of a single-link flexible arm.

The helper library of the course built around "Vibration control of a single-link flexible arm
subjected to disturbances" (a Letter to the Editor; the course summarises it in
notebooks/00_the_paper.ipynb). Each module is one box of the data flow:
parameters -> modes -> models -> controllers -> simulator -> metrics -> plots / widgets.
"""
from .exceptions import FlexarmError, SizeError
from .parameters import (ArmParameters, ParameterError, available_parameter_sets,
                         load_controller_settings, load_parameters)
from .modes import (ModeSet, calibrate_hub_inertia, characteristic_function,
                    characteristic_roots, clamped_free_roots, fem_frequencies, frequencies_vs_hub_inertia,
                    hub_beam_modes,
                    pinned_free_roots, rayleigh_quotient)
from .audit import STEEL_DENSITY, audit_table1
from .models import (ArmModel, arm_model, control_model, flexible_frequency_response,
                     participation)

__all__ = [
    "FlexarmError", "SizeError", "ArmParameters", "ParameterError", "available_parameter_sets", "load_controller_settings",
    "load_parameters", "ModeSet", "calibrate_hub_inertia", "characteristic_function",
    "characteristic_roots", "clamped_free_roots", "fem_frequencies",
    "frequencies_vs_hub_inertia", "hub_beam_modes",
    "pinned_free_roots", "rayleigh_quotient", "ArmModel", "arm_model", "control_model",
    "flexible_frequency_response", "participation", "audit_table1", "STEEL_DENSITY",
]
from .controllers import (CONTROLLERS, SMC, SMCDE, SMCPE, ControllerError, DigitalController,
                          SlidingSurface, register_controller,
                          design_surface,
                          extrapolation_weights,
                          switching)
from .disturbances import (DISTURBANCE_KINDS, register_disturbance, Constant, Disturbance, DisturbanceError, Sine, Step, as_disturbance, constant_disturbance, sine_disturbance,
                           step_disturbance)
from .simulator import SimulationError, SimulationResult, simulate
from .metrics import compute_metrics

__all__ += ["CONTROLLERS", "register_controller", "DISTURBANCE_KINDS", "register_disturbance",
            "SMC", "SMCDE", "SMCPE", "ControllerError", "DigitalController", "SlidingSurface", "design_surface",
            "extrapolation_weights",
            "switching", "Constant", "Sine", "Step", "constant_disturbance", "Disturbance", "DisturbanceError", "as_disturbance", "sine_disturbance",
            "step_disturbance", "SimulationError", "SimulationResult", "simulate",
            "compute_metrics"]
from .scenarios import Scenario, get_scenario, operating_points, run_scenario, scenario_names

__all__ += ["Scenario", "get_scenario", "operating_points", "run_scenario", "scenario_names"]
from .batch import (BATCH_METRICS, SWEEP_METRICS, BatchResult, SweepError, SweepResult,
                    run_batch, sweep)

__all__ += ["BATCH_METRICS", "SWEEP_METRICS", "BatchResult", "SweepError", "SweepResult",
            "run_batch", "sweep"]
from .errorlaw import estimation_error_law

__all__ += ["estimation_error_law"]
from .sensors import SensorChain, SensorError, SensorSpec, modal_rms, simulate_with_sensors

__all__ += ["SensorChain", "SensorError", "SensorSpec", "modal_rms", "simulate_with_sensors"]
from .animation import arm_animation_html, arm_positions

__all__ += ["arm_animation_html", "arm_positions"]
