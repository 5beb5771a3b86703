"""Z_t read from whole periods of the hand's multisine: the estimator against a known linear system."""

import numpy as np
import pytest
from scipy.signal import dlsim

from hapticsim.diagrams.studies.teleoperation.transparency import multisine_impedance, periodic_record
from hapticsim.systems.instruments.multisine_path import MultisinePath

H = 1e-3  # s


def _known_system_run(periods: int, noise_n: float = 0.0):
    """A handle moved along the multisine (its true position), and the force of a known discrete impedance
    on its velocity samples: a mass of 0.3 kg through a backward difference, a damper of 4 N*s/m and a
    spring of 200 N/m through the sampled integral, F(z) = Z(z) V(z)."""
    path = MultisinePath((0.0, 0.0, 0.002), 2.0, (0.5, 10.0), 0.2)
    t = H * np.arange(int(round((0.2 + 2.0 + 0.5 + 2.0 * periods) / H)) + 1)
    x, v = path(t)
    m, b, k = 0.3, 4.0, 200.0
    # Z(z) = m (1 - z^-1) / h + b + k h / (1 - z^-1), times z^2 / z^2: powers of z, as dlsim takes them
    numerator = m / H * np.array([1.0, -2.0, 1.0]) + b * np.array([1.0, -1.0, 0.0]) + k * H * np.array([1.0, 0.0, 0.0])
    _, force = dlsim((numerator, [1.0, -1.0, 0.0], H), v[:, 2])
    force = force[:, 0] + noise_n * np.random.default_rng(1).standard_normal(len(t))

    def truth(f):
        z1 = np.exp(-2j * np.pi * f * H)
        return m * (1 - z1) / H + b + k * H / (1 - z1)
    return t, force, x[:, 2], path, truth


def test_the_estimator_reads_a_known_impedance_at_every_component():
    t, force, position, path, truth = _known_system_run(periods=2)
    # Z_t is F over the velocity, here the velocity's own samples: the spectral derivative of the position
    # is their DFT exactly (the path is band-limited), so the estimate is the system's response
    measured = multisine_impedance(t, force, position, period_s=2.0, harmonics=path.harmonics, record_start_s=2.7)
    np.testing.assert_allclose(measured["frequency_Hz"], path.frequencies_hz)
    assert measured["periods"] == 2
    # the response's phase runs from -86 (the spring) to +73 degrees (mass and spring): not a trivial ratio
    expected = truth(path.frequencies_hz)
    assert np.angle(expected[0], deg=True) < -80 and np.angle(expected[-1], deg=True) > 70
    np.testing.assert_allclose(measured["Zt"], expected, rtol=1e-6)
    # a linear system's periodic response leaves the bins between the components empty
    assert measured["unexcited_force_dB"] < -100 and measured["above_band_force_dB"] < -100


def test_noise_shows_at_the_unexcited_bins_and_spares_the_estimate():
    t, force, position, path, truth = _known_system_run(periods=2, noise_n=0.01)
    measured = multisine_impedance(t, force, position, period_s=2.0, harmonics=path.harmonics, record_start_s=2.7)
    expected = truth(path.frequencies_hz)
    assert np.abs(20 * np.log10(np.abs(measured["Zt"] / expected))).max() < 0.5  # dB
    # white noise of 0.01 N rms over 4000 samples: about 1.6e-4 N a bin, against components of about 0.1 N
    assert -70 < measured["unexcited_force_dB"] < -40
    assert -70 < measured["above_band_force_dB"] < -40


def test_the_record_is_whole_periods():
    t = H * np.arange(6001)
    index = periodic_record(t, 2.0, 1.5)
    assert index[0] == 1500 and len(index) == 2000 * 2  # 1.5 s to 5.5 s: two whole periods
    with pytest.raises(ValueError, match="no whole period"):
        periodic_record(t, 2.0, 4.5)
    with pytest.raises(ValueError, match="whole number of samples"):
        periodic_record(t, 2.0005, 0.0)
