"""Passive compensation of the Delta-like device (delta/passive.py): a constant upward force f_n on the platform
lowers the minimum-norm motor torques as (J_a^T)^+ (F_e - f_n e_z), and eq. (12) sets the counterweight mass."""

import dataclasses

import numpy as np
import pytest

from hapticsim.diagrams.devices.delta import statics
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.delta.passive import (
    PassiveDesign,
    compensated_motor_torques,
    global_max_torque,
    torque_response,
)


@pytest.fixture(scope="module")
def params():
    return load_delta_parameters()


@pytest.fixture(scope="module")
def grid(params):
    return workspace_grid(params, 0.02)


def test_counterweight_mass_follows_the_lever_rule():
    # eq. (12): f_m / f_n = P_nP_0 / P_mP_0 and f_m = m_cw g.
    design = PassiveDesign(f_n=3.2, leverage=2.0, g=9.81)
    assert design.f_m == pytest.approx(6.4)
    assert design.counterweight_kg == pytest.approx(6.4 / 9.81)
    back = PassiveDesign.from_counterweight(design.counterweight_kg, 2.0, 9.81)
    assert back.f_n == pytest.approx(3.2)
    assert design.reflected_mass_kg == pytest.approx(design.counterweight_kg / 4)


def test_platform_weight_alone_is_cancelled_exactly(params, grid):
    # With massless links the device needs only the platform's weight along z; f_n equal to it leaves nothing.
    massless = dataclasses.replace(params, m_1=0.0, m_2=0.0, m_3=0.0, m_4=0.0, m_5=0.0)
    weight = (params.m_e + params.m_aux) * params.g
    assert np.max(np.abs(compensated_motor_torques(massless, grid, 0.0))) > 0.1
    M_a = compensated_motor_torques(massless, grid.q, PassiveDesign(weight, g=params.g))
    assert np.max(np.abs(M_a)) < 1e-12
    assert global_max_torque(massless, grid, weight) < 1e-12


def test_torques_hold_the_reduced_force_and_are_affine_in_f_n(params, grid):
    q = grid.q[::37]
    f_n = 2.7
    M_a = compensated_motor_torques(params, q, f_n)
    J_a = statics.kinematics.active_jacobian(params, q)
    F_e = statics.balancing_force_from_q(params, q) - np.array([0.0, 0.0, f_n])
    np.testing.assert_allclose(np.einsum("nji,nj->ni", J_a, M_a), F_e, atol=1e-9)  # J_a^T M_a = F_e - f_n e_z
    M0, dM = torque_response(params, q)
    np.testing.assert_allclose(M_a, M0 + f_n * dM, atol=1e-12)
    # One configuration through the statics module's own single-point path.
    balance = statics.gravity_balance(params, grid.points[5])
    expected = statics.minimum_norm_motor_torques(balance.J_a, balance.F_e - np.array([0.0, 0.0, f_n]))
    np.testing.assert_allclose(compensated_motor_torques(params, balance.q, f_n), expected, atol=1e-12)


def test_no_force_gives_the_uncompensated_maximum(params, grid):
    _, M_a, ok = statics.gravity_balance_batch(params, grid.points)
    assert ok.all()
    assert global_max_torque(params, grid, 0.0) == pytest.approx(np.max(np.abs(M_a)), rel=1e-12)


def test_an_upward_force_lowers_the_global_maximum_until_it_overshoots(params, grid):
    none = global_max_torque(params, grid, 0.0)
    assert global_max_torque(params, grid, 3.0) < none
    # A force as large as the whole device's weight times two pushes the platform up harder than gravity pulls.
    assert global_max_torque(params, grid, 2 * params.total_mass() * params.g) > global_max_torque(params, grid, 3.0)
