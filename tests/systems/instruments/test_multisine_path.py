"""The multisine hand path: its spectrum over whole periods (flat in velocity on its bins, nothing between),
its largest excursion, its fade-in from rest, and its scenario entry on the OperatorHand."""

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

from hapticsim.diagrams.scenarios.scenario import Scenario, load_scenario
from hapticsim.diagrams.test_beds import HandMultisine, OperatorHand
from hapticsim.systems.instruments.multisine_path import MultisinePath, multisine_harmonics, schroeder_phases

H = 1e-3  # s, the control period the path is sampled at


def test_the_velocity_spectrum_is_flat_on_the_excited_bins_and_zero_elsewhere():
    path = MultisinePath((0.0, 0.0, 0.003), 2.0, (0.5, 10.0), 0.2)
    assert path.harmonics == list(range(1, 21))  # every 0.5 Hz from 0.5 to 10 Hz
    periods = 3
    start = 0.2 + 2.0  # the fade-in is over
    t = start + H * np.arange(int(round(periods * 2.0 / H)))
    x, v = path(t)
    spectrum = np.abs(np.fft.rfft(v[:, 2])) / len(t)
    excited = np.asarray(path.harmonics) * periods
    np.testing.assert_allclose(spectrum[excited], 0.5 * path.velocity_amplitude[2], rtol=1e-9)
    others = np.ones(len(spectrum), dtype=bool)
    others[excited] = False
    assert spectrum[others].max() < 1e-12 * spectrum[excited].min()
    # the displacement's components fall as 1 / omega: the velocity is its exact derivative
    position = np.fft.rfft(x[:, 2]) / len(t)
    omega = 2 * np.pi * np.fft.rfftfreq(len(t), H)[excited]
    np.testing.assert_allclose(np.abs(position[excited]) * omega, spectrum[excited], rtol=1e-9)
    assert np.abs(x[:, :2]).max() == 0.0  # no amplitude asked along x and y


def test_the_largest_excursion_is_the_amplitude_and_the_path_fades_in_from_rest():
    path = MultisinePath((0.001, 0.0, 0.002), 2.0, (0.5, 10.0), 0.2)
    t = np.arange(0.0, 6.2, 1e-4)
    x, v = path(t)
    periodic = t >= 2.2
    np.testing.assert_allclose(np.abs(x[periodic]).max(axis=0), [0.001, 0.0, 0.002], rtol=2e-3)
    assert np.abs(x[t <= 0.2]).max() == 0.0 and np.abs(v[t <= 0.2]).max() == 0.0
    # continuous from rest through the fade: no step in position or velocity anywhere
    assert np.abs(np.diff(x[:, 2])).max() < 1e-4 * 0.2 + 1e-9  # |v| stays below 0.2 m/s
    assert np.abs(np.diff(v[:, 2])).max() < 0.01
    # the velocity is the position's derivative, fade included
    np.testing.assert_allclose(np.gradient(x[:, 2], t)[10:-10], v[10:-10, 2], atol=2e-4 * np.abs(v[:, 2]).max())
    # one instant at a time (the grasp's scalar call) gives the array's numbers
    for time in (0.1, 1.0, 2.2, 5.4321):
        xi, vi = path.at(time)
        i = int(round(time / 1e-4))
        np.testing.assert_allclose(xi, x[i], atol=1e-15)
        np.testing.assert_allclose(vi, v[i], atol=1e-15)


def test_schroeder_phases_keep_the_peak_low():
    # against all components in phase (a peak of the sum of the amplitudes), Schroeder's spread them
    count = 20
    tau = np.linspace(0.0, 1.0, 20001)
    k = np.arange(1, count + 1)[:, None]
    aligned = np.abs(np.cos(2 * np.pi * k * tau).sum(axis=0)).max()
    spread = np.abs(np.cos(2 * np.pi * k * tau + np.asarray(schroeder_phases(count))[:, None]).sum(axis=0)).max()
    rms = np.sqrt(count / 2)
    assert aligned / rms > 6.0 and spread / rms < 2.0


def test_the_band_picks_the_multiples_of_the_resolution():
    assert multisine_harmonics(2.0, (0.5, 10.0)) == list(range(1, 21))
    assert multisine_harmonics(4.0, (0.6, 1.0)) == [3, 4]
    assert multisine_harmonics(2.0, (0.6, 0.9)) == []
    with pytest.raises(ValueError, match="no multiple"):
        MultisinePath((0.0, 0.0, 0.001), 2.0, (0.6, 0.9), 0.0)
    with pytest.raises(ValueError, match="band"):
        MultisinePath((0.0, 0.0, 0.001), 2.0, (10.0, 0.5), 0.0)


def test_the_operator_hand_takes_the_multisine_from_its_scenario():
    _, scenario = load_scenario("five-link-teleop-wall")
    text = "test_bed: !OperatorHand {amplitude_m: [0, 0, 0.002], multisine: {period_s: 4.0, band_hz: [1.0, 5.0]}}"
    loaded = yaml_load_typed(schema=Scenario, data=text, defaults=scenario)
    hand = loaded.validate().test_bed
    assert hand.multisine == HandMultisine(period_s=4.0, band_hz=[1.0, 5.0])
    expected = MultisinePath((0.0, 0.0, 0.002), 4.0, (1.0, 5.0), hand.start_time)
    t = np.linspace(0.0, 9.0, 901)
    np.testing.assert_allclose(hand.path(t)[0], expected(t)[0], atol=1e-15)
    # without it the hand keeps its random waypoints
    assert OperatorHand().multisine is None
    for bad, message in (({"period_s": -1.0}, "period_s"), ({"band_hz": [3.0]}, "band_hz"),
                         ({"band_hz": [0.6, 0.9]}, "no multiple")):
        with pytest.raises(ValueError, match=message):
            OperatorHand(multisine=HandMultisine(**bad)).validate()
