"""Friction: the closed form's limits and symmetry, its parameter checks, and the system around it."""

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

from hapticsim.systems.compensation.friction import FrictionModel, FrictionParameters, friction_torque

PARAMS = FrictionParameters(coulomb=[0.02, 0.05, 0.03], viscous=[0.001, 0.004, 0.002],
                            stribeck=[0.01, 0.03, 0.0], stribeck_velocity=0.05, smoothing_velocity=0.01)
COULOMB, VISCOUS, STRIBECK = (np.array(x) for x in (PARAMS.coulomb, PARAMS.viscous, PARAMS.stribeck))


@pytest.mark.parametrize("v", [[0.003, -0.02, 0.1], [1.0, 2.0, -3.0], [-1e-4, 5e-3, 0.04]])
def test_odd_in_velocity_and_dissipative(v):
    v = np.array(v)
    np.testing.assert_array_equal(friction_torque(PARAMS, -v), -friction_torque(PARAMS, v))
    # The joint feels -tau_f, which must take power out of it: tau_f * v >= 0 joint by joint.
    assert np.all(friction_torque(PARAMS, v) * v > 0)


def test_zero_at_rest():
    np.testing.assert_array_equal(friction_torque(PARAMS, np.zeros(3)), np.zeros(3))


@pytest.mark.parametrize("speed", [1.0, 3.0, 10.0])
def test_coulomb_plus_viscous_far_from_zero_speed(speed):
    """|v| >> smoothing_velocity and stribeck_velocity: tanh -> sign, the Stribeck excess gone."""
    for v in (np.array([speed, -speed, 2 * speed]), -np.array([speed, -speed, 2 * speed])):
        np.testing.assert_allclose(friction_torque(PARAMS, v), COULOMB * np.sign(v) + VISCOUS * v, rtol=1e-12)


@pytest.mark.parametrize("v", [1e-5, 1e-4, 5e-4])
def test_breakaway_level_just_above_zero_speed(v):
    """|v| << stribeck_velocity: the level is coulomb + stribeck, times the smoothing tanh."""
    v = np.full(3, v)
    expected = (COULOMB + STRIBECK) * np.tanh(v / PARAMS.smoothing_velocity) + VISCOUS * v
    np.testing.assert_allclose(friction_torque(PARAMS, v), expected, rtol=1e-4)
    # And the excess really decays: at a few stribeck_velocity the level is back to coulomb.
    fast = np.full(3, 4 * PARAMS.stribeck_velocity)
    np.testing.assert_allclose(friction_torque(PARAMS, fast), COULOMB + VISCOUS * fast, rtol=1e-6)


def test_system_outputs_the_closed_form():
    system = FrictionModel(PARAMS)
    context = system.CreateDefaultContext()
    for v in ([0.0, 0.0, 0.0], [0.004, -0.3, 2.0], [-1.0, 0.01, -0.05]):
        system.GetInputPort("joint_velocity").FixValue(context, v)
        np.testing.assert_allclose(system.GetOutputPort("friction_torque").Eval(context),
                                   friction_torque(PARAMS, np.array(v)), rtol=1e-15)


def test_system_takes_its_size_from_the_parameters_and_keeps_a_copy():
    params = FrictionParameters(coulomb=[0.1] * 4, viscous=[0.0] * 4, stribeck=[0.0] * 4)
    system = FrictionModel(params)
    assert system.GetInputPort("joint_velocity").size() == 4
    assert system.GetOutputPort("friction_torque").size() == 4
    params.coulomb[0] = 10.0  # a later edit must not reach the built system
    context = system.CreateDefaultContext()
    system.GetInputPort("joint_velocity").FixValue(context, np.ones(4))
    assert system.GetOutputPort("friction_torque").Eval(context)[0] == pytest.approx(0.1 * np.tanh(100.0))


def test_defaults_load_from_yaml_and_are_valid():
    params = yaml_load_typed(schema=FrictionParameters, data="coulomb: [0.1, 0.2, 0.3]\nstribeck_velocity: 0.1\n")
    assert params.coulomb == [0.1, 0.2, 0.3] and params.viscous == [0.0, 0.0, 0.0]
    assert params.stribeck_velocity == 0.1 and params.smoothing_velocity == 0.01
    assert params.validate() is params
    assert FrictionParameters().validate() is not None


@pytest.mark.parametrize("change, field", [
    (dict(coulomb=[0.1, -0.1, 0.0]), "coulomb"),
    (dict(viscous=[0.0, 0.0, -1e-3]), "viscous"),
    (dict(stribeck=[-0.1, 0.0, 0.0]), "stribeck"),
    (dict(viscous=[0.0, 0.0]), "viscous"),
    (dict(stribeck=[0.0, 0.0, 0.0, 0.0]), "stribeck"),
    (dict(coulomb=[float("nan"), 0.0, 0.0]), "coulomb"),
    (dict(stribeck_velocity=0.0), "stribeck_velocity"),
    (dict(smoothing_velocity=-0.01), "smoothing_velocity"),
    (dict(coulomb=[], viscous=[], stribeck=[]), "coulomb"),
])
def test_validate_names_the_bad_field(change, field):
    params = FrictionParameters(**change)
    with pytest.raises(ValueError, match=rf"^my_joint_friction: {field} "):
        params.validate("my_joint_friction")
    with pytest.raises(ValueError, match=field):
        FrictionModel(params)
