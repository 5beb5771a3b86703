"""A one-sided virtual wall: a plane with a spring and a damper on the side it is solid."""

from hapticsim.systems.rendering.environment import VirtualEnvironment, unit_vector
from hapticsim.systems.validation import finite_vector, non_negative


class VirtualWall(VirtualEnvironment):
    """The half-space (p - point) . normal < 0 is solid: inside it the handle is pushed out along normal.

    Penetration d = (point - p) . normal. For d > 0, F = (K d - B v . normal) normal (Colgate and Brown's
    virtual wall, a spring K and a damper B acting along the normal only, with no friction along the
    plane); F = 0 outside. The damper is not clipped: the force may pull towards the wall while the handle
    leaves it fast, as in the wall whose passivity b > K T / 2 + |B| describes (Colgate and Brown, 1994).

    Args:
        point: a point of the plane (3, m, base frame).
        normal: the plane's outward normal (3, any length > 0; normalized), pointing out of the solid side.
        stiffness: K, N/m (>= 0). damping: B, N*s/m (>= 0).
    """

    def __init__(self, point, normal, stiffness, damping=0.0):
        super().__init__()
        self._point = finite_vector("point", point)
        self._normal = unit_vector("normal", normal)
        self._K = non_negative("stiffness", stiffness)
        self._B = non_negative("damping", damping)

    def penetration(self, p) -> float:
        """d (m): how far p lies inside the wall (negative outside)."""
        n, c = self._normal, self._point
        return (c[0] - p[0]) * n[0] + (c[1] - p[1]) * n[1] + (c[2] - p[2]) * n[2]

    def force(self, p, v):
        d = self.penetration(p)
        if d <= 0.0:
            return [0.0, 0.0, 0.0]
        n = self._normal
        magnitude = self._K * d - self._B * (v[0] * n[0] + v[1] * n[1] + v[2] * n[2])
        return [magnitude * n[0], magnitude * n[1], magnitude * n[2]]
