"""The reachable workspace of the five-link device, as the paper's Fig. 5 shows it (60 cm x 30 cm x 80 cm).

A handle position p (m, base frame) is reachable when its inverse kinematics lies inside every joint
limit (theta1, theta2, theta3 and theta2 - theta3) and the Jacobian there is well conditioned: its
inverse condition number sigma_min / sigma_max (dimensionless; every column of J is in m/rad, so the
ratio is meaningful) is at least `singularity_margin`. The margin keeps the device away from the
singularities r = 0 (handle on the yaw axis) and theta2 - theta3 in {0, pi} (parallelogram folded),
where J^T F cannot render some forces and J^-T amplifies torques without bound.

Kinematics (closed form, vectorized with numpy): r = L1 cos(theta3) + L3 cos(theta2) is the handle's
distance from the yaw axis, p = (-r sin(theta1), r cos(theta1), L1 sin(theta3) + L3 sin(theta2)).
J(theta) = R_z(theta1) J(0, theta2, theta3), so the conditioning does not depend on theta1, and
|det J| = |r| L1 L3 |sin(theta2 - theta3)|.
"""

from dataclasses import dataclass

import numpy as np

from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.kinematics import (
    five_link_inverse_kinematics_batch,
    inverse_condition_number,
    within_limits,
)
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters


def _sample_joint_box(params: FiveLinkParameters, count: int, rng, boundary_fraction: float) -> np.ndarray:
    """About `count` samples of theta inside the joint limits (N, 3), rad.

    Uniform in the box of the three joint ranges, rejected on the theta2 - theta3 limit. A fraction
    `boundary_fraction` of them is snapped onto one face of the limits (one of the eight bounds,
    theta2 - theta3 included), because the workspace's extreme points lie on those faces and uniform
    samples would reach them only approximately.
    """
    lows = np.array([params.theta1_limits[0], params.theta2_limits[0], params.theta3_limits[0]])
    highs = np.array([params.theta1_limits[1], params.theta2_limits[1], params.theta3_limits[1]])
    out, have = [], 0
    while have < count:
        batch = max(2 * (count - have), 1024)
        theta = rng.uniform(lows, highs, size=(batch, 3))
        snap = rng.random(batch) < boundary_fraction
        face = rng.integers(0, 8, size=batch)
        for f in range(6):  # faces of the three joint ranges
            rows = snap & (face == f)
            theta[rows, f // 2] = (lows if f % 2 == 0 else highs)[f // 2]
        for f, bound in ((6, params.theta2_minus_theta3_limits[0]), (7, params.theta2_minus_theta3_limits[1])):
            rows = snap & (face == f)
            theta[rows, 1] = theta[rows, 2] + bound
        theta = theta[within_limits(params, theta)]
        out.append(theta)
        have += theta.shape[0]
    return np.concatenate(out)[:count]


def _check_count(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer of at least {minimum}, got {value!r}")
    return int(value)


def _check_margin(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value < 1.0:
        raise ValueError(f"singularity_margin must be a number in [0, 1), got {value!r}")
    return float(value)


def sample_reachable_configurations(
    params: FiveLinkParameters, count: int, *, singularity_margin: float = 0.05, seed: int = 0
) -> np.ndarray:
    """`count` configurations (count, 3) rad, uniform in joint space over the reachable region.

    The region: inside every joint limit, with inverse condition number of J >= singularity_margin.
    """
    count = _check_count("count", count, 1)
    margin = _check_margin(singularity_margin)
    rng = np.random.default_rng(seed)
    out, have = [], 0
    while have < count:
        theta = _sample_joint_box(params, 2 * (count - have) + 16, rng, boundary_fraction=0.0)
        theta = theta[inverse_condition_number(params, theta) >= margin]
        out.append(theta)
        have += theta.shape[0]
    return np.concatenate(out)[:count]


@dataclass
class WorkspaceResult:
    """The reachable workspace (all lengths in m, volumes in m^3)."""

    points: np.ndarray  # (N, 3) m: the Monte-Carlo sample points found reachable (uniform in space)
    extents_m: np.ndarray  # (3,) m: peak-to-peak extent along x, y, z
    bounds_m: np.ndarray  # (2, 3) m: row 0 the minimum, row 1 the maximum per axis
    volume_m3: float  # m^3, Monte-Carlo estimate of the reachable volume
    volume_std_error_m3: float  # m^3, its standard error (binomial)
    singularity_margin: float  # the inverse-condition-number threshold used
    samples: int  # Monte-Carlo sample points drawn in the box
    box_m: np.ndarray  # (2, 3) m: the box the Monte-Carlo points were drawn in
    reachable_fraction: float  # share of the box's points found reachable


def compute_workspace(
    params: FiveLinkParameters,
    *,
    samples: int = 200_000,
    joint_samples: int = 50_000,
    singularity_margin: float = 0.05,
    seed: int = 0,
) -> WorkspaceResult:
    """The reachable workspace: its bounding box, extents and volume (see the module docstring).

    1. Bounds: `joint_samples` configurations inside the joint limits (half of them on the limits'
       faces), mapped through the forward kinematics; those meeting the singularity margin give the
       bounding box, padded by 5 % of the extent on every side to cover what the samples missed.
    2. Volume: `samples` points uniform in that box B; a point is reachable when its inverse kinematics
       (five_link_inverse_kinematics) exists inside the limits and meets the margin. With k of n
       points reachable, the estimator is V = vol(B) k / n, unbiased since the reachable set lies in
       B, with standard error vol(B) sqrt(p (1 - p) / n), p = k / n (a binomial proportion).
       Should a reachable point fall in the outer half of the padding (the box may be too tight), the
       padding is doubled and the estimate redone.

    The defaults (200 000 + 50 000 samples) take about 0.3 s and give the volume to about 0.4 %.
    extents_m and bounds_m cover both the joint samples and the reachable Monte-Carlo points. On the
    default device the joint limits alone keep 1/cond(J) >= 0.24, so the default margin removes
    nothing there; it matters for a device with wider limits.
    """
    n = _check_count("samples", samples, 100)
    n_joint = _check_count("joint_samples", joint_samples, 100)
    margin = _check_margin(singularity_margin)
    rng = np.random.default_rng(seed)

    theta = _sample_joint_box(params, n_joint, rng, boundary_fraction=0.5)
    theta = theta[inverse_condition_number(params, theta) >= margin]
    if theta.shape[0] == 0:
        raise ValueError(
            f"singularity_margin {margin} excludes every configuration inside the joint limits"
        )
    joint_points = analytic.handle_position(params, theta.T).T
    lo, hi = joint_points.min(axis=0), joint_points.max(axis=0)

    pad_share = 0.05
    for _ in range(4):
        pad = pad_share * (hi - lo)
        box = np.array([lo - pad, hi + pad])
        box_volume = float(np.prod(box[1] - box[0]))
        U = rng.uniform(box[0], box[1], size=(n, 3))
        solution, ok = five_link_inverse_kinematics_batch(params, U)
        reachable = ok.copy()
        reachable[ok] = inverse_condition_number(params, solution[ok]) >= margin
        points = U[reachable]
        inner = np.array([lo - 0.5 * pad, hi + 0.5 * pad])
        if np.all((points >= inner[0]) & (points <= inner[1])):
            break
        pad_share *= 2
    else:
        raise RuntimeError(
            "reachable points keep reaching the bounding box's edge; the workspace is not bounded as sampled"
        )

    k = int(reachable.sum())
    share = k / n
    everything = np.concatenate([joint_points, points]) if k else joint_points
    bounds = np.array([everything.min(axis=0), everything.max(axis=0)])
    return WorkspaceResult(
        points=points,
        extents_m=bounds[1] - bounds[0],
        bounds_m=bounds,
        volume_m3=box_volume * share,
        volume_std_error_m3=box_volume * float(np.sqrt(share * (1 - share) / n)),
        singularity_margin=margin,
        samples=n,
        box_m=box,
        reachable_fraction=share,
    )
