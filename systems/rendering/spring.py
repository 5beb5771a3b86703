"""A spring (with a damper) from the handle to a fixed point, and a viscous field."""

from hapticsim.systems.rendering.environment import VirtualEnvironment
from hapticsim.systems.validation import finite_vector, non_negative


class VirtualSpring(VirtualEnvironment):
    """F = -K (p - anchor) - B v: the handle held to anchor (3, m) by a spring K (N/m) and a damper B (N*s/m)."""

    def __init__(self, anchor, stiffness, damping=0.0):
        super().__init__()
        self._anchor = finite_vector("anchor", anchor)
        self._K = non_negative("stiffness", stiffness)
        self._B = non_negative("damping", damping)

    def force(self, p, v):
        a, K, B = self._anchor, self._K, self._B
        return [-K * (p[0] - a[0]) - B * v[0], -K * (p[1] - a[1]) - B * v[1], -K * (p[2] - a[2]) - B * v[2]]


class ViscousField(VirtualEnvironment):
    """F = -B v everywhere: the handle moves through a viscous fluid of damping B (N*s/m)."""

    def __init__(self, damping):
        super().__init__()
        self._B = non_negative("damping", damping)

    def force(self, p, v):
        B = self._B
        return [-B * v[0], -B * v[1], -B * v[2]]
