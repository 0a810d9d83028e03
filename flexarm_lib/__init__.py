"""flexarm_lib: sliding mode vibration control of a single-link flexible arm.

The helper library of the course built around "Vibration control of a single-link flexible arm
subjected to disturbances" (a Letter to the Editor; the course summarises it in
notebooks/00_the_paper.ipynb). Each module is one box of the data flow:
parameters -> modes -> models -> controllers -> simulator -> metrics -> plots / widgets.
"""
from . import defaults, scoreboard, settings
from .animation import arm_animation_html, arm_positions
from .audit import STEEL_DENSITY, audit_table1
from .batch import (
    BATCH_METRICS,
    SWEEP_METRICS,
    BatchResult,
    SweepError,
    SweepResult,
    run_batch,
    sweep,
)
from .controllers import (
    CONTROLLERS,
    SMC,
    SMCDE,
    SMCPE,
    ControllerError,
    DigitalController,
    SlidingSurface,
    SMCDESettings,
    SMCSettings,
    damped_surface,
    design_surface,
    extrapolation_weights,
    register_controller,
    switching,
)
from .disturbances import (
    DISTURBANCE_KINDS,
    Constant,
    Disturbance,
    DisturbanceError,
    Sine,
    Step,
    as_disturbance,
    constant_disturbance,
    register_disturbance,
    sine_disturbance,
    step_disturbance,
)
from .errorlaw import estimation_error_law
from .estimators import DOB, ESO, ESTIMATORS, UDE, prediction_filter
from .exceptions import FlexarmError, MissingAttributeError, SizeError, UnknownNameError, UnknownSettingError
from .loop import LoopError, dominant_eigenvalue, loop_eigenvalues, loop_matrix
from .metrics import compute_metrics
from .models import (
    ArmModel,
    arm_model,
    control_model,
    flexible_frequency_response,
    participation,
    perturbed_model,
)
from .modes import (
    ModeSet,
    calibrate_hub_inertia,
    characteristic_function,
    characteristic_roots,
    clamped_free_roots,
    fem_frequencies,
    frequencies_vs_hub_inertia,
    hub_beam_modes,
    pinned_free_roots,
    rayleigh_quotient,
)
from .parameters import (
    ArmParameters,
    ParameterError,
    available_parameter_sets,
    load_controller_settings,
    load_parameters,
)
from .scenarios import (
    Scenario,
    ScenarioError,
    get_scenario,
    operating_points,
    run_scenario,
    scenario_names,
)
from .sensors import (
    QUANTISED_NOTE,
    RigObserver,
    SensorChain,
    SensorError,
    SensorSpec,
    modal_rms,
    simulate_with_sensors,
)
from .settings import ControllerSettings, IgnoredSettingError, setting
from .simulator import SimulationError, SimulationResult, simulate

__all__ = [
    "FlexarmError", "SizeError", "UnknownNameError", "UnknownSettingError",
    "MissingAttributeError", "ArmParameters", "available_parameter_sets",
    "load_controller_settings", "load_parameters", "ParameterError", "calibrate_hub_inertia",
    "characteristic_function", "characteristic_roots", "clamped_free_roots", "fem_frequencies",
    "frequencies_vs_hub_inertia", "hub_beam_modes", "ModeSet", "pinned_free_roots",
    "rayleigh_quotient", "STEEL_DENSITY", "audit_table1", "arm_model", "ArmModel",
    "control_model", "flexible_frequency_response", "participation", "perturbed_model", "CONTROLLERS", "SMC",
    "SMCDE", "SMCPE", "ControllerError", "design_surface", "damped_surface", "DigitalController",
    "extrapolation_weights", "register_controller", "SlidingSurface", "switching",
    "DISTURBANCE_KINDS", "as_disturbance", "Constant", "constant_disturbance", "Disturbance",
    "DisturbanceError", "register_disturbance", "Sine", "sine_disturbance", "Step",
    "step_disturbance", "simulate", "SimulationError", "SimulationResult", "compute_metrics", "scoreboard",
    "get_scenario", "operating_points", "run_scenario", "Scenario", "scenario_names",
    "ScenarioError", "BATCH_METRICS", "SWEEP_METRICS", "BatchResult", "run_batch", "sweep",
    "SweepError", "SweepResult", "estimation_error_law", "DOB", "ESO", "UDE", "ESTIMATORS",
    "prediction_filter", "modal_rms", "SensorChain",
    "SensorError", "SensorSpec", "simulate_with_sensors", "RigObserver", "LoopError", "loop_matrix",
    "loop_eigenvalues", "dominant_eigenvalue", "arm_animation_html", "arm_positions", "QUANTISED_NOTE",
    "defaults", "settings", "setting", "ControllerSettings", "IgnoredSettingError", "SMCSettings",
    "SMCDESettings",
]
