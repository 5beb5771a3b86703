"""A passivity observer and a passivity controller (Hannaford and Ryu, 2002) around a virtual environment."""

import math

from pydrake.systems.framework import LeafSystem


def observe(energy, last_force, displacement) -> float:
    """Hannaford and Ryu's observer, one period: the energy absorbed so far (J) after the held force
    last_force (3, N) did its work over the handle's displacement (3, m), energy - last_force . displacement."""
    return energy - (last_force[0] * displacement[0] + last_force[1] * displacement[1]
                     + last_force[2] * displacement[2])


def passivity_step(energy, last_force, displacement, force, period, max_damping):
    """One period of the observer and controller: (force out (3, N), energy observed (J), damping alpha (N*s/m)).

    energy: what the environment has absorbed up to the last period (J); last_force: the force put out then,
    held over the period since; displacement: the handle's motion over that period (m). The observer adds
    the work the held force did, -last_force . displacement (the energy a zero-order hold really exchanged,
    not the present force times the present velocity, which would credit a late spring with the energy it
    is about to give back). If the sum is negative the environment has generated energy: the controller
    adds the damper alpha = -energy / (T |v|^2) (v = displacement / T, alpha at most max_damping) to this
    period's force, F - alpha v, and the next period's observation counts what it dissipated.
    """
    observed = observe(energy, last_force, displacement)
    v = [d / period for d in displacement]
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    if observed >= 0.0 or vv == 0.0:
        return list(force), observed, 0.0
    alpha = min(-observed / (period * vv), max_damping)
    return [force[i] - alpha * v[i] for i in range(3)], observed, alpha


class PassivityController(LeafSystem):
    """Between an environment and the controller: force in, desired_force out, passive by construction.

    .. pydrake_system::

        name: PassivityController
        input_ports:
        - force
        - handle_position
        output_ports:
        - desired_force
        - observed_energy
        - passivity_damping

    force (3, N): the environment's; handle_position (3, m). desired_force (3, N): force, with the
    passivity controller's variable damper when the observer's energy turns negative (passivity_step).
    observed_energy (1, J): the energy the environment (with the controller) has absorbed; passivity_damping
    (1, N*s/m): alpha this period. The observer uses the displacement over the last period and the force of
    this one, as Hannaford and Ryu's one-port observer does; it does not know of the amplifier's period of
    lag behind the command, so it underestimates the energy a delayed wall generates.

    Args:
        period: s (> 0). max_damping: N*s/m (> 0), alpha's ceiling (a damper larger than the device
            can display stably at this period is itself active).
    """

    ACTION_PORT = "passivity_damping"  # the name of the law's third output (a subclass's law may differ)

    def __init__(self, period, max_damping=math.inf):
        super().__init__()
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite (got {period} s)")
        if not max_damping > 0:
            raise ValueError(f"max_damping must be positive (got {max_damping} N*s/m)")
        self._period, self._max = float(period), float(max_damping)
        self._force = self.DeclareVectorInputPort("force", 3)
        self._position = self.DeclareVectorInputPort("handle_position", 3)
        self._state = self.DeclareDiscreteState(7)  # energy (1), last position (3), last force out (3)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        depends = {self.all_input_ports_ticket(), self.xd_ticket()}
        self.DeclareVectorOutputPort("desired_force", 3, lambda c, o: o.SetFromVector(self._now(c)[0]),
                                     prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("observed_energy", 1, lambda c, o: o.SetAtIndex(0, self._now(c)[1]),
                                     prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort(self.ACTION_PORT, 1, lambda c, o: o.SetAtIndex(0, self._now(c)[2]),
                                     prerequisites_of_calc=depends)

    def _now(self, context):
        x = context.get_discrete_state(self._state).get_value().tolist()
        p = self._position.Eval(context).tolist()
        displacement = [p[i] - x[1 + i] for i in range(3)]
        return self._step(x[0], x[4:], displacement, self._force.Eval(context).tolist())

    def _step(self, energy, last_force, displacement, force):
        """One period's (force out, energy, alpha): the law a subclass may replace, the observer's state kept."""
        return passivity_step(energy, last_force, displacement, force, self._period, self._max)

    def _initialize(self, context, state):
        state.get_mutable_vector(self._state).SetFromVector([0.0, *self._position.Eval(context).tolist(), 0.0, 0.0,
                                                              0.0])

    def _update(self, context, state):
        force, energy, _ = self._now(context)
        state.get_mutable_vector(self._state).SetFromVector([energy, *self._position.Eval(context).tolist(), *force])
