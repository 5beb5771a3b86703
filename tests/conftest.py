"""Shared fixtures."""

import pytest

from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters


@pytest.fixture(scope="session")
def five_link_params():
    return load_five_link_parameters()
