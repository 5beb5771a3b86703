"""The impedance the operator feels, Z_t = F_h / V_h, measured from the hand's excitation at zero delay.

The operator's hand moves its point along a multisine (the OperatorHand's `multisine`: components every
1 / period from 0.5 to 10 Hz, each of the same velocity amplitude, Schroeder's phases) along the wall's
normal. Once the fade-in and a settling time are past, the run is periodic: over a record of whole
periods the discrete Fourier transform holds each component on one bin, and there Z_t is the hand's force
on the handle (as the plant applies it: applied_hand_force) over the handle's true velocity,
F(k) / (j omega_k X(k)) (the derivative of a periodic signal taken exactly). No window, no averaging over segments, no leakage. The bins between the excited ones
(with two periods or more) and those above the band hold only what is not the linear periodic response:
the encoder's quantization, what is left of the transient, and a nonlinearity's harmonics above the band.
Against the soft wall the hand presses the master down so that the tool stays in contact throughout.
"""

import dataclasses
import math

import numpy as np

from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.test_beds import HandMultisine
from hapticsim.systems.instruments.multisine_path import multisine_harmonics

EXCITATION_BAND_HZ = (0.5, 10.0)  # Hz, the multisine's components: the band Z_t is compared in
EXCITATION_PERIOD_S = 2.0  # s: components every 0.5 Hz, 20 of them
EXCITATION_AMPLITUDE_M = 0.002  # m along z, the hand's largest excursion
SOFT_PRESS_M = 0.008  # m: the hand's press against the soft wall (the tool stays in contact)
START_S = 0.2  # s, the hand holds still until then (the supervisor's ramp)
SETTLE_S = 0.5  # s after the fade-in (one period) before the record: the loop's transient decays
AXIS = 2  # z, the wall's normal


def transparency_duration(periods: int) -> float:
    """s: the hand's start, the fade-in period, the settling time and `periods` whole periods recorded."""
    return START_S + EXCITATION_PERIOD_S + SETTLE_S + periods * EXCITATION_PERIOD_S + 1e-3


def transparency_scenario(scenario: Scenario, *, architecture: str, passivity: bool, remote: str,
                          stiffness: float, periods: int) -> Scenario:
    """The scenario at zero delay, the hand's multisine along z, `periods` whole periods recorded; remote:
    free or wall."""
    env = scenario.environment
    site = dataclasses.replace(env.remote, environment=remote, stiffness=stiffness, gap_m=0.0)
    environment = dataclasses.replace(env, architecture=architecture, delay_s=0.0, jitter_s=0.0, loss=0.0,
                                      passivity_controller=passivity, remote=site)
    press = [0.0, 0.0, -SOFT_PRESS_M if remote == "wall" else 0.0]
    hand = dataclasses.replace(scenario.test_bed, amplitude_m=[0.0, 0.0, EXCITATION_AMPLITUDE_M],
                               start_time=START_S, press_offset_m=press,
                               multisine=HandMultisine(period_s=EXCITATION_PERIOD_S,
                                                       band_hz=list(EXCITATION_BAND_HZ)))
    return dataclasses.replace(scenario, environment=environment, test_bed=hand, duration=transparency_duration(periods))


def periodic_record(time, period_s: float, record_start_s: float) -> np.ndarray:
    """The sample indices of the whole periods from record_start_s to the end of a uniformly sampled run
    (as many as fit), so that a component on a multiple of 1 / period_s falls on one bin of their DFT."""
    h = float(time[1] - time[0])
    per_period = int(round(period_s / h))
    if abs(per_period * h - period_s) > 1e-6 * period_s:
        raise ValueError(f"the period ({period_s} s) must be a whole number of samples ({h} s)")
    first = int(np.searchsorted(time, record_start_s - 0.5 * h))
    periods = (len(time) - first) // per_period
    if periods < 1:
        raise ValueError(f"the run holds no whole period ({period_s} s) after {record_start_s} s")
    return np.arange(first, first + periods * per_period)


def multisine_impedance(time, hand_force, handle_position, *, period_s: float, harmonics, record_start_s: float,
                        band_hz=EXCITATION_BAND_HZ) -> dict:
    """Z_t at the multisine's components (the multiples `harmonics` of 1 / period_s) from a run's hand
    force (N, on the handle) and handle position (m), both (N,) along one axis, over the whole periods from
    record_start_s: {frequency_Hz, Zt (complex, N*s/m), periods, unexcited_force_dB (the force's rms over
    the bins of the band that are not excited, over its rms on the excited ones), above_band_force_dB (the
    same over the bins from the band's top to twice it)}. The unexcited levels are None where the record
    has no such bin."""
    index = periodic_record(time, period_s, record_start_s)
    n = len(index)
    periods = int(round(n * float(time[1] - time[0]) / period_s))
    force = np.fft.rfft(hand_force[index]) / n
    position = np.fft.rfft(handle_position[index]) / n
    frequency = np.fft.rfftfreq(n, float(time[1] - time[0]))
    excited = np.asarray(harmonics, dtype=int) * periods  # the bins of the components
    omega = 2 * math.pi * frequency[excited]
    z = force[excited] / (1j * omega * position[excited])
    mask = np.zeros(len(frequency), dtype=bool)
    mask[excited] = True
    signal = math.sqrt(float(np.mean(np.abs(force[excited]) ** 2)))

    def level(bins):
        bins = bins & ~mask
        return 20 * math.log10(math.sqrt(float(np.mean(np.abs(force[bins]) ** 2))) / signal) if bins.any() else None

    inside = (frequency >= band_hz[0]) & (frequency <= band_hz[1])
    above = (frequency > band_hz[1]) & (frequency <= 2 * band_hz[1])
    return {"frequency_Hz": frequency[excited], "Zt": z, "periods": periods,
            "unexcited_force_dB": level(inside), "above_band_force_dB": level(above)}


def applied_hand_force(time, sensor_force, hand) -> np.ndarray:
    """The hand's force on the handle (N, (N, 3)) as the plant applies it over each step, from the logged
    sensor force of an OperatorHand.

    A log row holds the plants' states after their step and the signals the other systems computed from
    them at the tick before (the plants step first in a tick: docs/teleoperation.md), so the logged sensor
    force pairs the handle's state with the hand's path one period earlier, while the plant's next step
    takes the grasp's force with the path at the row's own time. The two differ by the path's change over
    that period through the grasp, k dx_hand + c dv_hand (0.3 N*s/m of damping's worth at 300 N/m and 1 ms,
    enough to move position-force's notch against a soft wall by 5 dB); this adds it back."""
    h = float(time[1] - time[0])
    x_now, v_now = hand.path(time)
    x_before, v_before = hand.path(time - h)
    return -sensor_force + hand.stiffness * (x_now - x_before) + hand.damping * (v_now - v_before)


def transparency_run(name: str, scenario: Scenario) -> dict:
    """Runs a transparency scenario: {frequency_Hz, Zt (complex array), periods, unexcited_force_dB,
    above_band_force_dB (multisine_impedance), position_error_rms_mm (the master's displacement against the
    slave's), force_error_rms_N (the hand's force against the scaled tool force), channel_energy_min_J,
    observed_energy_min_J (None without the passivity controller)}."""
    log = simulate(name, scenario.validate(name))
    s = log.signals
    hand = scenario.test_bed
    hand_force = applied_hand_force(log.time, s["sensor_force"], hand)
    record_start = hand.start_time + hand.multisine.period_s + SETTLE_S
    measured = multisine_impedance(log.time, hand_force[:, AXIS], s["handle_position"][:, AXIS],
                                   period_s=hand.multisine.period_s, harmonics=multisine_harmonics(hand.multisine.period_s, hand.multisine.band_hz),
                                   record_start_s=record_start, band_hz=tuple(hand.multisine.band_hz))
    keep = log.time >= record_start
    master = s["handle_measured"] - s["handle_measured"][0]
    position_error = (master - s["slave_position"])[keep]
    force_error = (hand_force - scenario.environment.force_scale * s["tool_force"])[keep]
    return {**measured,
            "position_error_rms_mm": 1e3 * float(np.sqrt(np.mean(np.sum(position_error ** 2, axis=1)))),
            "force_error_rms_N": float(np.sqrt(np.mean(np.sum(force_error ** 2, axis=1)))),
            "channel_energy_min_J": float(s["channel_energy"].min()),
            "observed_energy_min_J": float(s["observed_energy"].min()) if "observed_energy" in s else None}
