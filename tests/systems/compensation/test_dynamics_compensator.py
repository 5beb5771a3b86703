"""ModelCompensator and DynamicsCompensator: exactly the enabled terms of eq. (6), on a double pendulum."""

import itertools

import numpy as np
import pytest

from hapticsim.systems.compensation.dynamics_compensator import DynamicsCompensator, ModelCompensator
from hapticsim.systems.compensation.friction import FrictionParameters, friction_torque

# A planar double pendulum with point masses m1, m2 at the ends of links l1, l2 (angles from the downward vertical).
M1, M2, L1, L2, GRAV = 0.8, 0.5, 0.3, 0.25, 9.81
REFLECTED = np.array([0.012, 0.007])  # kg*m^2
FRICTION = FrictionParameters(coulomb=[0.03, 0.02], viscous=[0.002, 0.001], stribeck=[0.01, 0.005])
INPUTS = ("joint_angle", "joint_velocity", "joint_acceleration")


class Counted:
    """Wraps a callable and counts its calls, so a test can see which model terms were evaluated."""

    def __init__(self, function):
        self.function, self.calls = function, 0

    def __call__(self, *args):
        self.calls += 1
        return self.function(*args)


def gravity_torque(theta):
    t1, t2 = theta
    return GRAV * np.array([(M1 + M2) * L1 * np.sin(t1) + M2 * L2 * np.sin(t1 + t2), M2 * L2 * np.sin(t1 + t2)])


def mass_matrix(theta):
    c2 = np.cos(theta[1])
    m11 = (M1 + M2) * L1**2 + M2 * L2**2 + 2 * M2 * L1 * L2 * c2
    m12 = M2 * L2**2 + M2 * L1 * L2 * c2
    return np.array([[m11, m12], [m12, M2 * L2**2]])


def coriolis(theta, theta_dot):
    h = M2 * L1 * L2 * np.sin(theta[1])
    w1, w2 = theta_dot
    return np.array([-h * (2 * w1 * w2 + w2**2), h * w1**2])


STATES = [(np.array([0.2, -0.5]), np.array([1.0, -2.0]), np.array([3.0, 0.5])),
          (np.array([-1.1, 0.9]), np.array([-0.3, 0.004]), np.array([-10.0, 7.0])),
          (np.array([2.5, 1.7]), np.array([0.0, 0.0]), np.array([0.0, 4.0]))]


def expected(theta, theta_dot, theta_ddot, gravity, inertia, coriolis_term, friction, reflected):
    tau = np.zeros(2)
    if gravity:
        tau += gravity_torque(theta)
    if inertia:
        tau += (mass_matrix(theta) + np.diag(reflected if reflected is not None else np.zeros(2))) @ theta_ddot
    if coriolis_term:
        tau += coriolis(theta, theta_dot)
    if friction is not None:
        tau += friction_torque(friction, theta_dot)
    return tau


def evaluate(system, theta, theta_dot, theta_ddot, context=None):
    context = context or system.CreateDefaultContext()
    for name, value in zip(INPUTS, (theta, theta_dot, theta_ddot)):
        system.GetInputPort(name).FixValue(context, value)
    return system.GetOutputPort("compensation_torque").Eval(context)


SWITCHES = list(itertools.product([False, True], repeat=3))


@pytest.mark.parametrize("gravity, inertia, coriolis_term", SWITCHES)
@pytest.mark.parametrize("friction", [None, FRICTION], ids=["no_friction", "friction"])
@pytest.mark.parametrize("reflected", [None, REFLECTED], ids=["no_rotor", "rotor"])
def test_output_is_the_sum_of_exactly_the_enabled_terms(gravity, inertia, coriolis_term, friction, reflected):
    model = [Counted(f) for f in (gravity_torque, mass_matrix, coriolis)]
    system = DynamicsCompensator(*model, 2, gravity=gravity, inertia=inertia, coriolis_term=coriolis_term,
                                 friction=friction, reflected_inertia=reflected)
    for state in STATES:
        np.testing.assert_allclose(evaluate(system, *state),
                                   expected(*state, gravity, inertia, coriolis_term, friction, reflected),
                                   rtol=1e-12, atol=1e-14)
    # Only the enabled terms' model functions are ever called.
    for callable_, enabled in zip(model, (gravity, inertia, coriolis_term)):
        assert (callable_.calls > 0) == enabled


def test_friction_term_alone_is_the_friction_estimate():
    system = DynamicsCompensator(gravity_torque, mass_matrix, coriolis, 2, gravity=False, inertia=False,
                                 friction=FRICTION)
    for theta, theta_dot, theta_ddot in STATES:
        np.testing.assert_allclose(evaluate(system, theta, theta_dot, theta_ddot),
                                   friction_torque(FRICTION, theta_dot), rtol=1e-15)


def test_everything_off_gives_zero_even_with_garbage_models():
    def explode(*args):
        raise AssertionError("a disabled term was evaluated")

    for system in (DynamicsCompensator(explode, explode, explode, 2, gravity=False, inertia=False),
                   ModelCompensator(None, None, None, 2, gravity=False, inertia=False)):
        for state in STATES:
            np.testing.assert_array_equal(evaluate(system, *state), np.zeros(2))


def test_rotor_inertia_adds_on_the_diagonal_only():
    system = ModelCompensator(gravity_torque, mass_matrix, coriolis, 2, gravity=False, reflected_inertia=REFLECTED)
    theta = np.array([0.3, 0.8])
    for axis in range(2):
        theta_ddot = np.eye(2)[axis] * 5.0
        np.testing.assert_allclose(evaluate(system, theta, np.zeros(2), theta_ddot),
                                   mass_matrix(theta)[:, axis] * 5.0 + np.eye(2)[axis] * REFLECTED[axis] * 5.0,
                                   rtol=1e-14)


def test_applied_to_the_model_it_produces_the_requested_acceleration():
    """Physics: applying the compensation torque to the model's own dynamics reproduces theta_ddot."""
    system = ModelCompensator(gravity_torque, mass_matrix, coriolis, 2, coriolis_term=True)
    for theta, theta_dot, theta_ddot in STATES:
        tau = evaluate(system, theta, theta_dot, theta_ddot)
        achieved = np.linalg.solve(mass_matrix(theta), tau - coriolis(theta, theta_dot) - gravity_torque(theta))
        np.testing.assert_allclose(achieved, theta_ddot, rtol=1e-10, atol=1e-10)


def port_signature(system):
    return ([(system.get_input_port(i).get_name(), system.get_input_port(i).size()) for i in range(system.num_input_ports())],
            [(system.get_output_port(i).get_name(), system.get_output_port(i).size()) for i in range(system.num_output_ports())])


def test_ports_are_the_same_for_every_setting():
    reference = ([(name, 2) for name in INPUTS], [("compensation_torque", 2)])
    for (gravity, inertia, coriolis_term), friction in itertools.product(SWITCHES, [None, FRICTION]):
        switches = dict(gravity=gravity, inertia=inertia, coriolis_term=coriolis_term)
        assert port_signature(DynamicsCompensator(gravity_torque, mass_matrix, coriolis, 2, friction=friction,
                                                  **switches)) == reference
        assert port_signature(ModelCompensator(gravity_torque, mass_matrix, coriolis, 2, **switches)) == reference


@pytest.mark.parametrize("kwargs, name", [
    (dict(num_joints=0), "num_joints"),
    (dict(reflected_inertia=[0.01, -0.01]), "reflected_inertia"),
    (dict(reflected_inertia=[0.01, 0.01, 0.01]), "reflected_inertia"),
    (dict(gravity_torque=None), "gravity_torque"),
    (dict(mass_matrix=None), "mass_matrix"),
    (dict(coriolis=None, coriolis_term=True), "coriolis"),
    (dict(friction=FrictionParameters()), "friction"),  # three joints' worth for a two-joint model
    (dict(friction=FrictionParameters(coulomb=[-1.0, 0.0], viscous=[0.0, 0.0], stribeck=[0.0, 0.0])), "coulomb"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    args = dict(gravity_torque=gravity_torque, mass_matrix=mass_matrix, coriolis=coriolis, num_joints=2)
    with pytest.raises(ValueError, match=name):
        DynamicsCompensator(**{**args, **kwargs})
