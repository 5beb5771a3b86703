"""Metrics over simulation logs: pure functions of arrays, tested on their own."""

import numpy as np


def handle_drift(handle_position: np.ndarray) -> float:
    """Largest distance (m) of the handle from where it started; handle_position is (N, 3)."""
    p = np.asarray(handle_position, dtype=float)
    return float(np.linalg.norm(p - p[0], axis=1).max())


def force_error(times: np.ndarray, measured: np.ndarray, desired: np.ndarray, after: float) -> float:
    """Largest |measured - desired| (N, Euclidean norm per sample) over samples at times >= after."""
    times = np.asarray(times, dtype=float)
    keep = times >= after
    if not keep.any():
        raise ValueError(f"no samples after {after} s (the log ends at {times[-1]:.3g} s)")
    error = np.asarray(measured, dtype=float)[keep] - np.asarray(desired, dtype=float)[keep]
    return float(np.linalg.norm(error, axis=1).max())
