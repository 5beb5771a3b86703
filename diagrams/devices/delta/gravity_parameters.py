"""The delta device's gravity parameters: the mass moments eq. (9) is linear in, and the torques they give.

With u_j = m_j l_j the first mass moment of component j (l_j its centre-of-mass distance, eq. (8)), the
joint torques of eq. (9) (as corrected in parameters.py) are, per chain,

    t_alpha = g cos(alpha) (u_1 + l_C2C3 (m_3 + m_4) + u_5)
    t_beta  = g cos(beta)  (u_2 - u_3 cos(gamma) - u_4 + l_C3C4 m_5)
    t_gamma = g u_3 sin(gamma) sin(beta)

and the platform's balance force is F_m = (0, 0, g (m_e + m_aux - f)), f = counterweight_mass / leverage
with the counterweight mechanism fitted (Section 3), 0 without. Then F_e = J^T M_c + F_m (eq. (10)) and
M_a = (J_a^T)^+ F_e (eq. (11)), all linear in the vector of these parameters. The masses m_1, m_2 give
no torque (their components turn about C_i3 only through their moments) and are not listed.
"""

import dataclasses

import numpy as np

from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.statics import minimum_norm_motor_torques
from hapticsim.diagrams.devices.gravity_parameters import GravityParameters

# (name, the centre-of-mass field it realizes, the mass that divides it)
_MOMENTS = (("m_1*l_C3P1", "l_C3P1", "m_1"), ("m_2*l_C3P2", "l_C3P2", "m_2"), ("m_3*l_C2P3", "l_C2P3", "m_3"),
            ("m_4*l_C2P4", "l_C2P4", "m_4"), ("m_5*l_C4P5", "l_C4P5", "m_5"))
_MASSES = ("m_3", "m_4", "m_5")  # they also set the links' inertia: kept
_PLATFORM = ("m_e", "m_aux")
COUNTERWEIGHT = "counterweight_mass/leverage"


def delta_gravity_parameters(params: DeltaParameters, *, passive: bool = False) -> GravityParameters:
    names = [name for name, _, _ in _MOMENTS] + list(_MASSES) + list(_PLATFORM)
    values = [getattr(params, mass) * getattr(params, length) for _, length, mass in _MOMENTS]
    values += [getattr(params, name) for name in _MASSES + _PLATFORM]
    free = [True] * len(_MOMENTS) + [False] * len(_MASSES) + [True] * len(_PLATFORM)
    if passive:
        names.append(COUNTERWEIGHT)
        values.append(params.counterweight_mass / params.leverage)
        free.append(False)
    units = tuple("kg*m" if "*" in name else "kg" for name in names)
    return GravityParameters(tuple(names), units, np.array(values, dtype=float), np.array(free))


def delta_gravity_torques(params: DeltaParameters, values, points, *,
                          passive: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """M_a (N, 4) N*m at platform positions points (N, 3) m with the gravity parameters values; and ok."""
    v = np.asarray(values, dtype=float)
    expected = len(_MOMENTS) + len(_MASSES) + len(_PLATFORM) + bool(passive)
    if v.shape != (expected,):
        raise ValueError(f"the delta device has {expected} gravity parameters here, got {v.shape}")
    u1, u2, u3, u4, u5, m3, m4, m5, m_e, m_aux = v[:10]
    lifted = v[10] if passive else 0.0
    q, ok = kinematics.inverse_kinematics_batch(params, points)
    torques = np.full((len(ok), 4), np.nan)
    if np.any(ok):
        Q = q[ok]
        a, b, g = Q[..., 0], Q[..., 1], Q[..., 2]
        t_alpha = params.g * np.cos(a) * (u1 + params.l_C2C3 * (m3 + m4) + u5)
        t_beta = params.g * np.cos(b) * (u2 - u3 * np.cos(g) - u4 + params.l_C3C4 * m5)
        t_gamma = params.g * u3 * np.sin(g) * np.sin(b)
        M_c = np.stack([t_alpha, t_beta, t_gamma], axis=-1).reshape(-1, 6)
        J = kinematics.full_jacobian(params, Q)
        F_e = np.einsum("nji,nj->ni", J, M_c)
        F_e[:, 2] += params.g * (m_e + m_aux - lifted)
        torques[ok] = minimum_norm_motor_torques(kinematics.active_jacobian(params, Q), F_e)
    return torques, ok


def delta_with_gravity_parameters(params: DeltaParameters, values, *, passive: bool = False) -> DeltaParameters:
    """params with the centre-of-mass distances and platform masses that give values (the rest kept)."""
    nominal = delta_gravity_parameters(params, passive=passive)
    v = nominal.checked(values, "delta")
    changes = {length: float(value) / getattr(params, mass) for (_, length, mass), value in zip(_MOMENTS, v)}
    changes.update(m_e=float(v[8]), m_aux=float(v[9]))
    return dataclasses.replace(params, **changes).validate("identified delta parameters")
