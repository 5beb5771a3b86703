"""Gravity statics of the Delta-like device: potential energies (eqs. (6)-(9)), balancing force (eq. (10)),
minimum-norm motor torques (eq. (11)).

Sign conventions:

- F_e (N, global frame) is the force that must be applied ON the platform at P_e to hold the device
  still against gravity: F_e = grad_p E, with E the total potential energy (J). Without compensation
  the operator supplies it; its z component is positive (upwards) for a device that sags.
- M_c (N*m, eq. (10)) = dE/dq for the six joints (alpha1, beta1, gamma1, alpha2, beta2, gamma2), i.e. the
  torques eq. (9) gives (positive in the direction of increasing angle); eq. (10) is the chain rule
  F_e = J^T M_c + F_m, with J = dq/dp (kinematics.full_jacobian) and F_m = (0, 0, (m_e + m_aux) g).
- M_a (N*m) are torques applied BY the motors on the joints (alpha1, beta1, alpha2, beta2), positive
  in the direction of increasing angle. Torques M_a hold the device exactly when J_a^T M_a = F_e
  (virtual work: M_a . dq_a = F_e . dp); eq. (11) picks the minimum-norm solution
  M_a = (J_a^T)^+ F_e (J_a^T has full row rank 3 away from singularities, so it is exact).

Heights of the centres of mass (eq. (8), with the corrections documented in parameters.py), measured
from z = 0 (the chain mounting height z_i3 is added):

    z_i1 = z_i3 + C_i3P_i1 sin a
    z_i2 = z_i3 + C_i3P_i2 sin b
    z_i3c = z_i3 + C_i3C_i2 sin a - C_i2P_i3 cos g sin b
    z_i4 = z_i3 + C_i3C_i2 sin a - C_i2P_i4 sin b
    z_i5 = z_i3 + C_i4P_i5 sin a + C_i3C_i4 sin b

The platform and the auxiliary component have their centres of mass at P_e.
"""

from dataclasses import dataclass

import numpy as np

from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters


def component_heights(params: DeltaParameters, q) -> np.ndarray:
    """z_ij (..., 2, 5) m of the five components of both chains, from q (..., 2, 3) rad."""
    Q = np.asarray(q, dtype=float)
    a, b, g = Q[..., 0], Q[..., 1], Q[..., 2]
    z0 = np.asarray(params.z_i3, dtype=float)
    sa, sb = np.sin(a), np.sin(b)
    l1 = params.l_C2C3
    return np.stack(
        [
            z0 + params.l_C3P1 * sa,
            z0 + params.l_C3P2 * sb,
            z0 + l1 * sa - params.l_C2P3 * np.cos(g) * sb,
            z0 + l1 * sa - params.l_C2P4 * sb,
            z0 + params.l_C4P5 * sa + params.l_C3C4 * sb,
        ],
        axis=-1,
    )


@dataclass
class PotentialEnergies:
    """Potential energies (J) at one platform position, eqs. (6)-(7)."""

    chains: np.ndarray  # (2, 5) J: E_ij, row i - 1, column j - 1
    platform: float  # J: E_e of the moving platform, m_e g z_e
    auxiliary: float  # J: m_aux g z_e

    @property
    def total(self) -> float:
        """E of eq. (6), with the auxiliary component added."""
        return float(self.chains.sum() + self.platform + self.auxiliary)


def potential_energies(params: DeltaParameters, p) -> PotentialEnergies | None:
    """Every component's potential energy at platform position p (m), or None if p is not reachable."""
    q = kinematics.inverse_kinematics(params, p)
    if q is None:
        return None
    masses = np.asarray(params.chain_masses())
    z_e = float(np.asarray(p, dtype=float)[2])
    return PotentialEnergies(
        chains=masses * params.g * component_heights(params, q),
        platform=params.m_e * params.g * z_e,
        auxiliary=params.m_aux * params.g * z_e,
    )


def total_potential_energy(params: DeltaParameters, p) -> float | None:
    """E (J) at platform position p (m), or None if p is not reachable."""
    energies = potential_energies(params, p)
    return None if energies is None else energies.total


def joint_gravity_torques(params: DeltaParameters, q) -> np.ndarray:
    """M_c = dE/dq (..., 6) N*m, order (alpha1, beta1, gamma1, alpha2, beta2, gamma2) (eq. (9) as corrected)."""
    Q = np.asarray(q, dtype=float)
    a, b, g = Q[..., 0], Q[..., 1], Q[..., 2]
    m1, m2, m3, m4, m5 = params.chain_masses()
    l1 = params.l_C2C3
    t1 = (m1 * params.l_C3P1 + (m3 + m4) * l1 + m5 * params.l_C4P5) * params.g * np.cos(a)
    t2 = (m2 * params.l_C3P2 - m3 * params.l_C2P3 * np.cos(g) - m4 * params.l_C2P4 + m5 * params.l_C3C4) * params.g * np.cos(b)
    t3 = m3 * params.g * params.l_C2P3 * np.sin(g) * np.sin(b)
    t = np.stack([t1, t2, t3], axis=-1)  # (..., 2, 3)
    return t.reshape(t.shape[:-2] + (6,))


def chain_gravity_coefficients(params: DeltaParameters) -> tuple[float, ...]:
    """The constants of joint_gravity_torques, for chain_gravity_torques (one chain at a time, in floats)."""
    m1, m2, m3, m4, m5 = (float(m) for m in params.chain_masses())
    g, l1 = float(params.g), float(params.l_C2C3)
    return ((m1 * params.l_C3P1 + (m3 + m4) * l1 + m5 * params.l_C4P5) * g, m2 * params.l_C3P2, m3 * params.l_C2P3,
            m4 * params.l_C2P4, m5 * params.l_C3C4, g, m3 * g * params.l_C2P3)


def chain_gravity_torques(coefficients, cos_alpha: float, cos_beta: float, sin_beta: float, sin_gamma: float,
                          cos_gamma: float) -> tuple[float, float, float]:
    """(M_alpha, M_beta, M_gamma) N*m of one chain: joint_gravity_torques in scalar math, for the 1 kHz path;
    coefficients from chain_gravity_coefficients."""
    k_alpha, k2, k3, k4, k5, g, k_gamma = coefficients
    return (k_alpha * cos_alpha, (k2 - k3 * cos_gamma - k4 + k5) * g * cos_beta, k_gamma * sin_gamma * sin_beta)


def platform_weight(params: DeltaParameters) -> np.ndarray:
    """F_m = (0, 0, (m_e + m_aux) g), N: the balance force of the platform and the auxiliary component."""
    return np.array([0.0, 0.0, (params.m_e + params.m_aux) * params.g])


def balancing_force_from_q(params: DeltaParameters, q) -> np.ndarray:
    """F_e (..., 3) N = J^T M_c + F_m (eq. (10)) from the joint angles q (..., 2, 3) rad."""
    J = kinematics.full_jacobian(params, q)
    Mc = joint_gravity_torques(params, q)
    return np.einsum("...ji,...j->...i", J, Mc) + platform_weight(params)


def minimum_norm_motor_torques(J_a, F_e) -> np.ndarray:
    """M_a = (J_a^T)^+ F_e (..., 4) N*m (eq. (11)); J_a (..., 4, 3) rad/m, F_e (..., 3) N."""
    pinv = np.linalg.pinv(np.swapaxes(np.asarray(J_a, dtype=float), -1, -2))  # (..., 4, 3)
    return np.einsum("...ij,...j->...i", pinv, np.asarray(F_e, dtype=float))


@dataclass
class GravityBalance:
    """Gravity balance at one platform position (see the module docstring for the signs)."""

    p: np.ndarray  # (3,) m
    q: np.ndarray  # (2, 3) rad, rows (alpha_i, beta_i, gamma_i)
    F_e: np.ndarray  # (3,) N, force to apply on the platform, = grad_p E
    M_a: np.ndarray  # (4,) N*m, minimum-norm motor torques (alpha1, beta1, alpha2, beta2), J_a^T M_a = F_e
    J_a: np.ndarray  # (4, 3) rad/m


def gravity_balance(params: DeltaParameters, p) -> GravityBalance | None:
    """F_e and M_a at platform position p (m), or None if p is not reachable."""
    q = kinematics.inverse_kinematics(params, p)
    if q is None:
        return None
    J_a = kinematics.active_jacobian(params, q)
    F_e = balancing_force_from_q(params, q)
    return GravityBalance(
        p=np.asarray(p, dtype=float).copy(), q=q, F_e=F_e, M_a=minimum_norm_motor_torques(J_a, F_e), J_a=J_a
    )


def gravity_balance_batch(params: DeltaParameters, points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(F_e (N, 3) N, M_a (N, 4) N*m, ok (N,)) for many platform positions; rows not ok are NaN."""
    q, ok = kinematics.inverse_kinematics_batch(params, points)
    F_e = np.full((q.shape[0], 3), np.nan)
    M_a = np.full((q.shape[0], 4), np.nan)
    if np.any(ok):
        J_a = kinematics.active_jacobian(params, q[ok])
        F_e[ok] = balancing_force_from_q(params, q[ok])
        M_a[ok] = minimum_norm_motor_torques(J_a, F_e[ok])
    return F_e, M_a, ok

