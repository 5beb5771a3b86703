"""The parasitic-force metrics of a LinearStage run (the five-link paper's Fig. 10): pure functions of
the sensor force's x component; windows and definitions in diagrams/studies/evaluation/parasitic_force.py."""

import numpy as np

from hapticsim.diagrams.test_beds.beds import LinearStage

PEAK_GRACE_S = 0.05  # s, the peak window runs this long past the end of the acceleration
REST_WINDOW_S = 0.05  # s, the sensor is tared over this long before the stage starts
TAIL_SETTLE_S = 0.1  # s, the tail starts this long after the end of the acceleration
RINGING_WINDOW_S = 0.05  # s, width of the centred moving mean the ringing is measured about


def _between(time, begin, end=None) -> np.ndarray:
    time = np.asarray(time, dtype=float)
    keep = time >= begin - 1e-12
    if end is not None:
        keep &= time <= end + 1e-12
    return keep


def peak_N(time, force_x, accel_start: float, accel_end: float, grace: float = PEAK_GRACE_S) -> float:
    """max |F_x| (N) over samples with accel_start <= t <= accel_end + grace."""
    keep = _between(time, accel_start, accel_end + grace)
    if not keep.any():
        raise ValueError(f"no samples in the peak window [{accel_start:g}, {accel_end + grace:g}] s")
    return float(np.abs(np.asarray(force_x, dtype=float)[keep]).max())


def tail_N(time, force_x, tail_start: float, tail_end: float | None = None) -> float:
    """mean |F_x| (N) over samples with tail_start <= t (<= tail_end, default the end of the log)."""
    keep = _between(time, tail_start, tail_end)
    if not keep.any():
        raise ValueError(f"no samples in the tail (from {tail_start:g} s)")
    return float(np.abs(np.asarray(force_x, dtype=float)[keep]).mean())


def moving_mean(values, samples: int) -> np.ndarray:
    """Centred moving mean over an odd number of samples, for the samples whose whole window fits
    (len(values) - samples + 1 of them, the first centred at index samples // 2)."""
    if samples < 1 or samples % 2 == 0:
        raise ValueError(f"the moving mean needs an odd, positive number of samples (got {samples})")
    return np.convolve(np.asarray(values, dtype=float), np.ones(samples) / samples, mode="valid")


def ringing_N(time, force_x, tail_start: float, tail_end: float | None = None,
              window: float = RINGING_WINDOW_S) -> float:
    """RMS (N) of F_x minus its centred moving mean (width `window` s, rounded to an odd number of
    samples at the log's sample period) over the tail samples whose whole window lies in the tail."""
    time = np.asarray(time, dtype=float)
    keep = _between(time, tail_start, tail_end)
    values = np.asarray(force_x, dtype=float)[keep]
    if values.size < 2:
        raise ValueError(f"too few samples in the tail (from {tail_start:g} s) for a ringing")
    period = float(np.median(np.diff(time[keep])))
    samples = 2 * int(round(window / period / 2)) + 1
    if values.size < samples:
        raise ValueError(f"the tail ({values.size} samples) is shorter than the moving-mean window ({samples})")
    half = samples // 2
    residual = values[half: values.size - half] - moving_mean(values, samples)
    return float(np.sqrt(np.mean(residual**2)))


def stage_windows(stage: LinearStage) -> dict:
    """The windows of the metrics for a stage's profile (s): acceleration, peak window, tail start."""
    t0, t1 = stage.start_time, stage.acceleration_end()
    return {"acceleration_s": [t0, t1], "peak_window_s": [t0, t1 + PEAK_GRACE_S], "tail_start_s": t1 + TAIL_SETTLE_S}


def stage_metrics(time, sensor_force, stage: LinearStage) -> dict:
    """peak_N, tail_N, ringing_N of a LinearStage run's sensor force ((N, 3), N; x is column 0).

    A metric whose window the run does not reach is None (the run ended too early).
    """
    time = np.asarray(time, dtype=float)
    force_x = np.asarray(sensor_force, dtype=float)[:, 0]
    windows = stage_windows(stage)
    t0, t1 = windows["acceleration_s"]
    tail_start = windows["tail_start_s"]
    out = {"peak_N": None, "tail_N": None, "ringing_N": None, "rest_force_N": None}
    if time[-1] >= t0:
        rest = (time >= t0 - REST_WINDOW_S - 1e-12) & (time < t0 - 1e-9)  # strictly before the stage moves
        out["rest_force_N"] = float(force_x[rest].mean()) if rest.any() else 0.0
        out["peak_N"] = peak_N(time, force_x - out["rest_force_N"], t0, t1)
    if time[-1] >= tail_start:
        out["tail_N"] = tail_N(time, force_x, tail_start)
        try:
            out["ringing_N"] = ringing_N(time, force_x, tail_start)
        except ValueError:  # a tail shorter than the moving-mean window
            pass
    return out
