"""Explorers driven without a browser: set a slider, check the figure's data moved."""
import numpy as np
import pytest

import flexarm_lib as fl
from flexarm_lib.widgets import HubInertiaExplorer, hub_inertia_view


def test_hub_inertia_view_matches_modes(printed):
    view = hub_inertia_view(printed, 1e-2, 3)
    import dataclasses
    m = fl.hub_beam_modes(dataclasses.replace(printed, hub_inertia=1e-2), 3)
    np.testing.assert_allclose(view["omega"], m.omega)


def test_hub_slider_moves_the_lines(printed):
    ex = HubInertiaExplorer(printed)
    ex.widget()
    ex.set(hub_inertia=1e-5)
    light = ex.lines[0].get_ydata().copy()
    ex.set(hub_inertia=1.0)
    heavy = ex.lines[0].get_ydata().copy()
    assert not np.allclose(light, heavy)
    assert ex.error is None and ex.n_updates >= 2
    assert "omega_1" in ex.title.get_text()


def test_failing_callback_is_shown_and_explorer_survives(printed):
    ex = HubInertiaExplorer(printed)
    ex._safe_update(hub_inertia=-1.0)           # not reachable with the slider, but a bad value
    assert ex.error is not None and "hub_inertia" in ex.message.value
    ex._safe_update(hub_inertia=1e-3)
    assert ex.error is None and ex.message.value == ""
