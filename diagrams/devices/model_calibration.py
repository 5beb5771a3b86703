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


# A grid needs the eight vertices of one cube's worth to interpolate in.
MIN_VALID_VERTICES = 8


def check_valid_count(valid: np.ndarray, spacing: float) -> None:
    """ValueError if fewer than MIN_VALID_VERTICES of the grid are valid."""
    count = int(np.count_nonzero(valid))
    if count < MIN_VALID_VERTICES:
        raise ValueError(f"a grid spacing of {spacing:g} m gives {count} valid vertices, fewer than the "
                         f"{MIN_VALID_VERTICES} of one cube: choose a finer spacing")
