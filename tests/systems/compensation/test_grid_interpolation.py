"""Validity-weighted trilinear interpolation (eqs. (13) to (17)): exact at vertices and for affine fields,
weights that sum to 1, missing corners left out, a stated policy outside the grid."""

import numpy as np
import pytest

from hapticsim.systems.compensation.grid_interpolation import GridInterpolator

ORIGIN = np.array([0.1, -0.2, -0.3])
SPACING = 0.02
SHAPE = (6, 5, 4)


def vertices():
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in SHAPE], indexing="ij"), axis=-1)
    return ORIGIN + SPACING * idx


def affine(points):
    A = np.array([[1.0, -2.0, 0.5], [0.3, 0.0, 4.0]])
    return points @ A.T + np.array([0.7, -1.1])


def random_points(rng, count):
    upper = ORIGIN + SPACING * (np.array(SHAPE) - 1)
    return rng.uniform(ORIGIN, upper, (count, 3))


def test_exact_at_the_vertices_with_unit_weight():
    values = np.random.default_rng(0).normal(size=SHAPE + (2,))
    grid = GridInterpolator(ORIGIN, SPACING, values, np.ones(SHAPE, bool))
    for index in [(0, 0, 0), (5, 4, 3), (2, 3, 1), (5, 0, 3)]:
        result = grid.lookup(vertices()[index])
        np.testing.assert_allclose(result.value, values[index], atol=1e-12)
        assert result.weights.max() == pytest.approx(1.0)


def test_exact_for_any_affine_field_and_weights_sum_to_one():
    grid = GridInterpolator(ORIGIN, SPACING, affine(vertices()), np.ones(SHAPE, bool))
    for p in random_points(np.random.default_rng(1), 200):
        result = grid.lookup(p)
        np.testing.assert_allclose(result.value, affine(p), atol=1e-12)
        assert result.weights.sum() == pytest.approx(1.0)
        assert np.all(result.weights >= 0)


def test_cells_with_missing_vertices_use_only_the_valid_ones():
    values = affine(vertices())
    valid = np.ones(SHAPE, bool)
    valid[2, 2, 1] = False
    values[2, 2, 1] = 1e6  # garbage where the device never went: it must not leak in
    grid = GridInterpolator(ORIGIN, SPACING, values, valid)
    p = vertices()[2, 2, 1] + np.array([0.4, 0.3, 0.6]) * SPACING
    result = grid.lookup(p)
    missing = [i for i, v in enumerate(result.vertices) if tuple(v) == (2, 2, 1)]
    assert len(missing) == 1 and result.weights[missing[0]] == 0.0 and not result.valid[missing[0]]
    assert result.weights.sum() == pytest.approx(1.0)
    # The renormalized weights of eq. (17), computed by hand.
    t = np.array([0.4, 0.3, 0.6])
    w0 = np.array([np.prod(np.where(c, t, 1 - t)) for c in result.vertices - result.vertices[0]])
    k = result.valid.astype(float)
    np.testing.assert_allclose(result.weights, w0 * k / (w0 * k).sum(), atol=1e-12)
    assert np.abs(result.value).max() < 10


def test_outside_the_grid_clamp_or_refuse():
    values = affine(vertices())
    clamp = GridInterpolator(ORIGIN, SPACING, values, np.ones(SHAPE, bool), policy="clamp")
    outside = ORIGIN - np.array([0.05, 0.0, 0.0]) + np.array([0.0, 0.03, 0.03])
    result = clamp.lookup(outside)
    assert not result.inside
    np.testing.assert_allclose(result.value, affine(np.clip(outside, ORIGIN, None)), atol=1e-12)
    refuse = GridInterpolator(ORIGIN, SPACING, values, np.ones(SHAPE, bool), policy="none")
    assert refuse.lookup(outside).value is None
    assert refuse(vertices()[1, 1, 1]) is not None


def test_a_cell_without_any_valid_corner_takes_the_nearest_valid_vertex():
    values = affine(vertices())
    valid = np.zeros(SHAPE, bool)
    valid[5, 4, 3] = True
    grid = GridInterpolator(ORIGIN, SPACING, values, valid)
    np.testing.assert_allclose(grid(vertices()[0, 0, 0] + 0.01), values[5, 4, 3])


@pytest.mark.parametrize("kwargs, message", [
    (dict(values=np.zeros((2, 2, 2, 1)), valid=np.zeros((2, 2, 2), bool)), "no valid vertex"),
    (dict(values=np.zeros((2, 2, 1)), valid=np.ones((2, 2, 2), bool)), "values must be"),
    (dict(values=np.zeros((1, 2, 2, 1)), valid=np.ones((1, 2, 2), bool)), "at least 2"),
])
def test_bad_grids_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GridInterpolator(ORIGIN, SPACING, **kwargs)


def test_the_fast_path_gives_the_general_lookups_values():
    rng = np.random.default_rng(3)
    values = rng.normal(size=SHAPE + (3,))
    valid = rng.uniform(size=SHAPE) > 0.2
    grid = GridInterpolator(ORIGIN, SPACING, values, valid)
    points = np.vstack([random_points(rng, 300), ORIGIN - 0.01, ORIGIN + 1.0])
    for p in points:
        np.testing.assert_allclose(grid(p), grid.lookup(p).value, atol=1e-12)


@pytest.mark.parametrize("policy", ["clamp", "none"])
def test_many_points_at_once_give_each_points_value_bit_for_bit(policy):
    rng = np.random.default_rng(4)
    values = rng.normal(size=SHAPE + (3,))
    valid = rng.uniform(size=SHAPE) > 0.4  # some cells without a weighted valid corner
    grid = GridInterpolator(ORIGIN, SPACING, values, valid, policy=policy)
    upper = ORIGIN + SPACING * (np.array(SHAPE) - 1)
    points = np.vstack([random_points(rng, 500), vertices().reshape(-1, 3), upper,
                        rng.uniform(ORIGIN - 0.03, upper + 0.03, (200, 3))])  # on the faces, and outside
    together = grid.values_at(points)
    assert len(together) == len(points)
    for point, value in zip(points, together):
        alone = grid(point)
        assert (value is None) == (alone is None)
        if alone is not None:
            assert np.array_equal(value, alone)
    if policy == "none":
        assert any(value is None for value in together)
