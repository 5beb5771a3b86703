"""Passive gravity compensation of the Delta-like device by a constant vertical force (the paper's Section 3).

Source: seeds/delta_gravity_compensation.txt, Section 3.1 (pantographs and a 2R1T mechanism with
counterweights at P_m push the platform up at P_n), eq. (12), Section 3.2 (f_n the only design
parameter), Section 5 (prototype counterweights 0.32 kg in total).

Model. The compensation mechanism applies a constant force (0, 0, f_n) (N, upwards) on the platform at
P_e, whatever the configuration ("the motion along the Z-axis is decoupled", Section 3.1). The force
the motors must then supply is the uncompensated balancing force less that one,

    F_e' = F_e - (0, 0, f_n),    M_a = (J_a^T)^+ F_e'    (eqs. (10), (11); statics.py's sign conventions),

so M_a is affine in f_n: M_a(f_n) = M_a(0) - f_n (J_a^T)^+ e_z.

Counterweight mass. Eq. (12): f_m / f_n = P_nP_0 / P_mP_0 = leverage (the 2R1T lever pivots at P_0, the
counterweight sits at P_m, the platform is attached at P_n, P_nP_0 = leverage * P_mP_0). The counterweight's
weight is the force at P_m, f_m = m_cw g, hence

    m_cw = f_m / g = leverage * f_n / g.

With the paper's leverage 2 its optimum f_n = 3.20 N needs m_cw = 0.65 kg; the prototype's 0.32 kg "in total"
(chosen "in view of the dynamic performance", Section 5) gives f_n = 1.57 N under this reading.

Not modelled: the mass and inertia of the compensation mechanism itself. This is statics with a constant
force; the pantographs are "approximatively balanced by their own weights" thanks to the leverage property
(Section 3.1), so their weight is taken as already balanced, and the counterweight's inertia (reflected to
the platform as m_cw / leverage^2 along z) matters only for dynamics, which is not computed here.
"""

from dataclasses import dataclass

import numpy as np

from hapticsim.diagrams.devices.delta import kinematics, statics
from hapticsim.diagrams.devices.delta.grid import WorkspaceGrid
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters

PAPER_LEVERAGE = 2.0  # P_nP_0 / P_mP_0 of the paper's prototype (Section 3.1)


@dataclass
class PassiveDesign:
    """A constant upward force f_n (N) on the platform, made by counterweights through a lever."""

    f_n: float  # N, upward force on the platform at P_n (= P_e)
    leverage: float = PAPER_LEVERAGE  # P_nP_0 / P_mP_0, eq. (12)
    g: float = 9.81  # m/s^2, to convert the force at P_m into a mass

    @property
    def f_m(self) -> float:
        """N, the vertical force at P_m (the counterweight's weight): f_m = leverage * f_n, eq. (12)."""
        return self.leverage * self.f_n

    @property
    def counterweight_kg(self) -> float:
        """m_cw = f_m / g = leverage * f_n / g, kg (all the counterweights together)."""
        return self.f_m / self.g

    @property
    def reflected_mass_kg(self) -> float:
        """m_cw / leverage^2, kg: the counterweight's mass as felt at the platform along z (P_m moves 1/leverage as far)."""
        return self.counterweight_kg / self.leverage**2

    @classmethod
    def from_counterweight(cls, counterweight_kg: float, leverage: float = PAPER_LEVERAGE, g: float = 9.81):
        """The design whose counterweight is counterweight_kg: f_n = m_cw g / leverage."""
        return cls(f_n=counterweight_kg * g / leverage, leverage=leverage, g=g)


def _joint_angles(q_or_grid) -> np.ndarray:
    q = q_or_grid.q if isinstance(q_or_grid, WorkspaceGrid) else np.asarray(q_or_grid, dtype=float)
    if q.shape[-2:] != (2, 3):
        raise ValueError(f"joint angles must have shape (..., 2, 3), got {q.shape}")
    return q


def _f_n(design) -> float:
    return float(design.f_n if isinstance(design, PassiveDesign) else design)


def torque_response(params: DeltaParameters, q_or_grid) -> tuple[np.ndarray, np.ndarray]:
    """(M_a(0) (..., 4), dM_a/df_n (..., 4)) N*m and N*m/N: M_a(f_n) = M_a(0) + f_n dM_a/df_n (eqs. (10)-(12))."""
    q = _joint_angles(q_or_grid)
    pinv = np.linalg.pinv(np.swapaxes(kinematics.active_jacobian(params, q), -1, -2))  # (..., 4, 3)
    F_e = statics.balancing_force_from_q(params, q)
    return np.einsum("...ij,...j->...i", pinv, F_e), -pinv[..., 2]


def compensated_motor_torques(params: DeltaParameters, q_or_grid, design) -> np.ndarray:
    """Minimum-norm motor torques M_a (..., 4) N*m holding the device against gravity with the passive force.

    q_or_grid: joint angles (..., 2, 3) rad or a WorkspaceGrid (its vertices' q); design: a PassiveDesign
    or f_n itself (N). M_a = (J_a^T)^+ (F_e - (0, 0, f_n)), vectorized over the configurations.
    """
    q = _joint_angles(q_or_grid)
    F_e = statics.balancing_force_from_q(params, q) - np.array([0.0, 0.0, _f_n(design)])
    return statics.minimum_norm_motor_torques(kinematics.active_jacobian(params, q), F_e)


def global_max_torque(params: DeltaParameters, grid, f_n) -> float:
    """max over the grid's configurations and the four motors of |M_a| (N*m), with the force f_n (N) (0: none)."""
    M_a = compensated_motor_torques(params, grid, f_n)
    if M_a.size == 0:
        raise ValueError("the workspace grid has no reachable vertex")
    return float(np.max(np.abs(M_a)))
