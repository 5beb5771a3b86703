"""Argument checks the LeafSystems share, so that each refuses a bad size the same way."""

import math

import numpy as np


def positive_int(name: str, value) -> int:
    """value as an int when it is a positive integer (a bool is not); else a ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def finite_vector(name: str, values, size: int = 3) -> list[float]:
    """values as a list of `size` finite floats; ValueError naming `name` otherwise."""
    try:
        vector = [float(v) for v in values]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} numbers (got {values!r})") from None
    if len(vector) != size or not all(math.isfinite(v) for v in vector):
        raise ValueError(f"{name} must be {size} finite numbers (got {values!r})")
    return vector


def non_negative(name: str, value) -> float:
    """value as a float when it is finite and >= 0; else a ValueError naming it."""
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0 (got {value})")
    return value


def positive(name: str, value) -> float:
    """value as a float when it is finite and > 0; else a ValueError naming it."""
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0 (got {value})")
    return value
