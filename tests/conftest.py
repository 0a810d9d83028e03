import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest

import flexarm_lib as fl


@pytest.fixture(scope="session")
def printed():
    """The paper's Table 1 as printed."""
    return fl.load_parameters("table1")


@pytest.fixture(scope="session")
def calibrated():
    """Table 1 with the hub inertia calibrated to omega_1 = 26.06 rad/s."""
    return fl.load_parameters("table1_calibrated")
