"""The `model` calibration method: the holding forces and torques at every vertex from the device's model.

For design studies and as the reference the procedure calibration is judged against: a static solve
at each grid vertex, no simulation. A vertex is valid where the inverse kinematics lands inside the
joint limits and away from singularities (the same margin as the workspace evaluations).
"""

import numpy as np

from hapticsim.diagrams.common.grid_file import CalibrationGrid, parameter_fingerprint

SINGULARITY_MARGIN = 0.05


def _box_grid(low_m, high_m, spacing):
    """Vertices at integer multiples of spacing covering [low, high]: (origin, shape)."""
    first = np.floor(np.asarray(low_m) / spacing).astype(int)
    last = np.ceil(np.asarray(high_m) / spacing).astype(int)
    return first * spacing, tuple(int(n) for n in last - first + 1)


def calibrate_delta_by_model(params, spacing: float) -> CalibrationGrid:
    """F_e (eq. (10)) and M_a (eq. (11)) at every reachable vertex of the delta device."""
    from hapticsim.diagrams.devices.delta.grid import workspace_grid
    from hapticsim.diagrams.devices.delta.statics import gravity_balance_batch

    reach = workspace_grid(params, spacing, singularity_margin=SINGULARITY_MARGIN)
    low = reach.indices.min(axis=0)
    shape = tuple(int(n) for n in reach.indices.max(axis=0) - low + 1)
    origin = reach.origin_m + spacing * low
    cells = tuple((reach.indices - low).T)
    valid = np.zeros(shape, bool)
    forces, torques = np.zeros(shape + (3,)), np.zeros(shape + (4,))
    F_e, M_a, ok = gravity_balance_batch(params, reach.points)
    valid[cells] = ok
    forces[cells] = np.where(ok[:, None], F_e, 0.0)
    torques[cells] = np.where(ok[:, None], M_a, 0.0)
    return CalibrationGrid("delta", parameter_fingerprint(params), "model",
                           {"spacing_m": spacing, "singularity_margin": SINGULARITY_MARGIN},
                           origin, float(spacing), valid, forces, torques, np.ones(shape, bool))


def calibrate_five_link_by_model(params, spacing: float) -> CalibrationGrid:
    """N(theta) and the handle force J^-T N that holds the five-link device at every reachable vertex."""
    from hapticsim.diagrams.devices.five_link import analytic
    from hapticsim.diagrams.devices.five_link.kinematics import (
        five_link_inverse_kinematics_batch,
        inverse_condition_number,
    )
    from hapticsim.diagrams.devices.five_link.workspace import compute_workspace

    bounds = compute_workspace(params, samples=20_000).bounds_m
    origin, shape = _box_grid(bounds[0], bounds[1], spacing)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1).reshape(-1, 3)
    points = origin + spacing * idx
    theta, ok = five_link_inverse_kinematics_batch(params, points)
    ok[ok] &= inverse_condition_number(params, theta[ok]) >= SINGULARITY_MARGIN
    forces, torques = np.zeros((len(points), 3)), np.zeros((len(points), 3))
    for i in np.flatnonzero(ok):
        N = analytic.gravity_torque(params, theta[i])
        torques[i] = N
        forces[i] = np.linalg.solve(analytic.jacobian(params, theta[i]).T, N)
    return CalibrationGrid("five-link", parameter_fingerprint(params), "model",
                           {"spacing_m": spacing, "singularity_margin": SINGULARITY_MARGIN},
                           np.asarray(origin, float), float(spacing), ok.reshape(shape),
                           forces.reshape(shape + (3,)), torques.reshape(shape + (3,)), np.ones(shape, bool))
