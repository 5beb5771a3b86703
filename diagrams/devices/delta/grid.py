"""The discretized workspace of the Delta-like device (the calibration grid of the paper's Section 4).

A vertex of the regular grid origin + spacing * (i, j, k) is reachable when both chains' inverse
kinematics lies inside the joint limits and the device is away from singularities by
`singularity_margin`: the inverse condition number sigma_min / sigma_max of J_a (every entry in rad/m,
so the ratio is meaningful) and the normalized chain determinants cos^2(gamma_i) sin(beta_i - alpha_i)
(kinematics.normalized_chain_determinant) are all at least the margin. The volume is count * spacing^3.
The candidate vertices are those in the box every chain can reach (|C_i1 - C_i3| <= l_C2C3 + l_C1C2).
"""

from dataclasses import dataclass

import numpy as np

from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.model_calibration import check_vertex_count

DEFAULT_SPACING_M = DELTA["grid_spacing_m"].value  # m, the paper's grid (Section 4.2)
DEFAULT_SINGULARITY_MARGIN = 0.05


@dataclass
class WorkspaceGrid:
    """Reachable vertices of a regular grid (lengths in m)."""

    spacing_m: float
    origin_m: np.ndarray  # (3,) m, a grid vertex (reachable or not)
    indices: np.ndarray  # (N, 3) int, vertex = origin + spacing * index
    points: np.ndarray  # (N, 3) m, the reachable vertices
    q: np.ndarray  # (N, 2, 3) rad, their joint angles
    singularity_margin: float

    @property
    def count(self) -> int:
        return int(self.points.shape[0])

    @property
    def volume_m3(self) -> float:
        """count * spacing^3, m^3."""
        return self.count * self.spacing_m**3


def reachable_mask(params: DeltaParameters, points, singularity_margin: float = DEFAULT_SINGULARITY_MARGIN):
    """(ok (N,) bool, q (N, 2, 3) rad): IK inside the limits and both singularity measures >= margin."""
    q, ok = kinematics.inverse_kinematics_batch(params, points)
    if np.any(ok):
        good = q[ok]
        fine = kinematics.inverse_condition_number(kinematics.active_jacobian(params, good)) >= singularity_margin
        fine &= np.all(np.abs(kinematics.normalized_chain_determinant(params, good)) >= singularity_margin, axis=-1)
        ok[np.flatnonzero(ok)[~fine]] = False
    q[~ok] = np.nan
    return ok, q


def workspace_grid(
    params: DeltaParameters,
    spacing: float = DEFAULT_SPACING_M,
    *,
    singularity_margin: float = DEFAULT_SINGULARITY_MARGIN,
    origin=(0.0, 0.0, 0.0),
) -> WorkspaceGrid:
    """The reachable vertices of the grid of `spacing` (m) through `origin` (m, global frame)."""
    if isinstance(spacing, bool) or not isinstance(spacing, (int, float)) or not np.isfinite(spacing) or spacing <= 0:
        raise ValueError(f"spacing must be a positive length in m, got {spacing!r}")
    if isinstance(singularity_margin, bool) or not isinstance(singularity_margin, (int, float)) or not 0 <= singularity_margin < 1:
        raise ValueError(f"singularity_margin must be a number in [0, 1), got {singularity_margin!r}")
    origin = np.asarray(origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"origin must be a finite 3-vector in m, got {origin.tolist()}")
    reach = params.l_C2C3 + params.l_C1C2
    lo = np.full(3, -np.inf)
    hi = np.full(3, np.inf)
    for chain in (1, 2):
        centre = kinematics.chain_mount(params, chain) - kinematics.chain_offset(params, chain)
        lo, hi = np.maximum(lo, centre - reach), np.minimum(hi, centre + reach)
    if np.any(lo > hi):
        return WorkspaceGrid(float(spacing), origin, np.zeros((0, 3), int), np.zeros((0, 3)), np.zeros((0, 2, 3)), singularity_margin)
    first, last = np.ceil((lo - origin) / spacing), np.floor((hi - origin) / spacing)
    check_vertex_count(np.maximum(last - first + 1, 0), spacing)
    axes = [np.arange(first[k], last[k] + 1) for k in range(3)]
    index = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    points = origin + spacing * index
    ok, q = reachable_mask(params, points, singularity_margin)
    return WorkspaceGrid(float(spacing), origin, index[ok].astype(int), points[ok], q[ok], float(singularity_margin))
