"""ForceRendering: tau = T(theta) F for a configuration-dependent T, and power balance with T = J^T."""

import numpy as np
import pytest

from hapticsim.systems.control.force_rendering import ForceRendering

L1, L2, L3 = 0.30, 0.25, 0.05  # m, an RRR arm: yaw, shoulder pitch, elbow pitch, with a yaw offset


def handle_position(theta):
    """Tip of a yaw-pitch-pitch arm whose pitch plane is offset by L3 from the yaw axis."""
    t1, t2, t3 = theta
    reach = L1 * np.cos(t2) + L2 * np.cos(t2 + t3)
    height = L1 * np.sin(t2) + L2 * np.sin(t2 + t3)
    return np.array([reach * np.cos(t1) - L3 * np.sin(t1), reach * np.sin(t1) + L3 * np.cos(t1), height])


def jacobian(theta):
    t1, t2, t3 = theta
    reach = L1 * np.cos(t2) + L2 * np.cos(t2 + t3)
    d_reach = np.array([0.0, -L1 * np.sin(t2) - L2 * np.sin(t2 + t3), -L2 * np.sin(t2 + t3)])
    d_height = np.array([0.0, L1 * np.cos(t2) + L2 * np.cos(t2 + t3), L2 * np.cos(t2 + t3)])
    return np.array([
        d_reach * np.cos(t1) + np.array([-reach * np.sin(t1) - L3 * np.cos(t1), 0, 0]),
        d_reach * np.sin(t1) + np.array([reach * np.cos(t1) - L3 * np.sin(t1), 0, 0]),
        d_height,
    ])


def torque(system, theta, force):
    context = system.CreateDefaultContext()
    system.GetInputPort("joint_angle").FixValue(context, theta)
    system.GetInputPort("desired_force").FixValue(context, force)
    return system.GetOutputPort("joint_torque").Eval(context)


SAMPLES = [(np.array([0.1, 0.4, -0.9]), np.array([1.0, -2.0, 3.0])),
           (np.array([-0.7, 1.1, 0.5]), np.array([-4.0, 0.5, 0.0])),
           (np.array([1.3, -0.2, 1.7]), np.array([0.0, 0.0, -9.81]))]


@pytest.mark.parametrize("theta, force", SAMPLES)
def test_torque_is_jacobian_transpose_times_force(theta, force):
    system = ForceRendering(lambda q: jacobian(q).T, 3)
    np.testing.assert_allclose(torque(system, theta, force), jacobian(theta).T @ force, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("theta, force", SAMPLES)
def test_joint_power_equals_handle_power(theta, force):
    """tau . theta_dot = F . p_dot, with p_dot by differentiating the position, not through J."""
    system = ForceRendering(lambda q: jacobian(q).T, 3)
    theta_dot = np.array([0.8, -1.5, 2.2])
    h = 1e-6
    p_dot = (handle_position(theta + h * theta_dot) - handle_position(theta - h * theta_dot)) / (2 * h)
    assert torque(system, theta, force) @ theta_dot == pytest.approx(force @ p_dot, rel=1e-8)


def test_redundant_device_gets_minimum_norm_torques_that_realise_the_force():
    """Four motors: T = (J_a^T)^+ gives torques whose projection J_a^T tau is the requested force."""

    def J_a(theta):  # (4 x 3): handle velocity -> joint velocities, depends on theta
        return np.array([[1 + 0.2 * np.sin(theta[0]), 0.1, 0.0],
                         [0.0, np.cos(theta[1]), 0.3],
                         [0.2 * theta[2], 0.0, 1.0],
                         [0.5, -0.5, 0.1 * np.cos(theta[3])]])

    system = ForceRendering(lambda q: np.linalg.pinv(J_a(q).T), 4)
    for theta in ([0.0, 0.2, -0.3, 1.0], [1.2, -0.4, 0.8, -2.0]):
        for force in ([1.0, 2.0, -3.0], [0.0, -5.0, 0.5]):
            tau = torque(system, theta, force)
            assert tau.shape == (4,)
            np.testing.assert_allclose(J_a(theta).T @ tau, force, atol=1e-12)
            # Minimum norm: no component in the null space of J_a^T.
            null = np.linalg.svd(J_a(theta).T)[2][-1]
            assert abs(null @ tau) <= 1e-12


def test_ports_are_named_for_their_signals():
    system = ForceRendering(lambda q: np.eye(3), 3)
    assert [system.get_input_port(i).get_name() for i in range(system.num_input_ports())] == ["joint_angle", "desired_force"]
    assert system.get_output_port().get_name() == "joint_torque"
    assert system.GetInputPort("desired_force").size() == 3


def test_wrong_matrix_shape_from_the_callable_is_named():
    system = ForceRendering(lambda q: np.ones((3, 4)), 4)
    with pytest.raises(ValueError, match="force_to_torque"):
        torque(system, np.zeros(4), np.ones(3))


@pytest.mark.parametrize("args, name", [((None, 3), "force_to_torque"), ((np.eye, 0), "num_joints"),
                                        ((np.eye, 2.5), "num_joints")])
def test_bad_arguments_name_themselves(args, name):
    with pytest.raises(ValueError, match=name):
        ForceRendering(*args)
