"""The package namespace is built from each module's ``__all__`` (flexarm_lib/__init__.py): every
public module declares its public names, ``fl.__all__`` is their union, and no name the package
offered before it was built this way is lost."""
import importlib
import pkgutil
import subprocess
import sys

import pytest

import flexarm_lib as fl

#: fl.__all__ as flexarm_lib/__init__.py listed it by hand (git 6501c68), the independent source
#: of what was public: every one must stay
BEFORE = [
    'FlexarmError', 'SizeError', 'UnknownNameError', 'UnknownSettingError', 'MissingAttributeError',
    'ArmParameters', 'available_parameter_sets', 'load_controller_settings', 'load_parameters',
    'ParameterError', 'calibrate_hub_inertia', 'characteristic_function', 'characteristic_roots',
    'clamped_free_roots', 'fem_frequencies', 'frequencies_vs_hub_inertia', 'hub_beam_modes',
    'ModeSet', 'pinned_free_roots', 'rayleigh_quotient', 'STEEL_DENSITY', 'audit_table1',
    'arm_model', 'ArmModel', 'control_model', 'flexible_frequency_response', 'participation',
    'perturbed_model', 'CONTROLLERS', 'SMC', 'SMCDE', 'SMCPE', 'ControllerError', 'design_surface',
    'damped_surface', 'DigitalController', 'extrapolation_weights', 'register_controller',
    'SlidingSurface', 'switching', 'DISTURBANCE_KINDS', 'as_disturbance', 'Constant',
    'constant_disturbance', 'Disturbance', 'DisturbanceError', 'register_disturbance', 'Sine',
    'sine_disturbance', 'Step', 'step_disturbance', 'simulate', 'SimulationError',
    'SimulationResult', 'compute_metrics', 'scoreboard', 'get_scenario', 'operating_points',
    'run_scenario', 'Scenario', 'scenario_names', 'ScenarioError', 'BATCH_METRICS', 'SWEEP_METRICS',
    'BatchResult', 'run_batch', 'sweep', 'SweepError', 'SweepResult', 'estimation_error_law', 'DOB',
    'ESO', 'UDE', 'ESTIMATORS', 'prediction_filter', 'modal_rms', 'SensorChain', 'SensorError',
    'SensorSpec', 'simulate_with_sensors', 'RigObserver', 'LoopError', 'loop_matrix',
    'loop_eigenvalues', 'dominant_eigenvalue', 'arm_animation_html', 'arm_positions',
    'QUANTISED_NOTE'
]
#: public modules that stay namespaces of their own (fl.scoreboard, flexarm_lib.plots, ...),
#: named here so that a new module has to be gathered or listed on purpose
OWN_NAMESPACE = {"scoreboard", "plots", "widgets", "exercises", "progress"}
PUBLIC = sorted(m.name for m in pkgutil.iter_modules(fl.__path__) if not m.name.startswith("_"))


@pytest.mark.parametrize("name", PUBLIC + ["__main__"])
def test_every_public_module_declares_its_public_names(name):
    module = importlib.import_module(f"flexarm_lib.{name}")
    assert isinstance(module.__all__, list | tuple), f"{name} has no __all__"
    assert len(set(module.__all__)) == len(module.__all__), f"{name}.__all__ names one twice"
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert missing == [], f"{name}.__all__ names what it does not define: {missing}"


def test_the_namespace_is_the_union_of_the_gathered_modules():
    gathered = [m for m in PUBLIC if m not in OWN_NAMESPACE]
    assert sorted(m.__name__.rsplit(".", 1)[1] for m in fl.GATHERED) == gathered
    union = set().union(*(importlib.import_module(f"flexarm_lib.{m}").__all__ for m in gathered))
    assert set(fl.__all__) == union | {"scoreboard"}
    assert len(fl.__all__) == len(set(fl.__all__))


def test_each_name_is_one_object_whichever_module_declares_it():
    for m in fl.GATHERED:
        for name in m.__all__:
            assert getattr(fl, name) is getattr(m, name), f"fl.{name} is not {m.__name__}.{name}"


def test_nothing_public_is_lost():
    assert len(BEFORE) == 88
    assert set(BEFORE) - set(fl.__all__) == set()
    for name in BEFORE:
        assert getattr(fl, name) is not None, name
    # the submodules are still reached through the package, as the notebooks and the docs do
    for name in ("controllers", "disturbances", "scenarios", "batch", "sensors", "scoreboard"):
        assert getattr(fl, name).__name__ == f"flexarm_lib.{name}"


def test_star_import_gives_the_namespace_and_no_widget_toolkit():
    code = ("import sys; ns = {}; exec('from flexarm_lib import *', ns); import flexarm_lib as fl; "
            "assert set(ns) - {'__builtins__'} == set(fl.__all__); "
            "assert 'ipywidgets' not in sys.modules; print('ok')")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.stdout.strip() == "ok", done.stderr
