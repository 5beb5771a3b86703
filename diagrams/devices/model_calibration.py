"""What every device's `model` calibration shares: the validity margin and the grid's box.

The model calibration itself (Device.model_calibration) is each device's: a static solve at every grid
vertex from its model, no simulation. A vertex is valid where the inverse kinematics lands inside the
joint limits and away from singularities (the same margin as the workspace evaluations).
"""

import numpy as np

SINGULARITY_MARGIN = 0.05


def box_grid(low_m, high_m, spacing):
    """Vertices at integer multiples of spacing covering [low, high]: (origin, shape)."""
    first = np.floor(np.asarray(low_m) / spacing).astype(int)
    last = np.ceil(np.asarray(high_m) / spacing).astype(int)
    return first * spacing, tuple(int(n) for n in last - first + 1)
