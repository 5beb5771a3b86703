"""PlantForceRendering and PlantHandleSpeed (C++) against the five-link device's hand-derived Jacobian."""

import numpy as np
import pytest

from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.systems.control.plant_kinematics import PlantForceRendering, PlantHandleSpeed


@pytest.fixture(scope="module")
def model():
    return FiveLinkModel(load_five_link_parameters())


def _eval(system, **inputs):
    context = system.CreateDefaultContext()
    for name, value in inputs.items():
        system.GetInputPort(name).FixValue(context, value)
    return system.get_output_port().Eval(context)


def test_rendering_is_the_transposed_jacobian_times_the_force(model):
    rendering = PlantForceRendering(model.plant, model.elements.handle, model.closure)
    rng = np.random.default_rng(3)
    for _ in range(20):
        theta, force = model.params.home_configuration() + rng.uniform(-0.5, 0.5, 3), rng.normal(size=3) * 5
        # The closed form of the paper's eq. (4), derived without the plant (analytic.py).
        expected = analytic.jacobian(model.params, theta).T @ force
        np.testing.assert_allclose(_eval(rendering, joint_angle=theta, desired_force=force), expected,
                                   rtol=1e-12, atol=1e-14)


def test_handle_speed_is_the_norm_of_the_jacobian_times_the_joint_velocity(model):
    speed = PlantHandleSpeed(model.plant, model.elements.handle, model.closure)
    rng = np.random.default_rng(4)
    for _ in range(20):
        theta, theta_dot = model.params.home_configuration() + rng.uniform(-0.5, 0.5, 3), rng.normal(size=3)
        expected = np.linalg.norm(analytic.jacobian(model.params, theta) @ theta_dot)
        assert _eval(speed, joint_angle=theta, joint_velocity=theta_dot)[0] == pytest.approx(expected, rel=1e-12)


def test_a_closure_of_the_wrong_shape_is_refused(model):
    with pytest.raises(ValueError, match="closure"):
        PlantForceRendering(model.plant, model.elements.handle, np.eye(3))
