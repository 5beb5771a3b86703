"""Controller-side model of the delta device: from the four motor angles to the platform and its statics.

The controller measures alpha_1, beta_1, alpha_2, beta_2 only; the passive gamma_i follow from the
closure: both chains must put the platform at the same point. With the motor angles fixed, each
chain's end lies on a circle (gamma_i free), and the two circles, shifted by the platform's half-width,
meet at the platform: three equations in (gamma_1, gamma_2), solved by Gauss-Newton from the last
solution (two or three iterations at 1 kHz); with quantized, slightly inconsistent angles it returns
the least-squares estimate. Built from the parameters alone, like the five-link model.
"""

import math

import numpy as np

from hapticsim.diagrams.devices.delta import kinematics, statics
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters


class DeltaModel:
    """q, p, gravity torques M_a and the force-rendering map (J_a^T)^+ at the motor angles."""

    def __init__(self, params: DeltaParameters, *, passive_force_N: float = 0.0, max_gap_m: float = 1e-3,
                 max_iterations: int = 20):
        """passive_force_N: the counterweight mechanism's constant upward force on the platform, which the
        motors then need not supply (0: no mechanism)."""
        self.params = params
        self.passive_force_N = float(passive_force_N)
        self._R = [kinematics.chain_rotation(params, c) for c in (1, 2)]
        self._base = [kinematics.chain_mount(params, c) - kinematics.chain_offset(params, c) for c in (1, 2)]
        self.reset()  # the warm start
        self._max_gap, self._max_iterations = max_gap_m, max_iterations
        self._platform_weight = statics.platform_weight(params) - np.array([0.0, 0.0, passive_force_N])
        K, G = params.motor_constants()
        self.torque_constant, self.gear_ratio = K, G

    def reset(self) -> None:
        """Forgets the warm start, so that what follows does not depend on what came before."""
        self._gamma, self._key = np.zeros(2), None

    def _platform_from_chain(self, i, a, b, g):
        """The platform point chain i implies, and its derivative in gamma_i (both m, (3,))."""
        l1, l2 = self.params.l_C2C3, self.params.l_C1C2
        sa, ca, sb, cb, sg, cg = math.sin(a), math.cos(a), math.sin(b), math.cos(b), math.sin(g), math.cos(g)
        R = self._R[i]
        v = R @ np.array([-l2 * sg, l1 * ca - l2 * cg * cb, l1 * sa - l2 * cg * sb])
        dv = R @ np.array([-l2 * cg, l2 * sg * cb, l2 * sg * sb])
        return self._base[i] + v, dv

    def _chain_jacobian_inverse(self, i, a, b, g):
        """B_i^-1 (3 x 3, rad/m): the chain's joint rates from the velocity of its end (eqs. (3), (4))."""
        l1, l2 = self.params.l_C2C3, self.params.l_C1C2
        sa, ca, sb, cb, sg, cg = math.sin(a), math.cos(a), math.sin(b), math.cos(b), math.sin(g), math.cos(g)
        local = np.array([[0.0, 0.0, -l2 * cg],
                          [-l1 * sa, l2 * cg * sb, l2 * sg * cb],
                          [l1 * ca, -l2 * cg * cb, l2 * sg * sb]])
        return np.linalg.inv(self._R[i] @ local)

    def configuration(self, motors) -> np.ndarray:
        """(2, 3) rad, rows (alpha_i, beta_i, gamma_i), from motors = (alpha1, beta1, alpha2, beta2)."""
        motors = np.asarray(motors, dtype=float)
        key = motors.tobytes()
        if key == self._key:
            return self._q
        a1, b1, a2, b2 = motors
        gamma = self._gamma.copy()
        # Quantized encoders make the four angles slightly inconsistent: the least-squares gammas, with
        # the platform midway between the chains' two ends, are the estimate.
        for _ in range(self._max_iterations):
            p1, d1 = self._platform_from_chain(0, a1, b1, gamma[0])
            p2, d2 = self._platform_from_chain(1, a2, b2, gamma[1])
            r = p1 - p2
            # Normal equations of the 3 x 2 problem [d1, -d2] step = r, solved in closed form (2 x 2).
            a11, a12, a22 = d1 @ d1, -(d1 @ d2), d2 @ d2
            g1, g2 = d1 @ r, -(d2 @ r)
            det = a11 * a22 - a12 * a12
            step = np.array([(a22 * g1 - a12 * g2) / det, (a11 * g2 - a12 * g1) / det])
            gamma -= step
            if np.abs(step).max() < 1e-10:  # rad: well below an encoder count
                break
        if not np.sqrt(r @ r) < self._max_gap:
            raise ValueError(f"no platform position closes both chains at motor angles {motors.tolist()}")
        self._gamma, self._key = gamma, key
        self._q = np.array([[a1, b1, gamma[0]], [a2, b2, gamma[1]]])
        self._p = 0.5 * (p1 + p2)
        # One full Jacobian J = [B_1^-1; B_2^-1] serves both: F_e = J^T M_c + F_m (eq. (10)) and J_a = its
        # motor rows (the same as kinematics.full_jacobian, without its batching overhead at 1 kHz).
        J = np.vstack([self._chain_jacobian_inverse(0, a1, b1, gamma[0]),
                       self._chain_jacobian_inverse(1, a2, b2, gamma[1])])
        F_e = J.T @ statics.joint_gravity_torques(self.params, self._q) + self._platform_weight
        J_a = J[list(kinematics.ACTIVE_ROWS)]
        # (J_a^T)^+ = J_a (J_a^T J_a)^-1 for a J_a of full column rank (away from singularities).
        self._T = J_a @ np.linalg.inv(J_a.T @ J_a)
        self._M_a = self._T @ F_e
        return self._q

    def platform_position(self, motors) -> np.ndarray:
        """p (m) from the motor angles."""
        self.configuration(motors)
        return self._p.copy()

    def gravity_torque(self, motors) -> np.ndarray:
        """M_a (N*m, 4): the minimum-norm motor torques that hold the device still (eq. (11))."""
        self.configuration(motors)
        return self._M_a

    def force_to_torque(self, motors) -> np.ndarray:
        """(J_a^T)^+ (4 x 3): minimum-norm motor torques that make the platform push with F (N)."""
        self.configuration(motors)
        return self._T

    def rotor_inertia_reflected(self) -> np.ndarray:
        return self.gear_ratio**2 * self.params.rotor_inertia
