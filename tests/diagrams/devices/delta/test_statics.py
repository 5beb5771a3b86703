"""Delta-like device gravity statics: F_e is the gradient of the potential energy (eq. (10) by virtual
work), M_a = (J_a^T)^+ F_e is exact and of minimum norm (eq. (11)), and the uncompensated device needs
more than 8 N along z somewhere in its workspace (the paper, Section 5)."""

import dataclasses

import numpy as np
import pytest

from hapticsim.diagrams.devices.delta import kinematics as kin
from hapticsim.diagrams.devices.delta import statics
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters


@pytest.fixture(scope="module")
def params():
    return load_delta_parameters()


@pytest.fixture(scope="module")
def grid20(params):
    return workspace_grid(params, 0.02)


@pytest.fixture(scope="module")
def points(params, grid20):
    """Random reachable platform positions (m): jittered grid vertices."""
    rng = np.random.default_rng(11)
    picks = grid20.points[rng.integers(0, grid20.count, size=90)] + rng.uniform(-0.004, 0.004, (90, 3))
    _, ok = kin.inverse_kinematics_batch(params, picks)
    return picks[ok][:30]


def test_balancing_force_is_the_gradient_of_the_potential_energy(params, points):
    h = 1e-5
    for p in points:
        balance = statics.gravity_balance(params, p)
        grad = np.array([
            (statics.total_potential_energy(params, p + h * e) - statics.total_potential_energy(params, p - h * e)) / (2 * h)
            for e in np.eye(3)
        ])
        np.testing.assert_allclose(balance.F_e, grad, rtol=1e-6, atol=1e-6 * np.linalg.norm(grad))


def test_joint_torques_are_the_derivatives_of_the_component_energies(params, points):
    masses = np.asarray(params.chain_masses())
    q = kin.inverse_kinematics(params, points[0])
    h = 1e-6
    fd = np.zeros((2, 3))
    for chain in range(2):
        for j in range(3):
            dq = np.zeros((2, 3))
            dq[chain, j] = h
            up = (masses * params.g * statics.component_heights(params, q + dq)).sum()
            down = (masses * params.g * statics.component_heights(params, q - dq)).sum()
            fd[chain, j] = (up - down) / (2 * h)
    np.testing.assert_allclose(statics.joint_gravity_torques(params, q), fd.ravel(), rtol=1e-7, atol=1e-9)


def test_the_energies_add_up_and_the_platform_term_is_m_e_g_z(params, points):
    p = points[0]
    energies = statics.potential_energies(params, p)
    assert energies.chains.shape == (2, 5)
    assert energies.platform == pytest.approx(params.m_e * params.g * p[2])
    assert energies.auxiliary == pytest.approx(params.m_aux * params.g * p[2])
    assert energies.total == pytest.approx(energies.chains.sum() + energies.platform + energies.auxiliary)
    assert statics.potential_energies(params, [2.0, 0.0, 0.0]) is None


def test_a_weightless_platform_on_massless_chains_needs_no_force(params, points):
    weightless = dataclasses.replace(params, g=0.0)
    np.testing.assert_allclose(statics.gravity_balance(weightless, points[0]).F_e, 0.0, atol=1e-15)
    # (Not validated: zero masses are refused in files.) A device whose only mass is the platform needs exactly its weight, whatever the chains' angles.
    light = dataclasses.replace(params, m_1=0.0, m_2=0.0, m_3=0.0, m_4=0.0, m_5=0.0)
    for p in points[:5]:
        np.testing.assert_allclose(statics.gravity_balance(light, p).F_e, [0, 0, (params.m_e + params.m_aux) * params.g],
                                   atol=1e-12)


def test_motor_torques_are_exact_and_of_minimum_norm(params, points):
    rng = np.random.default_rng(12)
    for p in points:
        b = statics.gravity_balance(params, p)
        np.testing.assert_allclose(b.J_a.T @ b.M_a, b.F_e, rtol=1e-10, atol=1e-10 * np.linalg.norm(b.F_e))
        # The null space of J_a^T (4 x 3 transposed, rank 3) is one line; M_a is orthogonal to it and
        # every other exact solution M_a + n is longer.
        _, _, vt = np.linalg.svd(b.J_a.T)
        n = vt[-1]
        np.testing.assert_allclose(b.J_a.T @ n, 0.0, atol=1e-9 * np.abs(b.J_a).max())
        assert abs(n @ b.M_a) <= 1e-10 * np.linalg.norm(b.M_a)
        for scale in rng.normal(0.0, np.linalg.norm(b.M_a), 5):
            assert np.linalg.norm(b.M_a + scale * n) > np.linalg.norm(b.M_a)


def test_batch_and_single_point_results_agree(params, points):
    F, M, ok = statics.gravity_balance_batch(params, np.vstack([points[:5], [[2.0, 0.0, 0.0]]]))
    assert ok.tolist() == [True] * 5 + [False]
    assert np.isnan(F[-1]).all() and np.isnan(M[-1]).all()
    for k in range(5):
        b = statics.gravity_balance(params, points[k])
        np.testing.assert_allclose(F[k], b.F_e, rtol=1e-12)
        np.testing.assert_allclose(M[k], b.M_a, rtol=1e-12, atol=1e-14)


def test_uncompensated_device_needs_more_than_8_N_along_z(params, grid20):
    F, M, ok = statics.gravity_balance_batch(params, grid20.points)
    assert ok.all()
    max_fz = np.abs(F[:, 2]).max()
    print(f"max |F_e z| {max_fz:.2f} N, min F_e z {F[:, 2].min():.2f} N, max |M_a| {np.abs(M).max():.3f} N*m")
    assert max_fz > 8.0
    # The force is mostly vertical and upwards: the device sags everywhere (Section 3, "most of the
    # gravity is concentrated in the direction of the Z-axis"), and never needs more than its weight
    # times a moderate leverage.
    assert F[:, 2].min() > 0.0
    assert np.median(np.linalg.norm(F[:, :2], axis=1)) < 0.5 * np.median(F[:, 2])
    assert max_fz < 3 * params.total_mass() * params.g
