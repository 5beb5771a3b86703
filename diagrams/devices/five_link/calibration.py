"""The five-link device's model calibration and holding forces, from its closed-form model (analytic.py)."""

import numpy as np

from hapticsim.diagrams.common.grid_file import CalibrationGrid, parameter_fingerprint
from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.kinematics import (
    five_link_inverse_kinematics_batch,
    inverse_condition_number,
)
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.diagrams.devices.five_link.workspace import compute_workspace
from hapticsim.diagrams.devices.model_calibration import SINGULARITY_MARGIN, box_grid, check_valid_count


def calibrate_five_link_by_model(params: FiveLinkParameters, spacing: float) -> CalibrationGrid:
    """N(theta) and the handle force J^-T N that holds the five-link device at every reachable vertex."""
    bounds = compute_workspace(params, samples=20_000).bounds_m
    origin, shape = box_grid(bounds[0], bounds[1], spacing)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1).reshape(-1, 3)
    points = origin + spacing * idx
    theta, ok = five_link_inverse_kinematics_batch(params, points)
    ok[ok] &= inverse_condition_number(params, theta[ok]) >= SINGULARITY_MARGIN
    forces, torques = np.zeros((len(points), 3)), np.zeros((len(points), 3))
    for i in np.flatnonzero(ok):
        N = analytic.gravity_torque(params, theta[i])
        torques[i] = N
        forces[i] = np.linalg.solve(analytic.jacobian(params, theta[i]).T, N)
    check_valid_count(ok.reshape(shape), spacing)
    return CalibrationGrid("five-link", parameter_fingerprint(params), "model",
                           {"spacing_m": spacing, "singularity_margin": SINGULARITY_MARGIN},
                           np.asarray(origin, float), float(spacing), ok.reshape(shape),
                           forces.reshape(shape + (3,)), torques.reshape(shape + (3,)), np.ones(shape, bool))


def five_link_true_force_batch(params: FiveLinkParameters, points) -> tuple[np.ndarray, np.ndarray]:
    """The handle force J^-T N(theta) that holds the five-link device, at many handle positions.

    (forces (N, 3) N, ok (N,)): ok where the inverse kinematics lands inside the joint limits and J is
    invertible; rows not ok are NaN. The same numbers as calibrate_five_link_by_model at its vertices.
    """
    theta, ok = five_link_inverse_kinematics_batch(params, points)
    forces = np.full((len(ok), 3), np.nan)
    if np.any(ok):
        t = theta[ok].T  # (3, n): the analytic model broadcasts over the trailing axis
        J = np.moveaxis(analytic.jacobian(params, t), -1, 0)  # (n, 3, 3)
        N = analytic.gravity_torque(params, t).T  # (n, 3)
        invertible = np.abs(np.linalg.det(J)) > 1e-12 * np.abs(J).max(axis=(1, 2)) ** 3
        rows = np.flatnonzero(ok)
        ok[rows[~invertible]] = False
        J_T = np.swapaxes(J[invertible], 1, 2)
        forces[rows[invertible]] = np.linalg.solve(J_T, N[invertible][..., None])[..., 0]
    return forces, ok
