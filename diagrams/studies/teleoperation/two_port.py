"""The linearized teleoperation loop along one axis: the master's and the slave's dynamics, the
architecture's laws and the channel, as linear equations at each frequency.

From them: Lawrence's (1993) hybrid parameters of the two-port between the operator's hand (F_h, V_h)
and the environment (F_e, -V_e), [F_h, -V_e] = H [V_h, F_e], the impedance the operator feels,
Z_t = (h11 + (h11 h22 - h12 h21) Z_e) / (1 + h22 Z_e), and, for position-force, the delay at which the
loop with the hand's grasp and a wall K_e crosses into instability (the characteristic equation's root on
the imaginary axis).

The model, per axis (s = j omega, h the period):
- master: F_h + F_d e^{-s tau} = Z_m(s) V_m, Z_m = b_m + s m_m + k_m / s less the hand's lateral hold's term,
  with its parameters and tau (the latency from a desired force to the handle's motion) identified on the
  device held by the hand (master_identification.py); the velocity the laws
  read is the controller's filtered backward difference, H_v(s) V_m (HandleState's filter, exactly);
- slave: F_a e^{-s h} - F_e = s m_s V_s (the plant applies an actuation from its next step on); its PD
  F_a = (kp / s + kd H_v) V_md - (kp / s + kd) V_s on the master's delayed position and velocity;
- the tool's force is the plant's sampled output, one period old: e^{-s h} F_e;
- the channel: e^{-s T} each way;
- at zero delay the two ends meet directly (no channel system between them), and the order of a tick
  shows: the plants step first, reading the other systems as they stand before the tick's updates, and
  those systems' updates then read the plants after their step. So the slave's law reads the handle's
  velocity estimate as the filter holds it with no new displacement, a H_v V_m (a the filter's pole), and
  the master's law reads the slave's state or the tool's force of the step just taken, with no period's
  age. With a delay the channel's delay line samples like any other system and neither shows. Measured in
  the simulated loop: the slave's plant integrates exactly kp (x_m - x_s) + kd (a v_m - v_s) at zero delay
  (the logged PD force less the tool's inertial force is kd (1 - a) v_m to 1e-15 N); position-position in
  free space at zero delay then matches this model within 0.9 dB, and at one period's delay the plain one;
- the hand (stability): F_h = -(k_h + b_h s) X_m, its point held.
"""

import cmath
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

POSITION_POSITION, POSITION_FORCE, WAVE_VARIABLES = "position-position", "position-force", "wave-variables"


@dataclass(frozen=True)
class MasterModel:
    """The device's handle along one axis as the operator's hand holds it: mass (kg), damping (N*s/m),
    latency (s, desired force to motion), the stiffness (N/m) of what holds it in place (gravity
    compensation's residue), and the hand's hold across the axis: the handle's Cartesian inertia couples the
    axis (coupling_mass, kg) to a lateral motion (lateral_mass, kg) that the grasp resists (hold_stiffness,
    N/m, hold_damping, N*s/m; master_identification.py). A coupling_mass of 0: no lateral term."""

    mass: float
    damping: float
    latency: float
    stiffness: float = 0.0
    lateral_mass: float = 0.0
    coupling_mass: float = 0.0
    hold_stiffness: float = 0.0
    hold_damping: float = 0.0

    def impedance(self, s):
        """b + s m + k / s - (s m_c)^2 / (s m_l + c_l + k_l / s), N*s/m, at s (a scalar or an array)."""
        z = self.damping + s * self.mass + self.stiffness / s
        if self.coupling_mass == 0.0:
            return z
        lateral = s * self.lateral_mass + self.hold_damping + self.hold_stiffness / s
        return z - (s * self.coupling_mass) ** 2 / lateral


@dataclass(frozen=True)
class LoopModel:
    """Everything the linearized loop needs (units as in the Teleoperation environment's fields)."""

    master: MasterModel
    slave_mass: float  # kg, the remote robot's along the axis
    slave_kp: float  # N/m
    slave_kd: float  # N*s/m
    force_scale: float
    wave_impedance: float  # N*s/m
    period: float  # s, the control and communication period
    velocity_filter: float  # the filter's pole a = exp(-2 pi f_c h) (0: the raw backward difference)
    hand_stiffness: float = 0.0  # N/m
    hand_damping: float = 0.0  # N*s/m


def velocity_filter_response(model: LoopModel, s):
    """H_v(s): the filtered backward difference's velocity over the true velocity, at s (a scalar or an array)."""
    h, a = model.period, model.velocity_filter
    z1 = np.exp(-s * h)
    return (1.0 - a) * (1.0 - z1) / (h * s * (1.0 - a * z1))


def _solve(model: LoopModel, architecture: str, s: complex, delay: float, ports) -> np.ndarray:
    """The loop's signals at s for two port conditions: ports = ((row of coefficients on
    [V_m, F_h, V_s, F_e], right-hand side), (..., ...)). Unknowns: V_m, F_h, V_s, F_e, F_d, F_a, u, w, F_s."""
    m, h = model.master, model.period
    hv = complex(velocity_filter_response(model, s))
    channel = cmath.exp(-s * delay)
    hop = cmath.exp(-s * h)
    kp, kd, kf = model.slave_kp, model.slave_kd, model.force_scale
    A = np.zeros((9, 9), dtype=complex)
    rhs = np.zeros(9, dtype=complex)
    V_m, F_h, V_s, F_e, F_d, F_a, u, w, F_s = range(9)
    A[0, [F_h, F_d, V_m]] = [1.0, cmath.exp(-s * m.latency), -m.impedance(s)]
    A[1, [F_a, F_e, V_s]] = [hop, -1.0, -s * model.slave_mass]
    if architecture == WAVE_VARIABLES:
        b = model.wave_impedance
        root = math.sqrt(2.0 * b)
        integral = h * hop / (1.0 - hop)  # x_d, the slave's discrete integral of its commanded velocity
        A[2, [F_a, F_s]] = [1.0, -1.0]
        A[3, [F_d, w, V_m]] = [1.0, -root, b * hv]
        A[4, [u, V_m, w]] = [1.0, -root * hv, 1.0]
        # F_s = kp (x_d - x_s) + kd (xdot_d - v_s), xdot_d = (root u_s - F_s) / b, u_s = channel u
        A[5, [F_s, u, V_s]] = [1.0 + (kp * integral + kd) / b, -(kp * integral + kd) * root * channel / b,
                               kp / s + kd]
        A[6, [w, u, F_s]] = [1.0, -channel * channel, 2.0 * channel / root]
    else:
        direct = delay == 0.0  # the ends meet directly (the module docstring)
        slave_hv = model.velocity_filter * hv if direct else hv
        age = 1.0 if direct else hop
        A[2, [F_a, V_m, V_s]] = [1.0, -(kp / s + kd * slave_hv) * channel, kp / s + kd]
        if architecture == POSITION_FORCE:
            A[3, [F_d, F_e]] = [1.0, kf * channel * age]
        else:  # the master's PD on the slave's delayed position and velocity (its sampled state)
            A[3, [F_d, V_s, V_m]] = [1.0, -kf * (kp / s + kd) * channel * age, kf * (kp / s + kd * hv)]
        A[4, u], A[5, w], A[6, F_s] = 1.0, 1.0, 1.0
    for k, (coefficients, value) in enumerate(ports):
        A[7 + k, :4] = coefficients
        rhs[7 + k] = value
    return np.linalg.solve(A, rhs)


def hybrid_parameters(model: LoopModel, architecture: str, s: complex, delay: float = 0.0) -> np.ndarray:
    """Lawrence's H (2 x 2) at s: [F_h, -V_e] = H [V_h, F_e] (V_e = V_s, the slave's velocity into the
    environment; F_e the environment's force on the tool, opposing it)."""
    free = _solve(model, architecture, s, delay, (([1, 0, 0, 0], 1.0), ([0, 0, 0, 1], 0.0)))
    held = _solve(model, architecture, s, delay, (([1, 0, 0, 0], 0.0), ([0, 0, 0, 1], 1.0)))
    return np.array([[free[1], held[1]], [-free[2], -held[2]]])


def transmitted_impedance(H: np.ndarray, environment_impedance: complex) -> complex:
    """Lawrence's Z_t = (h11 + (h11 h22 - h12 h21) Z_e) / (1 + h22 Z_e), N*s/m."""
    (h11, h12), (h21, h22) = H
    z = environment_impedance
    return (h11 + (h11 * h22 - h12 * h21) * z) / (1.0 + h22 * z)


def wall_impedance(stiffness: float, damping: float, s: complex) -> complex:
    """Z_e of a wall K_e (N/m) with a damper (N*s/m): K_e / s + B_e."""
    return stiffness / s + damping


def predicted_transparency(model: LoopModel, architecture: str, frequencies_hz, environment_impedance) -> np.ndarray:
    """Z_t (complex, N*s/m) at each frequency; environment_impedance: s -> Z_e(s)."""
    out = []
    for f in frequencies_hz:
        s = 2j * math.pi * f
        out.append(transmitted_impedance(hybrid_parameters(model, architecture, s), environment_impedance(s)))
    return np.array(out)


def position_force_loop_gain(model: LoopModel, stiffness: float, s):
    """The position-force loop's gain at s (a scalar or an array), its channel delay left out: the hand's
    grasp holding the master, the slave's PD pressing a wall K_e, the tool's force shown at the master (every
    latency but the channel's in)."""
    m, h = model.master, model.period
    hv = velocity_filter_response(model, s)
    master = s * m.impedance(s) + model.hand_stiffness + model.hand_damping * s
    slave = model.slave_mass * s * s + (model.slave_kp + model.slave_kd * s) * np.exp(-s * h) + stiffness
    forward = (model.slave_kp + model.slave_kd * s * hv) * np.exp(-s * h)
    latency = np.exp(-s * (m.latency + h))
    return model.force_scale * stiffness * forward * latency / (master * slave)


def _frequency_grid(model: LoopModel) -> np.ndarray:
    return np.geomspace(0.05, math.pi / model.period * 0.999, 8000)  # rad/s, up to the Nyquist frequency


def position_force_stable(model: LoopModel, stiffness: float, delay: float) -> bool:
    """Whether the position-force loop against a wall K_e (N/m) with the channel's delay (s, each way) is
    stable: the Nyquist criterion, 1 + L(j omega) e^{-2 j omega T} winding around the origin no times (the
    open loop, the grasped master and the slave on the wall, is stable)."""
    omegas = _frequency_grid(model)
    values = 1.0 + position_force_loop_gain(model, stiffness, 1j * omegas) * np.exp(-2j * omegas * delay)
    turns = np.unwrap(np.angle(values))
    # a real system's curve for negative frequencies mirrors this one: twice the half's winding
    return abs(2.0 * (turns[-1] - turns[0]) / (2 * math.pi)) < 0.5


def position_force_boundary(model: LoopModel, stiffness: float, longest: float = 1.0) -> dict:
    """The position-force delay boundary against a wall K_e (N/m): {delay_s (each way; the smallest delay
    that makes the loop unstable, 0 if it is unstable without one, inf if none up to `longest` s does),
    crossing_frequency_Hz (the root's on the imaginary axis there)}.

    The loop 1 + L(s) e^{-2 s T} = 0 has a root j omega only where |L(j omega)| = 1 and
    2 omega T = arg L + pi (mod 2 pi): those delays are where stability can change, and the Nyquist
    criterion says on which side of each the loop is stable."""
    if not position_force_stable(model, stiffness, 0.0):
        return {"delay_s": 0.0, "crossing_frequency_Hz": None}
    omegas = _frequency_grid(model)
    excess = np.abs(position_force_loop_gain(model, stiffness, 1j * omegas)) - 1.0
    candidates = []
    for k in range(len(omegas) - 1):
        if excess[k] * excess[k + 1] < 0:
            w = brentq(lambda x: abs(position_force_loop_gain(model, stiffness, 1j * x)) - 1.0,
                       omegas[k], omegas[k + 1], xtol=1e-10)
            phase = (cmath.phase(complex(position_force_loop_gain(model, stiffness, 1j * w))) + math.pi) % (2 * math.pi)
            delay = phase / (2.0 * w)
            while delay <= longest:  # every branch: the round trip adds whole turns
                candidates.append((delay, w))
                delay += math.pi / w
    candidates.sort()
    for k, (delay, w) in enumerate(candidates):
        # stability is the same all the way to the next candidate: test half way there, where no root is
        # near the axis (just past this one, a root barely across would need a very fine grid to see)
        after = candidates[k + 1][0] if k + 1 < len(candidates) else delay * 1.2 + 1e-3
        if not position_force_stable(model, stiffness, 0.5 * (delay + after)):
            return {"delay_s": delay, "crossing_frequency_Hz": w / (2 * math.pi)}
    return {"delay_s": math.inf, "crossing_frequency_Hz": None}
