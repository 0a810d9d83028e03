"""flexarm_lib: sliding mode vibration control of a single-link flexible arm.

The helper library of the course built around "Vibration control of a single-link flexible arm
subjected to disturbances" (a Letter to the Editor; the course summarises it in
notebooks/00_the_paper.ipynb). Each module is one box of the data flow:
parameters -> modes -> models -> controllers -> simulator -> metrics -> plots / widgets.
The package namespace (``import flexarm_lib as fl``) is every public name of the modules in
:data:`GATHERED`, as each declares them in its ``__all__``: a name made public in its module is
public here, with no second list to keep.
"""
from . import (
    animation,
    audit,
    batch,
    controllers,
    disturbances,
    errorlaw,
    estimators,
    exceptions,
    loop,
    metrics,
    models,
    modes,
    parameters,
    scenarios,
    scoreboard,
    sensors,
    simulator,
)

#: The modules whose public names (each module's ``__all__``) make up the package namespace, in
#: the order of the data flow. The others stay namespaces of their own: ``fl.scoreboard`` (its
#: names are generic: ``ROWS``, ``markdown``), and ``flexarm_lib.plots``, ``.widgets``,
#: ``.exercises`` and ``.progress``, which a notebook imports by name (plots and widgets load
#: matplotlib's course style and ipywidgets, which a script or the batch does not need).
GATHERED = (exceptions, parameters, modes, audit, models, controllers, disturbances, simulator,
            metrics, scenarios, batch, errorlaw, estimators, sensors, loop, animation)


def _namespace(modules) -> dict:
    """Every name of every module's ``__all__``, bound to that module's object (the first module
    to declare a name keeps it; ``tests/test_namespace.py`` checks that no two modules declare
    one name for different objects)."""
    names = {}
    for module in modules:
        for name in module.__all__:
            names.setdefault(name, getattr(module, name))
    return names


_names = _namespace(GATHERED)
globals().update(_names)
__all__ = ["scoreboard", *_names]
del _names
