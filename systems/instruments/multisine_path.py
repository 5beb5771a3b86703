"""An operator's hand's path for measuring an impedance: a periodic multisine, its components on whole
multiples of 1 / period within a band, each of the same velocity amplitude, with Schroeder's phases.

A record of whole periods of its steady state holds each component on one bin of the record's discrete
Fourier transform and nothing between them, so a response is read at the excited bins without leakage
and without averaging over segments (Pintelon and Schoukens, System Identification: A Frequency Domain
Approach, ch. 2). Schroeder's (1970) phases, phi_k = -pi k (k - 1) / K for the k-th of K components, keep
the sum's peak low next to its rms, so the largest excursion asked buys as much signal as it can.
"""

import math
from dataclasses import dataclass

import numpy as np

PEAK_GRID_PER_CYCLE = 200  # samples per cycle of the highest component where the largest excursion is sought


def multisine_harmonics(period_s: float, band_hz) -> list[int]:
    """The whole multiples k of 1 / period_s (Hz) with k / period_s in [band_hz[0], band_hz[1]]."""
    low, high = band_hz
    first = max(1, math.ceil(low * period_s - 1e-9))
    last = math.floor(high * period_s + 1e-9)
    return list(range(first, last + 1))


def schroeder_phases(count: int) -> list[float]:
    """Schroeder's phases (rad) of count components of equal amplitude: -pi k (k - 1) / count, k = 1..count."""
    return [-math.pi * k * (k - 1) / count for k in range(1, count + 1)]


@dataclass(frozen=True)
class MultisinePath:
    """The hand's offset from its start point over time: zero until start_time (s); from then on
    w(tau) m(tau), tau = t - start_time, with the periodic multisine

        m(tau) = s_i * sum_k sin(omega_k tau + phi_k) / omega_k     (per axis i, m)

    over the components omega_k = 2 pi k / period_s in band_hz (multisine_harmonics), so that every
    component of the velocity has the same amplitude s_i (m/s); s_i makes the largest excursion of m over
    a period amplitude_m[i]. w fades it in over the first period, (1 - cos(pi tau / period_s)) / 2, so the
    hand starts from rest at its start point; from start_time + period_s on the path is periodic.

    Args:
        amplitude_m (3, m, >= 0): the largest excursion of the periodic part per axis.
        period_s (s, > 0): the period; the components lie on its whole multiples of 1 / period_s.
        band_hz ((low, high), Hz, 0 < low <= high): the band the components fill.
        start_time (s, >= 0): the hand holds still until then.
    """

    amplitude_m: tuple[float, float, float]
    period_s: float
    band_hz: tuple[float, float]
    start_time: float

    def __post_init__(self):
        if len(self.amplitude_m) != 3 or not all(math.isfinite(a) and a >= 0 for a in self.amplitude_m):
            raise ValueError(f"MultisinePath needs 3 amplitudes >= 0 in m (got {self.amplitude_m})")
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ValueError(f"MultisinePath needs period_s > 0 (got {self.period_s} s)")
        if len(self.band_hz) != 2 or not (math.isfinite(self.band_hz[1]) and 0 < self.band_hz[0] <= self.band_hz[1]):
            raise ValueError(f"MultisinePath needs a band 0 < low <= high in Hz (got {self.band_hz})")
        if not (math.isfinite(self.start_time) and self.start_time >= 0):
            raise ValueError(f"MultisinePath needs start_time >= 0 (got {self.start_time} s)")
        if not multisine_harmonics(self.period_s, self.band_hz):
            raise ValueError(f"MultisinePath: no multiple of 1 / period_s = {1 / self.period_s:g} Hz lies in the "
                             f"band {list(self.band_hz)} Hz")
        harmonics = multisine_harmonics(self.period_s, self.band_hz)
        omegas = [2 * math.pi * k / self.period_s for k in harmonics]
        phases = schroeder_phases(len(harmonics))
        # The unit multisine's largest excursion over a period, on a fine grid (to well under 0.1 %).
        tau = np.linspace(0.0, self.period_s, int(PEAK_GRID_PER_CYCLE * harmonics[-1]) + 1)
        unit = sum(np.sin(w * tau + p) / w for w, p in zip(omegas, phases))
        peak = float(np.abs(unit).max())
        object.__setattr__(self, "_omegas", omegas)
        object.__setattr__(self, "_phases", phases)
        object.__setattr__(self, "_scales", [float(a) / peak for a in self.amplitude_m])

    @property
    def harmonics(self) -> list[int]:
        """The components' multiples of 1 / period_s."""
        return multisine_harmonics(self.period_s, self.band_hz)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """The components' frequencies (Hz)."""
        return np.asarray(self.harmonics, dtype=float) / self.period_s

    @property
    def velocity_amplitude(self) -> list[float]:
        """s_i (m/s per axis): the amplitude of each of the velocity's components."""
        return list(self._scales)

    def _unit(self, tau: float) -> tuple[float, float]:
        """(m, dm/dtau) of the unit multisine (velocity components of amplitude 1) at tau (s)."""
        x = v = 0.0
        for w, p in zip(self._omegas, self._phases):
            angle = w * tau + p
            x += math.sin(angle) / w
            v += math.cos(angle)
        return x, v

    def at(self, t: float) -> tuple[list[float], list[float]]:
        """([x, y, z] m, [vx, vy, vz] m/s) of the hand at time t (s), in scalar math (a 1 kHz system calls it)."""
        tau = t - self.start_time
        if tau <= 0.0:
            return [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        x, v = self._unit(tau)
        if tau < self.period_s:  # the fade-in
            c = math.pi / self.period_s
            w, dw = 0.5 * (1.0 - math.cos(c * tau)), 0.5 * c * math.sin(c * tau)
            x, v = w * x, dw * x + w * v
        return [s * x for s in self._scales], [s * v for s in self._scales]

    def __call__(self, t):
        """(position (..., 3) m relative to the start, velocity (..., 3) m/s) at time(s) t (s)."""
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        points = [self.at(float(x)) for x in flat]
        position = np.array([p for p, _ in points], dtype=float).reshape(t.shape + (3,))
        velocity = np.array([v for _, v in points], dtype=float).reshape(t.shape + (3,))
        return position, velocity
