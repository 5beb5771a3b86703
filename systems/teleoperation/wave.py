"""The wave-variable architecture (Niemeyer and Slotine, 1991): the master and the slave exchange waves
u = (b xdot + F) / sqrt(2 b) and v = (b xdot - F) / sqrt(2 b) rather than positions and forces, which
makes the channel passive for any constant delay.

Per axis, with F the force each end puts into the channel along its velocity:
- the master knows its velocity v_m and receives the returning wave w: F_m = b v_m - sqrt(2 b) w, and it
  sends u = sqrt(2 b) v_m - w; the handle is pushed with -F_m;
- the slave receives u and commands the velocity xdot_d = (sqrt(2 b) u - F_s) / b, where F_s is its own PD
  force tracking x_d, the integral of xdot_d; it sends back w = u - 2 F_s / sqrt(2 b).
Then the power into the channel at the master, F_m v_m = (u^2 - w^2) / 2, less what leaves it at the
slave, F_s xdot_d, is the rate of change of the energy of the waves in flight, which is never negative.
The price: the slave tracks the integral of the master's velocity with an error of (1/b) times the
integral of F_m(t - T) - F_s(t) (position drift), and waves reflect at either end.
"""

import math

from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import finite_vector, non_negative, positive


class WaveMaster(LeafSystem):
    """The master's wave transform.

    .. pydrake_system::

        name: WaveMaster
        input_ports:
        - handle_position
        - handle_velocity
        - from_slave
        output_ports:
        - desired_force
        - to_slave
        - port_power

    handle_position (3, m; unused: the waves carry velocity), handle_velocity (3, m/s); from_slave (6): the
    returning wave w (3, sqrt(W)) and three unused values. desired_force (3, N): sqrt(2 b) w - b v_m;
    to_slave (6): the wave u (3) and three zeros. port_power (1, W): F_m . v_m, the power into the channel.

    Args:
        impedance: b, N*s/m (> 0), the wave impedance.
    """

    def __init__(self, impedance):
        super().__init__()
        self._b = positive("impedance", impedance)
        self._root = math.sqrt(2.0 * self._b)
        self.DeclareVectorInputPort("handle_position", 3)
        self._v = self.DeclareVectorInputPort("handle_velocity", 3)
        self._w = self.DeclareVectorInputPort("from_slave", 6)
        self.DeclareVectorOutputPort("desired_force", 3, lambda c, o: o.SetFromVector(self._force(c)))
        self.DeclareVectorOutputPort("to_slave", 6, self._to_slave)
        self.DeclareVectorOutputPort("port_power", 1, self._power)

    def _force(self, context) -> list[float]:
        v, w = self._v.Eval(context).tolist(), self._w.Eval(context).tolist()
        return [self._root * w[i] - self._b * v[i] for i in range(3)]

    def _to_slave(self, context, output):
        v, w = self._v.Eval(context).tolist(), self._w.Eval(context).tolist()
        output.SetFromVector([self._root * v[i] - w[i] for i in range(3)] + [0.0, 0.0, 0.0])

    def _power(self, context, output):
        f, v = self._force(context), self._v.Eval(context).tolist()
        output.SetAtIndex(0, -(f[0] * v[0] + f[1] * v[1] + f[2] * v[2]))


class WaveSlave(LeafSystem):
    """The slave's wave transform and its PD, solved together (the PD's force sets the commanded velocity,
    which the PD tracks: F_s (1 + kd / b) = kp (x_d - x_s) + kd (sqrt(2 b) u / b - v_s)).

    .. pydrake_system::

        name: WaveSlave
        input_ports:
        - robot_state
        - tool_force
        - from_master
        output_ports:
        - actuation
        - to_master
        - port_power
        - commanded_position
        - slave_force

    robot_state (6): the robot's joint positions (m) and velocities (m/s); tool_force (3, N; unused);
    from_master (6): the wave u (3) and three unused values. actuation (3, N): F_s plus the force that holds
    the robot against gravity; to_master (6): the wave w (3) and three zeros; port_power (1, W): F_s .
    xdot_d, the power out of the channel; commanded_position (3, m): x_d, the integral of xdot_d, from the
    robot's start; slave_force (3, N): F_s. x_d is a state advanced each period.

    Args:
        impedance: b, N*s/m (> 0). origin: the robot's start (3, m). kp (N/m), kd (N*s/m): the PD.
        gravity_force: (3, N). period: s (> 0), the communication period.
    """

    def __init__(self, impedance, origin, kp, kd, gravity_force, period):
        super().__init__()
        self._b = positive("impedance", impedance)
        self._root = math.sqrt(2.0 * self._b)
        self._origin = finite_vector("origin", origin)
        self._kp, self._kd = non_negative("kp", kp), non_negative("kd", kd)
        self._gravity = finite_vector("gravity_force", gravity_force)
        self._period = positive("period", period)
        self._state = self.DeclareVectorInputPort("robot_state", 6)
        self.DeclareVectorInputPort("tool_force", 3)
        self._u = self.DeclareVectorInputPort("from_master", 6)
        self._target = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self.DeclareVectorOutputPort("actuation", 3, self._actuation)
        self.DeclareVectorOutputPort("to_master", 6, self._to_master)
        self.DeclareVectorOutputPort("port_power", 1, self._power)
        self.DeclareVectorOutputPort("commanded_position", 3,
                                     lambda c, o: o.SetFromVector(c.get_discrete_state(self._target).get_value()),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("slave_force", 3, lambda c, o: o.SetFromVector(self._solve(c)[0]))

    def _solve(self, context):
        """(F_s, xdot_d, u), each 3 values."""
        x = self._state.Eval(context).tolist()
        u = self._u.Eval(context).tolist()[:3]
        target = context.get_discrete_state(self._target).get_value().tolist()
        b, kp, kd, o = self._b, self._kp, self._kd, self._origin
        force = [(kp * (target[i] - (x[i] - o[i])) + kd * (self._root * u[i] / b - x[3 + i])) / (1.0 + kd / b)
                 for i in range(3)]
        velocity = [(self._root * u[i] - force[i]) / b for i in range(3)]
        return force, velocity, u

    def _actuation(self, context, output):
        force, _, _ = self._solve(context)
        output.SetFromVector([force[i] + self._gravity[i] for i in range(3)])

    def _to_master(self, context, output):
        force, _, u = self._solve(context)
        output.SetFromVector([u[i] - 2.0 * force[i] / self._root for i in range(3)] + [0.0, 0.0, 0.0])

    def _power(self, context, output):
        force, velocity, _ = self._solve(context)
        output.SetAtIndex(0, force[0] * velocity[0] + force[1] * velocity[1] + force[2] * velocity[2])

    def _update(self, context, state):
        _, velocity, _ = self._solve(context)
        target = context.get_discrete_state(self._target).get_value().tolist()
        state.get_mutable_vector(self._target).SetFromVector([target[i] + self._period * velocity[i] for i in range(3)])
