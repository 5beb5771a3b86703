"""An operator's hand's path: a C2 cubic spline through random waypoints, the same for a seed whatever
the duration asked."""

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

PATH_BASE_SEGMENTS = 64  # the hand's path is built over 64 * 2^k segments, as many as the time asked needs
# Segments built beyond the last one asked for: a waypoint's influence on the spline decays by a factor
# 2 - sqrt(3) = 0.27 per segment, so after 40 the far end's clamp moves the path by less than 1e-22 of
# its amplitude, and every build agrees with every longer one to rounding.
PATH_MARGIN_SEGMENTS = 40
# Largest excursion of the path over the largest waypoint, per axis: the max-norm of clamped cubic
# spline interpolation at equally spaced knots (1.549, its Lebesgue constant) bounds it.
PATH_OVERSHOOT_BOUND = 1.55


@dataclass(frozen=True)
class HandPath:
    """The hand's offset from its start point over time.

    It holds still at the start until start_time (s); from then on it passes through waypoints one
    every segment_time (s): waypoint 0 is the start point, the others are drawn uniformly in the box
    +- amplitude_m (m, per axis) from numpy's default_rng(seed), and a C2 cubic spline with zero
    velocity at its start joins them. Between waypoints the spline swings past the box, by at most
    PATH_OVERSHOOT_BOUND times the amplitude per axis.
    """

    seed: int
    amplitude_m: tuple[float, float, float]  # m, waypoint box half-widths
    segment_time: float  # s, time between waypoints
    start_time: float  # s, the hand holds still until then

    def waypoints(self, count: int) -> np.ndarray:
        """The first `count` waypoints (count, 3), m from the start; waypoint 0 is the start itself.

        Drawn in sequence from the seed, so a longer list begins with a shorter one.
        """
        return _hand_waypoints(self.seed, tuple(map(float, self.amplitude_m)), int(count))[:count].copy()

    def __call__(self, t):
        """(position (..., 3) m relative to the start, velocity (..., 3) m/s) of the hand at time(s) t (s)."""
        t = np.asarray(t, dtype=float)
        tau = np.maximum(t - self.start_time, 0.0) / self.segment_time  # in segments; 0 until start_time
        needed = math.ceil(float(tau.max(initial=0.0))) + PATH_MARGIN_SEGMENTS
        segments = PATH_BASE_SEGMENTS * 2 ** max(0, math.ceil(math.log2(needed / PATH_BASE_SEGMENTS)))
        c = _hand_spline(self.seed, tuple(map(float, self.amplitude_m)), segments).c  # (4, segments, 3)
        # The spline's cubic pieces, evaluated directly (a scalar call runs once per plant step).
        k = np.minimum(tau.astype(int), segments - 1)
        d = (tau - k)[..., None]
        a3, a2, a1, a0 = c[0, k], c[1, k], c[2, k], c[3, k]
        position = ((a3 * d + a2) * d + a1) * d + a0
        velocity = ((3 * a3 * d + 2 * a2) * d + a1) / self.segment_time
        return position, velocity


    def at(self, t: float) -> tuple[list[float], list[float]]:
        """self(t) for one time t (s) in scalar math, the same numbers: ([x, y, z] m, [vx, vy, vz] m/s).
        What a 1 kHz system calls (numpy on 3-vectors costs more than the arithmetic)."""
        tau = max(t - self.start_time, 0.0) / self.segment_time
        needed = math.ceil(max(tau, 0.0)) + PATH_MARGIN_SEGMENTS
        segments = PATH_BASE_SEGMENTS * 2 ** max(0, math.ceil(math.log2(needed / PATH_BASE_SEGMENTS)))
        k = min(int(tau), segments - 1)
        d = tau - k
        a3, a2, a1, a0 = _spline_piece(self.seed, tuple(self.amplitude_m), segments, k)
        position = [((a3[i] * d + a2[i]) * d + a1[i]) * d + a0[i] for i in range(3)]
        velocity = [((3 * a3[i] * d + 2 * a2[i]) * d + a1[i]) / self.segment_time for i in range(3)]
        return position, velocity


@functools.lru_cache(maxsize=4096)
def _spline_piece(seed: int, amplitude: tuple, segments: int, k: int) -> list[list[float]]:
    """The cubic's coefficients [a3, a2, a1, a0] (each [x, y, z]) of segment k, as Python floats."""
    return _hand_spline(seed, tuple(map(float, amplitude)), segments).c[:, k].tolist()


@functools.lru_cache(maxsize=16)
def _hand_waypoints(seed: int, amplitude: tuple, count: int) -> np.ndarray:
    offsets = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(max(count - 1, 0), 3)) * np.asarray(amplitude)
    return np.vstack([np.zeros((1, 3)), offsets])


@functools.lru_cache(maxsize=16)
def _hand_spline(seed: int, amplitude: tuple, segments: int) -> CubicSpline:
    """The hand's path in units of segments: waypoint k at tau = k, zero velocity at both ends."""
    points = _hand_waypoints(seed, amplitude, segments + 1)
    return CubicSpline(np.arange(segments + 1, dtype=float), points, axis=0, bc_type="clamped")
