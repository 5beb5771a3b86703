"""The delta controller-side model: from four motor angles to the platform, its statics and force map."""

import numpy as np

from hapticsim.diagrams.devices.delta import kinematics, statics
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.model import DeltaModel
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters


def test_motor_angles_give_back_the_platform_its_statics_and_force_map():
    params = load_delta_parameters()
    model = DeltaModel(params)
    grid = workspace_grid(params, 0.04)
    rng = np.random.default_rng(0)
    for index in rng.choice(grid.count, 25, replace=False):
        p, q = grid.points[index], grid.q[index]
        motors = q[:, :2].ravel()
        np.testing.assert_allclose(model.platform_position(motors), p, atol=1e-9)
        np.testing.assert_allclose(model.configuration(motors), q, atol=1e-9)
        balance = statics.gravity_balance(params, p)
        np.testing.assert_allclose(model.gravity_torque(motors), balance.M_a, atol=1e-9)
        # The rendering map is a right inverse of J_a^T: the motors then push the platform with F.
        J_a = kinematics.active_jacobian(params, q)
        np.testing.assert_allclose(J_a.T @ model.force_to_torque(motors), np.eye(3), atol=1e-9)


def test_slightly_inconsistent_angles_give_the_least_squares_platform():
    """Quantized encoders: the estimate stays within a few encoder counts of the truth."""
    params = load_delta_parameters()
    model = DeltaModel(params)
    grid = workspace_grid(params, 0.04)
    count = 2 * np.pi / (4000 * params.G_alpha)
    for p, q in zip(grid.points[::40], grid.q[::40]):
        motors = np.floor(q[:, :2].ravel() / count) * count
        assert np.linalg.norm(model.platform_position(motors) - p) < 5e-4
