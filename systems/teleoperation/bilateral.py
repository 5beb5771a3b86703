"""The master's and the slave's laws of the direct bilateral architectures, position-position and
position-force, as LeafSystems with the ports every architecture shares.

Every signal crosses the channel as a displacement from where that end started (m) or a force (N), so
that both ends start at rest and the channel's first values (zeros) are right.
"""

from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import finite_vector, non_negative

POSITION_POSITION = "position-position"
POSITION_FORCE = "position-force"
DIRECT_ARCHITECTURES = (POSITION_POSITION, POSITION_FORCE)


def is_force_reflection(architecture) -> bool:
    """Whether a direct architecture reflects the tool's force (position-force) rather than coupling
    positions; ValueError for a name that is neither."""
    if architecture not in DIRECT_ARCHITECTURES:
        raise ValueError(f"architecture must be one of {', '.join(DIRECT_ARCHITECTURES)} (got {architecture!r})")
    return architecture == POSITION_FORCE


def slave_pd(kp, kd, target, target_velocity, position, velocity) -> list[float]:
    """The slave's PD force (3, N): kp (target - position) + kd (target_velocity - velocity)."""
    return [kp * (target[i] - position[i]) + kd * (target_velocity[i] - velocity[i]) for i in range(3)]


class DirectMaster(LeafSystem):
    """The master's side of position-position or position-force.

    .. pydrake_system::

        name: DirectMaster
        input_ports:
        - handle_position
        - handle_velocity
        - from_slave
        output_ports:
        - desired_force
        - to_slave
        - port_power

    handle_position (3, m), handle_velocity (3, m/s): the master's handle (base frame). to_slave (6): the
    handle's displacement from origin (m) and its velocity (m/s). from_slave (6): position-position, the
    slave's displacement (m) and velocity (m/s) from its start; position-force, the tool's contact force
    (3, N; the last three values unused). desired_force (3, N) for the master's controller:
    position-position, kp (x_s - x_m) + kd (v_s - v_m), a PD coupling to the slave; position-force,
    force_scale times the tool's force (direct force reflection). port_power (1, W): the power the handle
    puts into the channel, -desired_force . v_m.

    Args:
        architecture: position-position or position-force. origin: the handle's start (3, m). kp (N/m), kd
            (N*s/m): the coupling (position-position). force_scale: the tool force's scale (position-force).
    """

    def __init__(self, architecture, origin, kp=0.0, kd=0.0, force_scale=1.0):
        super().__init__()
        self._force_reflection = is_force_reflection(architecture)
        self._origin = finite_vector("origin", origin)
        self._kp, self._kd = non_negative("kp", kp), non_negative("kd", kd)
        self._scale = non_negative("force_scale", force_scale)
        self._p = self.DeclareVectorInputPort("handle_position", 3)
        self._v = self.DeclareVectorInputPort("handle_velocity", 3)
        self._remote = self.DeclareVectorInputPort("from_slave", 6)
        self.DeclareVectorOutputPort("desired_force", 3, lambda c, o: o.SetFromVector(self._force(c)))
        self.DeclareVectorOutputPort("to_slave", 6, self._to_slave,
                                     prerequisites_of_calc={self._p.ticket(), self._v.ticket()})
        self.DeclareVectorOutputPort("port_power", 1, self._power)

    def _force(self, context) -> list[float]:
        remote = self._remote.Eval(context).tolist()
        if self._force_reflection:
            return [self._scale * remote[i] for i in range(3)]
        p, v, o = self._p.Eval(context).tolist(), self._v.Eval(context).tolist(), self._origin
        return [self._kp * (remote[i] - (p[i] - o[i])) + self._kd * (remote[3 + i] - v[i]) for i in range(3)]

    def _to_slave(self, context, output):
        p, o = self._p.Eval(context).tolist(), self._origin
        output.SetFromVector([p[0] - o[0], p[1] - o[1], p[2] - o[2], *self._v.Eval(context).tolist()])

    def _power(self, context, output):
        f, v = self._force(context), self._v.Eval(context).tolist()
        output.SetAtIndex(0, -(f[0] * v[0] + f[1] * v[1] + f[2] * v[2]))


class DirectSlave(LeafSystem):
    """The slave's side of position-position or position-force: a PD on the master's displacement.

    .. pydrake_system::

        name: DirectSlave
        input_ports:
        - robot_state
        - tool_force
        - from_master
        output_ports:
        - actuation
        - to_master
        - port_power
        - slave_force

    robot_state (6): the remote robot's joint positions (m, the tool's centre) and velocities (m/s);
    tool_force (3, N): the contact force on the tool; from_master (6): the master's displacement (m) and
    velocity (m/s). actuation (3, N): F = kp (x_m - x_s) + kd (v_m - v_s) about the robot's start, plus
    the force that holds it against gravity. to_master (6): position-position, the slave's displacement
    from its start and its velocity; position-force, the tool force (and three zeros). port_power (1, W):
    the power the channel delivers into the slave side, scaled as the master sees it: force_scale F . v_d
    with v_d the master's velocity it tracks and F the PD's force (position-position) or the force the
    slave holds against the tool's contact force, -F_tool (position-force). slave_force (3, N): the PD's force, without the gravity's.

    Args:
        architecture: position-position or position-force. origin: the robot's start (3, m). kp (N/m), kd
            (N*s/m): the PD. gravity_force: (3, N) the actuation that holds the robot. force_scale: the
            master's force per N of the slave's (the channel's power counted at the master's scale).
    """

    def __init__(self, architecture, origin, kp, kd, gravity_force, force_scale=1.0):
        super().__init__()
        self._force_reflection = is_force_reflection(architecture)
        self._origin = finite_vector("origin", origin)
        self._kp, self._kd = non_negative("kp", kp), non_negative("kd", kd)
        self._gravity = finite_vector("gravity_force", gravity_force)
        self._scale = non_negative("force_scale", force_scale)
        self._state = self.DeclareVectorInputPort("robot_state", 6)
        self._tool = self.DeclareVectorInputPort("tool_force", 3)
        self._command = self.DeclareVectorInputPort("from_master", 6)
        self.DeclareVectorOutputPort("actuation", 3, self._actuation,
                                     prerequisites_of_calc={self._state.ticket(), self._command.ticket()})
        self.DeclareVectorOutputPort("to_master", 6, self._to_master,
                                     prerequisites_of_calc={self._state.ticket(), self._tool.ticket()})
        self.DeclareVectorOutputPort("port_power", 1, self._power)
        self.DeclareVectorOutputPort("slave_force", 3, lambda c, o: o.SetFromVector(self._pd(c)[0]),
                                     prerequisites_of_calc={self._state.ticket(), self._command.ticket()})

    def _pd(self, context):
        x = self._state.Eval(context).tolist()
        command, o = self._command.Eval(context).tolist(), self._origin
        position = [x[i] - o[i] for i in range(3)]
        return slave_pd(self._kp, self._kd, command[:3], command[3:], position, x[3:]), x[3:]

    def _actuation(self, context, output):
        force, _ = self._pd(context)
        output.SetFromVector([force[i] + self._gravity[i] for i in range(3)])

    def _to_master(self, context, output):
        if self._force_reflection:
            output.SetFromVector([*self._tool.Eval(context).tolist(), 0.0, 0.0, 0.0])
            return
        x, o = self._state.Eval(context).tolist(), self._origin
        output.SetFromVector([x[0] - o[0], x[1] - o[1], x[2] - o[2], *x[3:]])

    def _power(self, context, output):
        force, _ = self._pd(context)
        if self._force_reflection:
            force = [-f for f in self._tool.Eval(context).tolist()]
        v = self._command.Eval(context).tolist()[3:]
        output.SetAtIndex(0, self._scale * (force[0] * v[0] + force[1] * v[1] + force[2] * v[2]))
