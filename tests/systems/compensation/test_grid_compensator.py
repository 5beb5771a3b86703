"""GridCompensator alone: the interpolated torques at the handle's position, the fallback outside."""

import numpy as np

from hapticsim.systems.compensation.grid_compensator import GridCompensator
from hapticsim.systems.compensation.grid_interpolation import GridInterpolator


def planar_arm(theta):
    """A 2-joint arm in the xy plane (lengths 0.3, 0.2), its handle at z = 0."""
    a, b = theta
    return np.array([0.3 * np.cos(a) + 0.2 * np.cos(a + b), 0.3 * np.sin(a) + 0.2 * np.sin(a + b), 0.0])


def torques_field(p):
    return np.array([2.0 * p[0] - p[1] + 0.1, 0.5 * p[1] + 0.3])  # affine in p: interpolation is exact


def build(policy="clamp", fallback=None):
    origin, spacing, shape = np.array([0.0, 0.0, -0.01]), 0.02, (27, 27, 2)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1)
    points = origin + spacing * idx
    values = np.apply_along_axis(torques_field, -1, points)
    grid = GridInterpolator(origin, spacing, values, np.ones(shape, bool), policy=policy)
    system = GridCompensator(grid, planar_arm, 2, fallback=fallback)
    return system, system.CreateDefaultContext()


def test_output_is_the_field_at_the_handle():
    system, context = build()
    for theta in ([0.3, 0.6], [0.9, 0.2], [0.1, 1.2]):
        system.get_input_port().FixValue(context, theta)
        np.testing.assert_allclose(system.get_output_port().Eval(context), torques_field(planar_arm(theta)),
                                   atol=1e-12)


def test_outside_the_grid_the_fallback_answers_under_policy_none():
    system, context = build(policy="none", fallback=lambda theta: np.array([9.0, 9.0]))
    system.get_input_port().FixValue(context, [2.5, 0.0])  # handle at negative x: outside
    np.testing.assert_allclose(system.get_output_port().Eval(context), [9.0, 9.0])


def test_a_grid_of_forces_is_mapped_to_the_motors_at_the_actual_configuration():
    """With force_to_torque the grid holds handle forces: the output is T(theta) F(p), exactly at a vertex
    and for an affine force field anywhere in a cell."""
    shape = (3, 3, 3)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1)
    points = 0.1 * idx
    A, b = np.array([[1.0, 2.0, 0.0], [0.0, -1.0, 3.0], [0.5, 0.0, 1.0]]), np.array([0.1, -0.2, 9.0])
    forces = points @ A.T + b
    interpolator = GridInterpolator(np.zeros(3), 0.1, forces, np.ones(shape, bool))
    T = lambda theta: np.array([[1.0, 0.0, 2.0], [0.0, 3.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, -1.0]]) * theta[0]
    compensator = GridCompensator(interpolator, position_of=lambda theta: theta[1:], num_joints=4,
                                  force_to_torque=lambda theta: T(theta))
    context = compensator.CreateDefaultContext()
    for theta in (np.array([1.0, 0.1, 0.2, 0.0]), np.array([2.0, 0.137, 0.05, 0.171])):
        compensator.get_input_port().FixValue(context, theta)
        expected = T(theta) @ (A @ theta[1:] + b)
        np.testing.assert_allclose(compensator.get_output_port().Eval(context), expected, rtol=1e-12)
