"""Delta-like device kinematics: the chain model reproduces eq. (3), IK inverts FK, J_a is the derivative
of IK, and the 20 mm workspace grid has about the paper's 3023 vertices."""

import numpy as np
import pytest

from hapticsim.diagrams.devices.delta import kinematics as kin
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters


@pytest.fixture(scope="module")
def params():
    return load_delta_parameters()


@pytest.fixture(scope="module")
def grid20(params):
    return workspace_grid(params, 0.02)


def random_joint_angles(params, rng, count):
    """Angles of one chain uniform inside its limits (beta - alpha included), (count, 3) rad."""
    lows = np.array([params.alpha_limits[0], params.beta_limits[0], params.gamma_limits[0]])
    highs = np.array([params.alpha_limits[1], params.beta_limits[1], params.gamma_limits[1]])
    q = rng.uniform(lows, highs, size=(20 * count, 3))
    return q[kin.within_limits(params, q)][:count]


def reachable_points(params, grid, rng, count):
    """Random reachable platform positions: grid vertices jittered by up to 4 mm, kept if reachable."""
    picks = grid.points[rng.integers(0, grid.count, size=3 * count)] + rng.uniform(-0.004, 0.004, (3 * count, 3))
    _, ok = kin.inverse_kinematics_batch(params, picks)
    return picks[ok][:count]


def test_chain_derivative_is_the_printed_B_of_eq_3(params, rng=np.random.default_rng(1)):
    l1, l2 = params.l_C2C3, params.l_C1C2
    for chain in (1, 2):
        th = params.theta_i[chain - 1]
        for a, b, g in random_joint_angles(params, rng, 5):
            s, c = np.sin, np.cos
            printed = np.array([
                [l1 * s(a) * s(th), -l2 * c(g) * s(b) * s(th), -l2 * (c(b) * s(g) * s(th) + c(g) * c(th))],
                [-l1 * s(a) * c(th), l2 * c(g) * s(b) * c(th), l2 * (c(b) * s(g) * c(th) - c(g) * s(th))],
                [l1 * c(a), -l2 * c(g) * c(b), l2 * s(g) * s(b)],
            ])
            q = np.array([a, b, g])
            np.testing.assert_allclose(kin.chain_B(params, chain, q), printed, atol=1e-15)
            h = 1e-6
            fd = np.column_stack([
                (kin.chain_end(params, chain, q + h * e) - kin.chain_end(params, chain, q - h * e)) / (2 * h)
                for e in np.eye(3)
            ])
            np.testing.assert_allclose(kin.chain_B(params, chain, q), fd, atol=1e-9)


def test_forward_kinematics_keeps_the_link_lengths_and_the_platform_offset(params):
    q = np.array([0.3, 2.0, 0.2])
    for chain in (1, 2):
        end, p = kin.forward_kinematics(params, chain, q)
        assert np.linalg.norm(kin.elbow(params, chain, q) - kin.chain_mount(params, chain)) == pytest.approx(params.l_C2C3)
        assert np.linalg.norm(end - kin.elbow(params, chain, q)) == pytest.approx(params.l_C1C2)
        np.testing.assert_allclose(end - p, [0.0, (-1) ** chain * params.l, 0.0])


def test_inverse_kinematics_inverts_forward_kinematics(params):
    rng = np.random.default_rng(2)
    checked = 0
    for chain in (1, 2):
        other = 3 - chain
        q = random_joint_angles(params, rng, 300)
        _, p = kin.forward_kinematics(params, chain, q)
        q_ik, ok = kin.inverse_kinematics_batch(params, p)
        assert ok.sum() > 50  # most such points are reachable by the other chain too
        np.testing.assert_allclose(q_ik[ok, chain - 1], q[ok], atol=1e-9)
        _, p_other = kin.forward_kinematics(params, other, q_ik[ok, other - 1])
        np.testing.assert_allclose(p_other, p[ok], atol=1e-9)
        checked += ok.sum()
    assert checked > 100


def test_inverse_kinematics_refuses_unreachable_and_out_of_limit_points(params, grid20):
    assert kin.inverse_kinematics(params, [2.0, 0.0, 0.0]) is None  # beyond the arms' reach
    assert kin.inverse_kinematics(params, [0.0, 0.0, 0.0]) is None  # reachable only outside the limits
    q = kin.inverse_kinematics(params, grid20.points[0])
    assert q is not None and q.shape == (2, 3)
    with pytest.raises(ValueError, match="p must"):
        kin.inverse_kinematics(params, [0.1, 0.2])
    with pytest.raises(ValueError, match="chain"):
        kin.chain_end(params, 3, [0.0, 2.0, 0.0])


def test_active_jacobian_is_the_derivative_of_inverse_kinematics(params, grid20):
    rng = np.random.default_rng(3)
    h = 1e-6
    for p in reachable_points(params, grid20, rng, 25):
        q = kin.inverse_kinematics(params, p)
        J = kin.full_jacobian(params, q)
        fd = np.column_stack([
            (kin.inverse_kinematics(params, p + h * e) - kin.inverse_kinematics(params, p - h * e)).ravel() / (2 * h)
            for e in np.eye(3)
        ])
        np.testing.assert_allclose(J, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())
        np.testing.assert_allclose(kin.active_jacobian(params, q), fd[list(kin.ACTIVE_ROWS)], rtol=1e-6,
                                   atol=1e-6 * np.abs(fd).max())


def test_chain_determinant_has_the_closed_form(params):
    q = random_joint_angles(params, np.random.default_rng(4), 20)
    det = np.linalg.det(kin.chain_B(params, 1, q)) / (params.l_C2C3 * params.l_C1C2**2)
    np.testing.assert_allclose(det, kin.normalized_chain_determinant(params, np.stack([q, q], axis=1))[:, 0], atol=1e-12)


def test_the_20_mm_grid_has_about_the_papers_3023_vertices(params, grid20):
    print(f"20 mm grid: {grid20.count} vertices, volume {grid20.volume_m3:.4f} m^3")
    assert 2500 <= grid20.count <= 3600
    assert grid20.volume_m3 == pytest.approx(grid20.count * 0.02**3)
    np.testing.assert_allclose(grid20.points, grid20.origin_m + 0.02 * grid20.indices, atol=1e-12)
    assert len({tuple(i) for i in grid20.indices}) == grid20.count
    # Every vertex is reachable, inside the limits and away from the singularities.
    q, ok = kin.inverse_kinematics_batch(params, grid20.points)
    assert ok.all()
    assert np.all(kin.inverse_condition_number(kin.active_jacobian(params, q)) >= grid20.singularity_margin)


def test_vertex_count_scales_as_the_inverse_cube_of_the_spacing(params, grid20):
    grid30 = workspace_grid(params, 0.03)
    ratio = grid20.count / grid30.count
    assert ratio == pytest.approx((0.03 / 0.02) ** 3, rel=0.15)
    assert grid30.volume_m3 == pytest.approx(grid20.volume_m3, rel=0.15)


def test_a_larger_singularity_margin_removes_vertices(params, grid20):
    strict = workspace_grid(params, 0.02, singularity_margin=0.2)
    assert 0 < strict.count < grid20.count
    with pytest.raises(ValueError, match="spacing"):
        workspace_grid(params, 0.0)
    with pytest.raises(ValueError, match="singularity_margin"):
        workspace_grid(params, 0.02, singularity_margin=1.5)
