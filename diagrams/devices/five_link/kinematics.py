"""Closed-form kinematics of the five-link device over many points at once: inverse kinematics on the
unfolded branch, and the Jacobian's conditioning.

Kinematics (vectorized with numpy): r = L1 cos(theta3) + L3 cos(theta2) is the handle's distance from the
yaw axis, p = (-r sin(theta1), r cos(theta1), L1 sin(theta3) + L3 sin(theta2)). J(theta) = R_z(theta1)
J(0, theta2, theta3), so the conditioning does not depend on theta1, and |det J| = |r| L1 L3 |sin(theta2 - theta3)|.
"""

import numpy as np

from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters

# rad: joint-limit tolerance for the inverse kinematics, so that a configuration exactly on a limit
# (forward kinematics then inverse, with rounding) still counts as inside.
_LIMIT_TOLERANCE = 1e-9


def _wrap_near(angle, centre):
    """The 2 pi representative of angle closest to centre (rad): joint ranges are narrower than 2 pi."""
    return centre + np.mod(angle - centre + np.pi, 2 * np.pi) - np.pi


def within_limits(params: FiveLinkParameters, theta: np.ndarray) -> np.ndarray:
    """(N,) bool: theta (N, 3) inside every joint limit, theta2 - theta3 included."""
    tol = _LIMIT_TOLERANCE
    ok = np.ones(theta.shape[0], dtype=bool)
    for values, (lo, hi) in (
        (theta[:, 0], params.theta1_limits),
        (theta[:, 1], params.theta2_limits),
        (theta[:, 2], params.theta3_limits),
        (theta[:, 1] - theta[:, 2], params.theta2_minus_theta3_limits),
    ):
        ok &= (values >= lo - tol) & (values <= hi + tol)
    return ok


def _points(points, name="p") -> np.ndarray:
    array = np.asarray(points, dtype=float)
    if array.ndim == 1:
        array = array[np.newaxis, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(
            f"{name} must be a 3-vector or an (N, 3) array of positions in m, got shape {np.shape(points)}"
        )
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (got {points})")
    return array


def five_link_inverse_kinematics_batch(params: FiveLinkParameters, points) -> tuple[np.ndarray, np.ndarray]:
    """Inverse kinematics of many handle positions at once: (theta (N, 3) rad, ok (N,) bool).

    points: (N, 3) m, base frame. ok[i] is False when points[i] is out of the arm's reach or its
    solution breaks a joint limit; theta[i] is then NaN. See five_link_inverse_kinematics().
    """
    P = _points(points, "points")
    x, y, z = P[:, 0], P[:, 1], P[:, 2]
    L1, L3 = params.L1, params.L3
    centre = {name: 0.5 * (lo + hi) for name, (lo, hi) in params.joint_limits().items()}
    rho = np.hypot(x, y)
    # Law of cosines in the arm's (r, z) plane: |(r, z)|^2 = L1^2 + L3^2 + 2 L1 L3 cos(theta2 - theta3),
    # the same for both signs of r.
    c = (rho**2 + z**2 - L1**2 - L3**2) / (2 * L1 * L3)
    in_reach = np.abs(c) <= 1.0
    # The branch 0 < theta2 - theta3 < pi (the unfolded parallelogram): arccos gives [0, pi].
    delta = np.arccos(np.clip(c, -1.0, 1.0))
    best = np.full((P.shape[0], 3), np.nan)
    found = np.zeros(P.shape[0], dtype=bool)
    # r = +rho with theta1 = atan2(-x, y), or r = -rho with theta1 turned by pi (the arm reaching
    # backwards over the yaw axis): whichever lies inside the limits. On the yaw axis (rho = 0)
    # theta1 is arbitrary and the middle of its range is taken.
    for sign in (1.0, -1.0):
        r = sign * rho
        t1 = np.where(rho > 0, np.arctan2(-sign * x, sign * y), centre["theta1"])
        # (r, z) = R(theta3) (L1 + L3 cos(delta), L3 sin(delta)), so theta3 is the direction of (r, z)
        # less the angle of that vector in link C's frame.
        t3 = np.arctan2(z, r) - np.arctan2(L3 * np.sin(delta), L1 + L3 * np.cos(delta))
        t3 = _wrap_near(t3, centre["theta3"])
        t2 = _wrap_near(t3 + delta, centre["theta2"])
        theta = np.column_stack([_wrap_near(t1, centre["theta1"]), t2, t3])
        take = ~found & in_reach & within_limits(params, theta)
        best[take] = theta[take]
        found |= take
    return best, found


def five_link_inverse_kinematics(params: FiveLinkParameters, p) -> np.ndarray | None:
    """The joint angles (rad, (theta1, theta2, theta3)) that put the handle at p (m), or None.

    Analytic: theta1 from the horizontal direction of p (the arm's vertical plane contains p), then
    the two-link problem in that plane with link C of length L1 at absolute angle theta3 and link A of
    length L3 at absolute angle theta2, on the branch 0 < theta2 - theta3 < pi. None when p is out of
    reach (|L1 - L3| <= |(r, z)| <= L1 + L3 fails) or the solution breaks a joint limit.
    """
    P = _points(p)
    if P.shape[0] != 1:
        raise ValueError(f"p must be a single position (3,) in m, got shape {np.shape(p)}")
    theta, ok = five_link_inverse_kinematics_batch(params, P)
    return theta[0] if ok[0] else None


def inverse_condition_number(params: FiveLinkParameters, theta) -> np.ndarray:
    """sigma_min / sigma_max of J(theta) (dimensionless, 0 at a singularity, 1 isotropic).

    theta: (3,) or (N, 3) rad. Returns a float or an (N,) array.
    """
    T = np.asarray(theta, dtype=float)
    single = T.ndim == 1
    T = np.atleast_2d(T)
    J = np.moveaxis(analytic.jacobian(params, T.T), -1, 0)  # (N, 3, 3)
    s = np.linalg.svd(J, compute_uv=False)  # descending
    ratio = s[:, -1] / s[:, 0]
    return float(ratio[0]) if single else ratio
