"""What every device's `model` calibration shares: the validity margin and the grid's box.

The model calibration itself (Device.model_calibration) is each device's: a static solve at every grid
vertex from its model, no simulation. A vertex is valid where the inverse kinematics lands inside the
joint limits and away from singularities (the same margin as the workspace evaluations).
"""

import math

import numpy as np

SINGULARITY_MARGIN = 0.05

# The most candidate vertices a grid's box may have. A model calibration holds a few hundred bytes a
# candidate: the delta device's box at 5 mm (the finest spacing of its grid study) has 6.0 million, takes
# 1.7 GB and half a minute; 0.1 mm would ask for terabytes.
MAX_GRID_VERTICES = 10_000_000


def check_vertex_count(counts, spacing: float) -> None:
    """ValueError unless a box of counts[k] vertices along each axis has at most MAX_GRID_VERTICES."""
    total = math.prod(int(n) for n in counts)
    if total > MAX_GRID_VERTICES:
        finest = spacing * (total / MAX_GRID_VERTICES) ** (1 / 3)
        raise ValueError(f"a grid spacing of {spacing:g} m gives {total:,} vertices, more than the "
                         f"{MAX_GRID_VERTICES:,} a grid may have: choose one of about {finest:.2g} m or more")


def box_grid(low_m, high_m, spacing):
    """Vertices at integer multiples of spacing covering [low, high]: (origin, shape).

    ValueError if that is more than MAX_GRID_VERTICES, found before anything of that size is allocated.
    """
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a positive length in m, got {spacing!r}")
    first = np.floor(np.asarray(low_m) / spacing).astype(int)
    last = np.ceil(np.asarray(high_m) / spacing).astype(int)
    shape = tuple(int(n) for n in last - first + 1)
    check_vertex_count(shape, spacing)
    return first * spacing, shape


def full_cubes(valid: np.ndarray) -> np.ndarray:
    """(n, 3) int, the lower corners of the cubes whose eight corners are all valid."""
    v = valid
    full = v[:-1, :-1, :-1] & v[1:, :-1, :-1] & v[:-1, 1:, :-1] & v[:-1, :-1, 1:] & v[1:, 1:, :-1] & \
        v[1:, :-1, 1:] & v[:-1, 1:, 1:] & v[1:, 1:, 1:]
    return np.argwhere(full)


def check_has_a_cube(valid: np.ndarray, spacing: float) -> None:
    """ValueError unless some cube of the grid has eight valid corners: else nothing can be interpolated."""
    if valid.ndim != 3 or min(valid.shape) < 2 or not full_cubes(valid).size:
        raise ValueError(f"a grid spacing of {spacing:g} m gives {int(valid.sum())} valid vertices and no cube "
                         "of 8 valid ones to interpolate in: choose a finer spacing")
