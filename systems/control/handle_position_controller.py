"""A Cartesian position controller for the handle: drive it to a target and hold it there.

This is the calibration's controller (the delta paper's Section 5: "a position controller drives the
device to each vertex"). The handle's position comes from the joint angles through the device's
kinematics; a PID on the position error gives a handle force, and the device's force map (J^T, or
(J_a^T)^+ with redundant motors) turns it into joint torques. Working in the handle's space rather
than per joint matters for redundantly actuated devices: four joint loops on a 3-DOF mechanism would
wind their integrators up against each other (an internal force no table should record), while the
force map only ever commands the minimum-norm torques of a handle force.

The reference moves from `start` to `target` along a minimum-jerk path (zero velocity and
acceleration at both ends) in `move_time`, then stays at the target. Both points are numeric
parameters of the context, so one diagram serves every vertex of a grid.
"""

from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from hapticsim.systems.validation import positive_int


def minimum_jerk(start, target, move_time: float, t: float):
    """(position, velocity) on the minimum-jerk path from start to target (m, m/s) at time t (s)."""
    position, velocity = _minimum_jerk(*np.asarray(start, dtype=float).tolist(),
                                       *np.asarray(target, dtype=float).tolist(), move_time, t)
    return np.array(position), np.array(velocity)


def _minimum_jerk(sx, sy, sz, tx, ty, tz, move_time: float, t: float):
    """minimum_jerk in floats, one component at a time (the controller evaluates it three times a period)."""
    if t >= move_time:
        return (tx, ty, tz), (0.0, 0.0, 0.0)
    s = max(t, 0.0) / move_time
    shape = s**3 * (10 - 15 * s + 6 * s**2)
    rate = 30 * s**2 * (1 - s) ** 2 / move_time
    dx, dy, dz = tx - sx, ty - sy, tz - sz
    return (sx + shape * dx, sy + shape * dy, sz + shape * dz), (rate * dx, rate * dy, rate * dz)


class HandlePositionController(LeafSystem):
    """A handle-space PID at a fixed period; outputs the joint torques and the handle force it commands.

    .. pydrake_system::

        name: HandlePositionController
        input_ports:
        - joint_angle
        output_ports:
        - joint_torque
        - handle_force

    joint_angle: (n,) rad, the encoder angles. handle_force: (3,) N,
    F = kp (p_ref - p) + ki integral(p_ref - p) + kd (v_ref - v), with v the handle velocity from the
    backward difference of p, low-pass filtered at velocity_cutoff_hz (encoder quantization
    differentiated raw would be a train of spikes). joint_torque: (n,) N*m, force_to_torque(theta) F.
    The integral is clamped so that ki times it stays within max_integral_force (anti-windup).

    Discrete state (updated every period): [integral (3), last position (3), filtered velocity (3)];
    `reset(context, start, target)` puts the controller at rest at start, aiming at target.

    Args:
        position_of: theta -> handle position (3,) m.
        force_to_torque: theta -> (n, 3) matrix from handle force to joint torques.
        num_joints: n.
        period: s, the control period.
        kp (N/m), ki (N/(m s)), kd (N s/m): the PID gains, the same along x, y and z.
        velocity_cutoff_hz: Hz, first-order low-pass on the velocity estimate.
        move_time: s, duration of the minimum-jerk move from start to target.
        max_integral_force: N, bound on |ki integral| per axis.
    """

    def __init__(self, position_of: Callable, force_to_torque: Callable, num_joints: int, period: float, *,
                 kp: float, ki: float, kd: float, velocity_cutoff_hz: float, move_time: float,
                 max_integral_force: float):
        super().__init__()
        for name, value in (("period", period), ("move_time", move_time), ("kp", kp),
                            ("velocity_cutoff_hz", velocity_cutoff_hz), ("max_integral_force", max_integral_force)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be positive, got {value}")
        for name, value in (("ki", ki), ("kd", kd)):
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must not be negative, got {value}")
        if not velocity_cutoff_hz < 0.5 / period:
            raise ValueError(f"velocity_cutoff_hz must lie below Nyquist, {0.5 / period:g} Hz "
                             f"(got {velocity_cutoff_hz})")
        self._position_of, self._force_to_torque = position_of, force_to_torque
        self._n, self._h = positive_int("num_joints", num_joints), float(period)
        self._kp, self._ki, self._kd = float(kp), float(ki), float(kd)
        self._move_time = float(move_time)
        # Exact discretization of a first-order low-pass at the period.
        self._alpha = float(1.0 - np.exp(-2 * np.pi * velocity_cutoff_hz * self._h))
        self._max_integral = float(max_integral_force) / self._ki if self._ki > 0 else 0.0
        self._theta = self.DeclareVectorInputPort("joint_angle", self._n)
        self._state = self.DeclareDiscreteState(9)
        self._points = self.DeclareNumericParameter(BasicVector(np.zeros(6)))  # start (3), target (3), m
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        depends_on = {self.all_input_ports_ticket(), self.xd_ticket(), self.all_parameters_ticket(), self.time_ticket()}
        self._force_port = self.DeclareVectorOutputPort("handle_force", 3, self._calc_force,
                                                        prerequisites_of_calc=depends_on)
        self.DeclareVectorOutputPort("joint_torque", self._n, self._calc_torque,
                                     prerequisites_of_calc={self._force_port.cache_entry().ticket()})

    def reset(self, context, start, target) -> None:
        """At rest at start (m), aiming at target (m); context is this system's own."""
        start, target = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
        context.get_mutable_numeric_parameter(self._points).SetFromVector(np.concatenate([start, target]))
        context.SetDiscreteState(self._state, np.concatenate([np.zeros(3), start, np.zeros(3)]))

    def _errors(self, context):
        """(p, p_ref - p, v_ref - v, state) at the context, all as floats.

        In scalar math (the same operations, one component at a time, as numpy's on the
        3-vectors): this runs three times a control period."""
        theta = self._theta.Eval(context)
        state = context.get_discrete_state(self._state).value().tolist()
        (rx, ry, rz), (wx, wy, wz) = _minimum_jerk(*context.get_numeric_parameter(self._points).value().tolist(),
                                                   self._move_time, context.get_time())
        p = self._position_of(theta)
        px, py, pz = p.tolist() if isinstance(p, np.ndarray) else (float(x) for x in p)
        return (px, py, pz), (rx - px, ry - py, rz - pz), (wx - state[6], wy - state[7], wz - state[8]), state

    def _calc_force(self, context, output):
        _, error, velocity_error, state = self._errors(context)
        kp, ki, kd = self._kp, self._ki, self._kd
        output.SetFromVector([kp * e + ki * i + kd * v for e, i, v in zip(error, state[:3], velocity_error)])

    def _calc_torque(self, context, output):
        theta = self._theta.Eval(context)
        output.SetFromVector(self._force_to_torque(theta) @ self._force_port.Eval(context))

    def _update(self, context, discrete_state):
        p, error, _, state = self._errors(context)
        h, bound, alpha = self._h, self._max_integral, self._alpha
        integral = [min(max(i + h * e, -bound), bound) for i, e in zip(state[:3], error)]
        velocity = [v + alpha * ((x - last) / h - v) for x, last, v in zip(p, state[3:6], state[6:])]
        discrete_state.get_mutable_vector(self._state).SetFromVector(integral + list(p) + velocity)
