"""A solid sphere rendered through a god-object proxy (Zilles and Salisbury, 1995)."""

import math

from pydrake.systems.framework import BasicVector

from hapticsim.systems.rendering.environment import VirtualEnvironment
from hapticsim.systems.validation import finite_vector, non_negative


def _on_surface(c, R, x):
    """The point of the sphere (centre c, radius R) on the ray from c through x (x != c)."""
    d = [x[0] - c[0], x[1] - c[1], x[2] - c[2]]
    norm = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    if norm == 0.0:
        return [c[0], c[1], c[2] + R]  # the centre has no direction: the top, by convention
    s = R / norm
    return [c[0] + s * d[0], c[1] + s * d[1], c[2] + s * d[2]]


def _entry_point(c, R, a, b):
    """Where the segment from a (outside the sphere) to b (inside) first crosses the surface."""
    u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
    w = [a[0] - c[0], a[1] - c[1], a[2] - c[2]]
    A = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    B = 2.0 * (u[0] * w[0] + u[1] * w[1] + u[2] * w[2])
    C = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - R * R
    disc = max(B * B - 4.0 * A * C, 0.0)
    t = min(max((-B - math.sqrt(disc)) / (2.0 * A), 0.0), 1.0) if A > 0 else 0.0
    # Rounding leaves the crossing a few ulps off the surface: put it on the surface exactly.
    return _on_surface(c, R, [a[0] + t * u[0], a[1] + t * u[1], a[2] + t * u[2]])


def god_object_step(c, R, proxy, in_contact, p):
    """The proxy after one period: (proxy (3 m), in_contact) from the last proxy and the handle p.

    Outside the sphere the proxy is the handle. Entering, it stops where the handle's path crossed the
    surface; in contact it slides over the surface towards the point nearest the handle, never through
    the sphere however deep the handle goes: the god object of Zilles and Salisbury. On a sphere the slide
    ends at the radial projection of the handle while the handle is on the proxy's side of the centre,
    which is then taken at once; past the centre the proxy takes one tangent step a period from where it is.
    """
    r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]]
    if r[0] * r[0] + r[1] * r[1] + r[2] * r[2] >= R * R:
        return list(p), False
    if not in_contact:
        q = [proxy[0] - c[0], proxy[1] - c[1], proxy[2] - c[2]]
        outside = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] >= R * R
        return (_entry_point(c, R, proxy, p) if outside else _on_surface(c, R, p)), True
    q = [proxy[0] - c[0], proxy[1] - c[1], proxy[2] - c[2]]
    if q[0] * r[0] + q[1] * r[1] + q[2] * r[2] > 0.0:
        # The handle on the proxy's side of the centre: the nearest surface point, where the slide ends.
        return _on_surface(c, R, p), True
    # Past the centre the nearest surface point is on the far side: the proxy takes one step a period in
    # the tangent plane where it is, towards the handle, back onto the surface (Salisbury and Tarr's proxy
    # for implicit surfaces), so that it moves on continuously rather than jump across.
    n = [q[0] / R, q[1] / R, q[2] / R]
    e = [p[0] - proxy[0], p[1] - proxy[1], p[2] - proxy[2]]
    along = e[0] * n[0] + e[1] * n[1] + e[2] * n[2]
    return _on_surface(c, R, [proxy[i] + e[i] - along * n[i] for i in range(3)]), True


class GodObjectSphere(VirtualEnvironment):
    """A solid sphere (centre, radius) felt through a god-object proxy on its surface.

    .. pydrake_system::

        name: GodObjectSphere
        input_ports:
        - handle_position
        - handle_velocity
        output_ports:
        - desired_force
        - proxy_position

    The proxy (god_object_step) is updated once per period; its output and the force use the proxy for
    the present handle position (the update stores the same), so the proxy adds no period of delay. In
    contact F = K (proxy - p) - B (v . n) n, n the outward normal at the proxy; F = 0 outside.
    proxy_position (3, m): the proxy (the handle itself outside).

    Args:
        centre (3, m), radius (m, > 0), stiffness K (N/m, >= 0), damping B (N*s/m, >= 0), period (s, > 0).
    """

    def __init__(self, centre, radius, stiffness, damping, period):
        super().__init__()
        self._c = finite_vector("centre", centre)
        self._R = float(radius)
        if not (math.isfinite(self._R) and self._R > 0):
            raise ValueError(f"radius must be positive (got {radius} m)")
        self._K = non_negative("stiffness", stiffness)
        self._B = non_negative("damping", damping)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite (got {period} s)")
        self._state = self.DeclareDiscreteState(4)  # proxy (3), in contact (1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareVectorOutputPort("proxy_position", 3, self._calc_proxy, prerequisites_of_calc=self._depends())

    def _depends(self) -> set:
        return {self.all_input_ports_ticket(), self.xd_ticket()}

    def _proxy_now(self, context):
        x = context.get_discrete_state(self._state).get_value().tolist()
        p, _ = self.inputs(context)
        return god_object_step(self._c, self._R, x[:3], x[3] > 0.5, p)

    def _initialize(self, context, state):
        p, _ = self.inputs(context)
        inside = sum((p[i] - self._c[i]) ** 2 for i in range(3)) < self._R ** 2
        proxy = _on_surface(self._c, self._R, p) if inside else p
        state.get_mutable_vector(self._state).SetFromVector([*proxy, 1.0 if inside else 0.0])

    def _update(self, context, state):
        proxy, contact = self._proxy_now(context)
        state.get_mutable_vector(self._state).SetFromVector([*proxy, 1.0 if contact else 0.0])

    def _calc_proxy(self, context, output: BasicVector):
        output.SetFromVector(self._proxy_now(context)[0])

    def _calc_force(self, context, output: BasicVector):
        (x, contact), (p, v) = self._proxy_now(context), self.inputs(context)
        if not contact:
            output.SetFromVector([0.0, 0.0, 0.0])
            return
        c, R = self._c, self._R
        n = [(x[0] - c[0]) / R, (x[1] - c[1]) / R, (x[2] - c[2]) / R]
        damping = self._B * (v[0] * n[0] + v[1] * n[1] + v[2] * n[2])
        output.SetFromVector([self._K * (x[i] - p[i]) - damping * n[i] for i in range(3)])
