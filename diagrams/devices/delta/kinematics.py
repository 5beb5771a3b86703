"""Kinematics of the Delta-like device: forward and analytic inverse kinematics per chain, Jacobians.

Conventions (the geometry is read from the paper in parameters.py's docstring):

- Chain i in {1, 2}; joint angles q_i = (alpha_i, beta_i, gamma_i), rad. alpha_i and beta_i are the
  absolute elevations (about the chain's x axis) of the upper arm and of the crank, driven by the two
  motors; gamma_i is the passive lateral angle of the forearm.
- In the frame of chain i (origin C_i3, turned by theta_i about z) its end is

      v_i = l_C2C3 (0, cos a, sin a) - l_C1C2 (sin g, cos g cos b, cos g sin b),

  and C_i1 = C_i3 + R_z(theta_i) v_i, while the platform point is p = C_i1 - (0, (-1)^i l, 0).
- B_i = dC_i1/dq_i (3 x 3) is the paper's B^i_{3x3} of eq. (3) (its columns reproduce the printed
  entries), det B_i = l_C2C3 l_C1C2^2 cos^2(gamma_i) sin(beta_i - alpha_i).
- Full Jacobian (eq. (4)): q_dot = J p_dot with J = B_{6x6}^{-1} A_{6x3}, A = [I3; I3], rows
  (alpha_1, beta_1, gamma_1, alpha_2, beta_2, gamma_2), in rad/m. The active Jacobian J_a (eq. (5)) is
  its rows (alpha_1, beta_1, alpha_2, beta_2): motor angle rates from platform velocity, 4 x 3.
  By virtual work a force F (N) on the platform is balanced by joint torques M with J_a^T M = F.

Inverse kinematics per chain, closed form: gamma from the lateral component of v_i
(sin gamma = -v_x / l_C1C2, |gamma| < pi/2), then the planar two-link problem in the chain's y-z plane
with the upper arm l_C2C3 at elevation alpha and the projected forearm r = l_C1C2 cos gamma pointing
along -(cos beta, sin beta), on the branch 0 < beta - alpha < pi (the elbow above the line from C_i3 to
C_i1). Angles are wrapped into the 2 pi window centred on their limits' mid-range.
"""

import numpy as np

from hapticsim.diagrams.devices.delta.parameters import DeltaParameters

# rad: joint-limit tolerance, so that a configuration exactly on a limit (after rounding) still counts.
_LIMIT_TOLERANCE = 1e-9


def _chain_index(chain) -> int:
    if chain not in (1, 2) or isinstance(chain, bool):
        raise ValueError(f"chain must be 1 or 2, got {chain!r}")
    return int(chain) - 1


def _points(points, name="p") -> np.ndarray:
    array = np.asarray(points, dtype=float)
    if array.ndim == 1:
        array = array[np.newaxis, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must be a 3-vector or an (N, 3) array of positions in m, got shape {np.shape(points)}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (got {points})")
    return array


def _wrap_near(angle, centre):
    return centre + np.mod(angle - centre + np.pi, 2 * np.pi) - np.pi


def chain_offset(params: DeltaParameters, chain: int) -> np.ndarray:
    """C_i1 - p = (0, (-1)^i l, 0), m (eq. (2))."""
    i = _chain_index(chain) + 1
    return np.array([0.0, (-1.0) ** i * params.l, 0.0])


def chain_rotation(params: DeltaParameters, chain: int) -> np.ndarray:
    """R_z(theta_i): chain frame to global frame (3 x 3)."""
    t = params.theta_i[_chain_index(chain)]
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def chain_mount(params: DeltaParameters, chain: int) -> np.ndarray:
    """C_i3 = (x_i3, y_i3, z_i3), m."""
    k = _chain_index(chain)
    return np.array([params.x_i3[k], params.y_i3[k], params.z_i3[k]])


def chain_end(params: DeltaParameters, chain: int, q) -> np.ndarray:
    """Forward kinematics of one chain: C_i1 (m, (3,) or (N, 3)) from q_i = (alpha, beta, gamma) (rad)."""
    Q = np.asarray(q, dtype=float)
    a, b, g = Q[..., 0], Q[..., 1], Q[..., 2]
    l1, l2 = params.l_C2C3, params.l_C1C2
    v = np.stack(
        [-l2 * np.sin(g), l1 * np.cos(a) - l2 * np.cos(g) * np.cos(b), l1 * np.sin(a) - l2 * np.cos(g) * np.sin(b)],
        axis=-1,
    )
    return chain_mount(params, chain) + v @ chain_rotation(params, chain).T


def elbow(params: DeltaParameters, chain: int, q) -> np.ndarray:
    """C_i2, the end of the upper arm (m), from q_i (rad)."""
    a = np.asarray(q, dtype=float)[..., 0]
    v = params.l_C2C3 * np.stack([np.zeros_like(a), np.cos(a), np.sin(a)], axis=-1)
    return chain_mount(params, chain) + v @ chain_rotation(params, chain).T


def forward_kinematics(params: DeltaParameters, chain: int, q) -> tuple[np.ndarray, np.ndarray]:
    """(C_i1, p), m: the chain's end and the platform point it implies, from q_i = (alpha, beta, gamma) rad."""
    end = chain_end(params, chain, q)
    return end, end - chain_offset(params, chain)


def within_limits(params: DeltaParameters, q) -> np.ndarray:
    """bool (...,): q_i = (alpha, beta, gamma) (..., 3) inside every joint limit, beta - alpha included."""
    Q = np.asarray(q, dtype=float)
    tol = _LIMIT_TOLERANCE
    ok = np.ones(Q.shape[:-1], dtype=bool)
    for values, (lo, hi) in (
        (Q[..., 0], params.alpha_limits),
        (Q[..., 1], params.beta_limits),
        (Q[..., 2], params.gamma_limits),
        (Q[..., 1] - Q[..., 0], params.beta_minus_alpha_limits),
    ):
        ok &= (values >= lo - tol) & (values <= hi + tol)
    return ok


def chain_inverse_kinematics(params: DeltaParameters, chain: int, ends) -> tuple[np.ndarray, np.ndarray]:
    """q_i (N, 3) rad putting chain i's end C_i1 at `ends` (N, 3) m, and ok (N,) (reachable, in limits)."""
    E = _points(ends, "ends")
    v = (E - chain_mount(params, chain)) @ chain_rotation(params, chain)  # into the chain frame
    l1, l2 = params.l_C2C3, params.l_C1C2
    s = -v[:, 0] / l2
    ok = np.abs(s) < 1.0
    g = np.arcsin(np.clip(s, -1.0, 1.0))
    r = l2 * np.cos(g)
    wy, wz = v[:, 1], v[:, 2]
    # |w|^2 = l1^2 + r^2 - 2 l1 r cos(beta - alpha)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = (l1**2 + r**2 - wy**2 - wz**2) / (2 * l1 * r)
    ok &= np.abs(c) <= 1.0
    delta = np.arccos(np.clip(c, -1.0, 1.0))  # beta - alpha in [0, pi]
    # w = R(alpha) (l1 - r cos(delta), -r sin(delta))
    a = np.arctan2(wz, wy) - np.arctan2(-r * np.sin(delta), l1 - r * np.cos(delta))
    a = _wrap_near(a, 0.5 * sum(params.alpha_limits))
    b = _wrap_near(a + delta, 0.5 * sum(params.beta_limits))
    q = np.column_stack([a, b, g])
    ok &= within_limits(params, q)
    q[~ok] = np.nan
    return q, ok


def inverse_kinematics_batch(params: DeltaParameters, points) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles of both chains for many platform positions: (q (N, 2, 3) rad, ok (N,) bool).

    q[n, i - 1] = (alpha_i, beta_i, gamma_i). ok[n] is False (and q[n] NaN) when either chain cannot
    reach or breaks a limit.
    """
    P = _points(points, "points")
    q = np.empty((P.shape[0], 2, 3))
    ok = np.ones(P.shape[0], dtype=bool)
    for chain in (1, 2):
        qi, oki = chain_inverse_kinematics(params, chain, P + chain_offset(params, chain))
        q[:, chain - 1] = qi
        ok &= oki
    q[~ok] = np.nan
    return q, ok


def inverse_kinematics(params: DeltaParameters, p) -> np.ndarray | None:
    """(2, 3) rad, rows (alpha_i, beta_i, gamma_i) for i = 1, 2, that put the platform at p (m), or None."""
    P = _points(p)
    if P.shape[0] != 1:
        raise ValueError(f"p must be a single position (3,) in m, got shape {np.shape(p)}")
    q, ok = inverse_kinematics_batch(params, P)
    return q[0] if ok[0] else None


def chain_B(params: DeltaParameters, chain: int, q) -> np.ndarray:
    """B_i = dC_i1/dq_i, (..., 3, 3) m/rad (eq. (3)); columns d/dalpha, d/dbeta, d/dgamma."""
    Q = np.asarray(q, dtype=float)
    a, b, g = Q[..., 0], Q[..., 1], Q[..., 2]
    l1, l2 = params.l_C2C3, params.l_C1C2
    z = np.zeros_like(a)
    da = np.stack([z, -l1 * np.sin(a), l1 * np.cos(a)], axis=-1)
    db = np.stack([z, l2 * np.cos(g) * np.sin(b), -l2 * np.cos(g) * np.cos(b)], axis=-1)
    dg = np.stack([-l2 * np.cos(g), l2 * np.sin(g) * np.cos(b), l2 * np.sin(g) * np.sin(b)], axis=-1)
    local = np.stack([da, db, dg], axis=-1)  # (..., 3 components, 3 joints)
    return chain_rotation(params, chain) @ local


def full_jacobian(params: DeltaParameters, q) -> np.ndarray:
    """J = B^-1 A, (..., 6, 3) rad/m (eq. (4)): q_dot = J p_dot; q (..., 2, 3), rows alpha1 beta1 gamma1 alpha2 beta2 gamma2."""
    Q = np.asarray(q, dtype=float)
    eye = np.broadcast_to(np.eye(3), Q.shape[:-2] + (3, 3))
    return np.concatenate([np.linalg.solve(chain_B(params, c, Q[..., c - 1, :]), eye) for c in (1, 2)], axis=-2)


ACTIVE_ROWS = (0, 1, 3, 4)  # alpha_1, beta_1, alpha_2, beta_2 in the rows of the full Jacobian


def active_jacobian(params: DeltaParameters, q) -> np.ndarray:
    """J_a (..., 4, 3) rad/m (eq. (5)): (alpha1, beta1, alpha2, beta2)_dot = J_a p_dot; q (..., 2, 3)."""
    return full_jacobian(params, q)[..., ACTIVE_ROWS, :]


def inverse_condition_number(matrix) -> np.ndarray:
    """sigma_min / sigma_max of each (..., m, n) matrix (0 singular, 1 isotropic)."""
    s = np.linalg.svd(np.asarray(matrix, dtype=float), compute_uv=False)
    return s[..., -1] / s[..., 0]


def normalized_chain_determinant(params: DeltaParameters, q) -> np.ndarray:
    """det B_i / (l_C2C3 l_C1C2^2) = cos^2(gamma_i) sin(beta_i - alpha_i), (..., 2); 0 at a chain singularity."""
    Q = np.asarray(q, dtype=float)
    return np.cos(Q[..., 2]) ** 2 * np.sin(Q[..., 1] - Q[..., 0])
