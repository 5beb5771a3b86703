"""TreeModelCompensator (InverseDynamics, C++) against the five-link device's hand-derived dynamics, term by term."""

import itertools

import numpy as np
import pytest

from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.systems.compensation.tree_dynamics import TreeModelCompensator

REFLECTED = np.array([0.004, 0.006, 0.005])  # kg*m^2, made-up rotor inertias, to see them on M's diagonal


@pytest.fixture(scope="module")
def model():
    return FiveLinkModel(load_five_link_parameters())


@pytest.mark.parametrize("gravity, inertia, coriolis", list(itertools.product([False, True], repeat=3)))
def test_each_enabled_term_and_only_it(model, gravity, inertia, coriolis):
    system = TreeModelCompensator(model.plant, model.closure, gravity=gravity, inertia=inertia, coriolis_term=coriolis,
                                  reflected_inertia=REFLECTED)
    context = system.CreateDefaultContext()
    rng = np.random.default_rng(5)
    p = model.params
    for _ in range(5):
        theta = p.home_configuration() + rng.uniform(-0.4, 0.4, 3)
        theta_dot, theta_ddot = rng.normal(size=3), rng.normal(size=3) * 10
        for name, value in zip(("joint_angle", "joint_velocity", "joint_acceleration"), (theta, theta_dot, theta_ddot)):
            system.GetInputPort(name).FixValue(context, value)
        # The Lagrange derivation of docs/five_link_dynamics.md (analytic.py), independent of the plant.
        expected = np.zeros(3)
        if gravity:
            expected += analytic.gravity_torque(p, theta)
        if inertia:
            expected += (analytic.mass_matrix(p, theta) + np.diag(REFLECTED)) @ theta_ddot
        if coriolis:
            expected += analytic.coriolis(p, theta, theta_dot)
        np.testing.assert_allclose(system.GetOutputPort("compensation_torque").Eval(context), expected,
                                   rtol=1e-9, atol=1e-12)


def test_a_closure_that_does_not_fit_the_plant_is_refused(model):
    with pytest.raises(ValueError, match="closure"):
        TreeModelCompensator(model.plant, np.eye(3))
