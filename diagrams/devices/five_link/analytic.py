"""Closed-form kinematics and dynamics of the five-link device, derived by hand (Lagrange).

This is the independent check of the Drake model (model.py): nothing here touches a plant. The
derivation is in docs/five_link_dynamics.md; it differs from the paper's printed eq. (2) where that has
misprints (listed there).

Geometry used by the derivation. With f = (-S1, C1, 0) the arm's forward direction, l = (C1, S1, 0)
the pitch axis and k = (0, 0, 1), a point at radial distance r, lateral offset s and height z has
position r f + s l + z k. Links D and B sit at s = +d, link C at s = -d, link A at s = 0. Centres of
mass in (r, z):

    A: L1 e3 + L_ac e2     B: L2 e2 + L_bc e3     C: L_cc e3     D: L_dc e2

with e2 = (C2, S2), e3 = (C3, S3); E's centre of mass is at r = L_ec, s = 0. A link of absolute pitch
theta has angular velocity theta1_dot k + theta_dot l, and k in its frame is (0, sin theta, cos theta).

All functions accept complex theta, so that coriolis() can differentiate mass_matrix() by complex step
(exact to rounding, unlike finite differences).
"""

import numpy as np

from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters


def handle_position(p: FiveLinkParameters, theta) -> np.ndarray:
    """Handle point (tip of link A) in the base frame, m."""
    t1, t2, t3 = theta
    r = p.L1 * np.cos(t3) + p.L3 * np.cos(t2)
    return np.array([-r * np.sin(t1), r * np.cos(t1), p.L1 * np.sin(t3) + p.L3 * np.sin(t2)])


def jacobian(p: FiveLinkParameters, theta) -> np.ndarray:
    """dp/dtheta, the paper's eq. (4) (which is correct as printed)."""
    t1, t2, t3 = theta
    S1, S2, S3, C1, C2, C3 = np.sin(t1), np.sin(t2), np.sin(t3), np.cos(t1), np.cos(t2), np.cos(t3)
    L1, L3 = p.L1, p.L3
    return np.array(
        [
            [-L1 * C1 * C3 - L3 * C1 * C2, L3 * S1 * S2, L1 * S1 * S3],
            [-L1 * S1 * C3 - L3 * S1 * C2, -L3 * C1 * S2, -L1 * C1 * S3],
            [0.0 * t1, L3 * C2, L1 * C3],
        ]
    )


def gravity_torque(p: FiveLinkParameters, theta) -> np.ndarray:
    """N(theta) = dV/dtheta, the paper's N (correct as printed)."""
    _, t2, t3 = theta
    return np.array(
        [
            0.0 * t2,
            (p.M_A * p.L_ac + p.M_B * p.L2 + p.M_D * p.L_dc) * p.g * np.cos(t2),
            (p.M_A * p.L1 + p.M_B * p.L_bc + p.M_C * p.L_cc) * p.g * np.cos(t3),
        ]
    )


def mass_matrix(p: FiveLinkParameters, theta) -> np.ndarray:
    """M(theta) of the links (no rotor inertia), corrected eq. (2)."""
    _, t2, t3 = theta
    S2, S3, C2, C3 = np.sin(t2), np.sin(t3), np.cos(t2), np.cos(t3)
    C23 = np.cos(t2 - t3)
    M_A, M_B, M_C, M_D, M_E = p.M_A, p.M_B, p.M_C, p.M_D, p.M_E
    d = p.d
    M11 = (
        (p.L1 * C3 + p.L_ac * C2) ** 2 * M_A
        + (d**2 + (p.L2 * C2 + p.L_bc * C3) ** 2) * M_B
        + (d**2 + p.L_cc**2 * C3**2) * M_C
        + (d**2 + p.L_dc**2 * C2**2) * M_D
        + p.L_ec**2 * M_E
        + (p.I_yyA + p.I_yyD) * S2**2
        + (p.I_zzA + p.I_zzD) * C2**2
        + (p.I_yyB + p.I_yyC) * S3**2
        + (p.I_zzB + p.I_zzC) * C3**2
        + p.I_zzE
    )
    M12 = -d * (p.L2 * M_B + p.L_dc * M_D) * S2
    M13 = -d * (p.L_bc * M_B - p.L_cc * M_C) * S3
    M22 = M_A * p.L_ac**2 + M_B * p.L2**2 + M_D * p.L_dc**2 + p.I_xxA + p.I_xxD
    M23 = (p.L1 * p.L_ac * M_A + p.L2 * p.L_bc * M_B) * C23
    M33 = M_A * p.L1**2 + M_B * p.L_bc**2 + M_C * p.L_cc**2 + p.I_xxB + p.I_xxC
    return np.array([[M11, M12, M13], [M12, M22, M23], [M13, M23, M33]])


def mass_matrix_derivatives(p: FiveLinkParameters, theta) -> np.ndarray:
    """dM/dtheta_k for k = 1..3 (shape 3x3x3, first index k), by complex step."""
    step = 1e-30
    theta = np.asarray(theta, dtype=float)
    return np.array(
        [np.imag(mass_matrix(p, theta + 1j * step * np.eye(3)[k])) / step for k in range(3)]
    )


def coriolis(p: FiveLinkParameters, theta, theta_dot) -> np.ndarray:
    """C(theta, theta_dot) theta_dot = Mdot theta_dot - 1/2 d/dtheta (theta_dot^T M theta_dot)."""
    w = np.asarray(theta_dot, dtype=float)
    dM = mass_matrix_derivatives(p, theta)
    M_dot = np.tensordot(w, dM, axes=1)
    return M_dot @ w - 0.5 * np.array([w @ dM[k] @ w for k in range(3)])


def coriolis_matrix(p: FiveLinkParameters, theta, theta_dot) -> np.ndarray:
    """A factorization C with C theta_dot = coriolis(): the Christoffel one, for which Mdot - 2C is skew."""
    w = np.asarray(theta_dot, dtype=float)
    dM = mass_matrix_derivatives(p, theta)  # dM[k][i, j] = dM_ij / dtheta_k
    # c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i);  C_ij = sum_k c_ijk w_k
    C = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = sum(0.5 * (dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * w[k] for k in range(3))
    return C
