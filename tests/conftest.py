import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (CI must not be flaky); run
# `HYPOTHESIS_PROFILE=explore make unit` to draw new ones.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, max_examples=300)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

import flexarm_lib as fl  # noqa: E402 (after the hypothesis profile is loaded)


@pytest.fixture(scope="session")
def printed():
    """The paper's Table 1 as printed."""
    return fl.load_parameters("table1")


@pytest.fixture(scope="session")
def calibrated():
    """Table 1 with the hub inertia calibrated to omega_1 = 26.06 rad/s."""
    return fl.load_parameters("table1_calibrated")
