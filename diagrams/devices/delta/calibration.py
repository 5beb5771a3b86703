"""The delta device's model calibration and holding forces, from its statics (eqs. (10), (11))."""

import numpy as np

from hapticsim.diagrams.common.grid_file import CalibrationGrid, parameter_fingerprint
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.statics import gravity_balance_batch
from hapticsim.diagrams.devices.model_calibration import SINGULARITY_MARGIN, check_valid_count


def calibrate_delta_by_model(params: DeltaParameters, spacing: float) -> CalibrationGrid:
    """F_e (eq. (10)) and M_a (eq. (11)) at every reachable vertex of the delta device."""
    reach = workspace_grid(params, spacing, singularity_margin=SINGULARITY_MARGIN)
    check_valid_count(np.ones(reach.count, bool), spacing)  # the box below is that of the reachable vertices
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
    check_valid_count(valid, spacing)  # the statics may refuse some of them
    return CalibrationGrid("delta", parameter_fingerprint(params), "model",
                           {"spacing_m": spacing, "singularity_margin": SINGULARITY_MARGIN},
                           origin, float(spacing), valid, forces, torques, np.ones(shape, bool))


def delta_true_force_batch(params: DeltaParameters, points) -> tuple[np.ndarray, np.ndarray]:
    """F_e (eq. (10)) at many platform positions: (forces (N, 3) N, ok (N,)); rows not ok are NaN."""
    forces, _, ok = gravity_balance_batch(params, points)
    return forces, ok
