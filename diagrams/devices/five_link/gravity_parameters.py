"""The five-link device's gravity parameters: the mass moments N(theta) (analytic.py) is linear in.

With u_X = M_X L_Xc the first mass moment of link X about its proximal joint (L_Xc signed, as in the
parameters), the holding torques are

    N_1 = 0
    N_2 = g cos(theta_2) (u_A + L2 M_B + u_D)
    N_3 = g cos(theta_3) (L1 M_A + u_B + u_C)

(the counterbalances M_BC, M_BD are in M_C, M_D and so in u_C, u_D). The motors drive the joints
directly (T = J^T), so these are the motor torques a calibration records.
"""

import dataclasses

import numpy as np

from hapticsim.diagrams.devices.five_link.kinematics import five_link_inverse_kinematics_batch
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.diagrams.devices.gravity_parameters import GravityParameters

# (name, centre-of-mass field it realizes, the combined mass that divides it)
_MOMENTS = (("M_A*L_ac", "L_ac", "M_A"), ("M_B*L_bc", "L_bc", "M_B"), ("M_C*L_cc", "L_cc", "M_C"),
            ("M_D*L_dc", "L_dc", "M_D"))
_MASSES = ("M_A", "M_B")  # they also set the links' inertia: kept


def five_link_gravity_parameters(params: FiveLinkParameters, *, passive: bool = False) -> GravityParameters:
    if passive:
        raise ValueError("the five-link device has no counterweight mechanism; its counterbalances are in "
                         "its parameters (M_BC, M_BD)")
    names = tuple(name for name, _, _ in _MOMENTS) + _MASSES
    values = [getattr(params, mass) * getattr(params, length) for _, length, mass in _MOMENTS]
    values += [getattr(params, name) for name in _MASSES]
    units = ("kg*m",) * len(_MOMENTS) + ("kg",) * len(_MASSES)
    free = np.array([True] * len(_MOMENTS) + [False] * len(_MASSES))
    return GravityParameters(names, units, np.array(values, dtype=float), free)


def five_link_gravity_torques(params: FiveLinkParameters, values, points, *,
                              passive: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """N (N, 3) N*m at handle positions points (N, 3) m with the gravity parameters values; and ok."""
    five_link_gravity_parameters(params, passive=passive)  # refuses passive
    v = np.asarray(values, dtype=float)
    if v.shape != (len(_MOMENTS) + len(_MASSES),):
        raise ValueError(f"the five-link device has {len(_MOMENTS) + len(_MASSES)} gravity parameters, got {v.shape}")
    u_A, u_B, u_C, u_D, M_A, M_B = v
    theta, ok = five_link_inverse_kinematics_batch(params, points)
    torques = np.full((len(ok), 3), np.nan)
    t2, t3 = theta[ok, 1], theta[ok, 2]
    torques[ok, 0] = 0.0
    torques[ok, 1] = params.g * np.cos(t2) * (u_A + params.L2 * M_B + u_D)
    torques[ok, 2] = params.g * np.cos(t3) * (params.L1 * M_A + u_B + u_C)
    return torques, ok


def five_link_with_gravity_parameters(params: FiveLinkParameters, values, *,
                                      passive: bool = False) -> FiveLinkParameters:
    """params with the centres of mass L_ac, L_bc, L_cc, L_dc that give values (the masses kept)."""
    nominal = five_link_gravity_parameters(params, passive=passive)
    v = nominal.checked(values, "five-link")
    changes = {length: float(value) / getattr(params, mass) for (_, length, mass), value in zip(_MOMENTS, v)}
    return dataclasses.replace(params, **changes).validate("identified five-link parameters")
