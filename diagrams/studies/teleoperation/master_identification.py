"""The master's linear model along one axis, identified on the device itself, as the operator's hand holds it:
the hand's point held still, the handle is pushed with sinusoidal desired forces, and the balance of forces
on the handle, the push and the hand's measured force against the response of its true position, fits

    (F_d e^{-j omega tau} + F_h) / V = b + j omega m + k / (j omega) - (j omega m_c)^2 / (j omega m_l + c_l + k_l / (j omega))

m, b and k the handle's effective mass, damping and the stiffness of what the gravity compensation and the
mechanism's geometry leave (small, either sign), tau the latency from the desired force to the motion, and
the last term the hand's hold across the axis: the handle's Cartesian inertia couples a push along the axis
to a lateral motion (m_c, the coupling mass; m_l, the lateral mass), which the grasp's spring and damper
(k_l, c_l: the hand's own, known, not fitted) resist. Pushed in free space, without the hand, the five-link
handle shows a pure mass along z (0.29 kg, 90.0 degrees at 1.5 to 20 Hz); held, its impedance's phase falls
to about 82 degrees at 10 Hz, which the lateral term is.

This measures what the operator's hand and the teleoperation laws act on, whatever the device; the analysis
(two_port.py) takes it as the master's h-parameter part. Nothing of the teleoperation runs is used.
"""

import dataclasses
import math

import numpy as np
from scipy.optimize import least_squares

from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.studies.teleoperation.two_port import MasterModel
from hapticsim.diagrams.test_beds import OperatorHand

# the pushes: over the transparency band (0.5 to 10 Hz), about the hand's lateral hold's resonance (a few Hz)
# and up to the teleoperation loops' crossings
FREQUENCIES_HZ = (0.5, 1.5, 4.0, 7.0, 10.0, 20.0)
MOTION_AMPLITUDE_M = 0.002  # m, about: the push's amplitude is this times a nominal 0.3 kg times omega^2
FORCE_AMPLITUDE_MAX_N = 1.0  # N, at most
START_S = 0.3  # s: the force starts once the supervisor's ramp is over
CYCLES = 4  # whole cycles analysed, after one let pass
LOW_CYCLES = 2  # below 1 Hz (four would take 8 s and more)


def _phasor(time, signal, frequency_hz) -> complex:
    """The complex amplitude of signal's component at frequency_hz (a fit of offset, drift, cos and sin)."""
    w = 2 * math.pi * frequency_hz
    basis = np.column_stack([np.ones_like(time), time, np.cos(w * time), np.sin(w * time)])
    coefficients, *_ = np.linalg.lstsq(basis, signal, rcond=None)
    return complex(coefficients[2], -coefficients[3])  # a cos + b sin = Re((a - j b) e^{j w t})


def response_at(name: str, scenario: Scenario, axis: int, frequency_hz: float) -> tuple[complex, complex]:
    """(F_d / V, F_h / V) (N*s/m, complex) of the handle along axis (0, 1, 2) pushed at frequency_hz, held by
    the scenario's operator's hand (an OperatorHand) with its point still where the handle starts: the push
    and the hand's force on the handle over the handle's velocity."""
    if not isinstance(scenario.test_bed, OperatorHand):
        raise ValueError(f"the master is identified as an operator's hand holds it: {name} has a "
                         f"{type(scenario.test_bed).__name__} test bed, not an OperatorHand")
    force = [0.0, 0.0, 0.0]
    # small motions: the model is the device linearized about its start (its mass varies along its workspace);
    # the hand's grasp along the axis takes part of the push at low frequencies
    w = 2 * math.pi * frequency_hz
    force[axis] = min(FORCE_AMPLITUDE_MAX_N, (0.3 * w ** 2 + scenario.test_bed.stiffness) * MOTION_AMPLITUDE_M)
    start = START_S + 1.0 / frequency_hz
    duration = start + (CYCLES if frequency_hz >= 1.0 else LOW_CYCLES) / frequency_hz
    hand = dataclasses.replace(scenario.test_bed, amplitude_m=[0.0, 0.0, 0.0], press_offset_m=[0.0, 0.0, 0.0],
                               multisine=None)
    held = dataclasses.replace(scenario, environment=None, test_bed=hand, desired_force=force,
                               desired_force_start=START_S, desired_force_frequency_hz=frequency_hz,
                               duration=duration)
    log = simulate(name, held.validate(name))
    keep = log.time >= start
    t = log.time[keep]
    x = _phasor(t, log.signals["handle_position"][keep, axis], frequency_hz)
    push = _phasor(t, log.signals["desired_force"][keep, axis], frequency_hz)
    hand_force = _phasor(t, -log.signals["sensor_force"][keep, axis], frequency_hz)
    return push / (1j * w * x), hand_force / (1j * w * x)


def fit_master(frequencies_hz, responses, hold_stiffness: float, hold_damping: float) -> MasterModel:
    """m, b, k, tau, m_l, m_c of the module docstring's model, least squares over the measured responses
    (response_at's pairs; relative errors): Z(j omega) = (F_d e^{-j omega tau} + F_h) / V. hold_stiffness (N/m)
    and hold_damping (N*s/m): the hand's grasp, k_l and c_l."""
    w = 2 * math.pi * np.asarray(frequencies_hz, dtype=float)
    push = np.array([r[0] for r in responses], dtype=complex)
    hand = np.array([r[1] for r in responses], dtype=complex)
    z = push + hand

    def residual(p):
        model = MasterModel(mass=p[0], damping=p[1], latency=p[2], stiffness=p[3], lateral_mass=p[4],
                            coupling_mass=p[5], hold_stiffness=hold_stiffness, hold_damping=hold_damping)
        measured = push * np.exp(-1j * w * p[2]) + hand
        error = (np.array([model.impedance(1j * x) for x in w]) - measured) / np.abs(z)
        return np.concatenate([error.real, error.imag])

    mass = float(np.median(np.abs(z) / w))
    guess = [mass, 0.1, 1e-3, 0.0, mass, 0.3 * mass]
    fit = least_squares(residual, guess, bounds=([1e-4, 0.0, 0.0, -1e3, 1e-4, 0.0], [100.0, 100.0, 0.05, 1e3, 100.0, 100.0]))
    return MasterModel(mass=float(fit.x[0]), damping=float(fit.x[1]), latency=float(fit.x[2]),
                       stiffness=float(fit.x[3]), lateral_mass=float(fit.x[4]), coupling_mass=float(fit.x[5]),
                       hold_stiffness=float(hold_stiffness), hold_damping=float(hold_damping))


def identify_master(name: str, scenario: Scenario, axis: int = 2, frequencies_hz=FREQUENCIES_HZ) -> MasterModel:
    """The scenario's device's handle along axis, held by its operator's hand: its MasterModel, from pushes."""
    responses = [response_at(name, scenario, axis, f) for f in frequencies_hz]
    return fit_master(frequencies_hz, responses, scenario.test_bed.stiffness, scenario.test_bed.damping)
