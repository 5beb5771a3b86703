"""A device's gravity parameters: the mass moments its gravity torques are linear in.

Gravity torque is tau_g(q) = Y(q) pi: linear in each link's mass and first mass moment (mass times the
distance of its centre of mass along the link). A device lists its own (Device.gravity_parameters),
evaluates its holding torques for any vector of them (Device.gravity_torques, which is linear in the
vector, so the regressor Y is its value at the unit vectors), and turns a vector back into a parameter
set (Device.with_gravity_parameters). Identification (studies/identification/) needs nothing else.
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GravityParameters:
    """The standard gravity parameters of one parameter set (and counterweight choice)."""

    names: tuple[str, ...]  # e.g. "m_1*l_C3P1" (kg*m) or "m_e" (kg)
    units: tuple[str, ...]  # "kg*m" or "kg"
    values: np.ndarray  # (n,) their values in this parameter set
    # (n,) bool: those a parameter file may change to realize identified values (the others, such as the
    # masses that also set a link's inertia, or a counterweight, keep their value)
    free: np.ndarray

    def __post_init__(self):
        n = len(self.names)
        if not (len(self.units) == n and np.shape(self.values) == (n,) and np.shape(self.free) == (n,)):
            raise ValueError("gravity parameters: names, units, values and free must have one entry each")

    @property
    def count(self) -> int:
        return len(self.names)

    def checked(self, values, device: str) -> np.ndarray:
        """values as a float array, refused (ValueError naming the device) unless it has one entry per
        parameter and leaves every parameter that is not free at its value here."""
        v = np.asarray(values, dtype=float)
        if v.shape != self.values.shape:
            raise ValueError(f"the {device} device has {self.count} gravity parameters here, got {v.shape}")
        for name, value, old, free in zip(self.names, v, self.values, self.free):
            if not free and not math.isclose(value, old, rel_tol=1e-12, abs_tol=1e-15):
                raise ValueError(f"{name} is kept by a {device} parameter file ({old:g}), it cannot become {value:g}")
        return v
