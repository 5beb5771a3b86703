"""Argument checks the LeafSystems share, so that each refuses a bad size the same way."""

import numpy as np


def positive_int(name: str, value) -> int:
    """value as an int when it is a positive integer (a bool is not); else a ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)
