"""The time-domain passivity controller at the master's port of a delayed channel: Hannaford and Ryu's
observer (2002), with a controller that bounds the energy the remote side can give back a period ahead,
robustly to the encoder's counts.

Over a delay the remote side seen from the master is a one-port that returns energy it was never given
(the tool's force arrives late). The observer sums the work the held force did on the handle,
-F(k-1) . (x(k) - x(k-1)), the energy a zero-order hold really exchanged at the measured positions. With
an encoder that sum changes only when a count changes: at rest and at low speed the measured displacement
is zero most periods and then one count (tens of micrometres on a handle), so the last period's velocity
predicts the next period's work badly. Every law that acts on it was tried on the five-link device
against 1e4 N/m over 60 ms: Hannaford and Ryu's damper alpha = -E/(T |v|^2) rose to thousands of N*s/m
and reversed the force each period (a supervisor fault); bounded so as never to reverse the force, it
stabilized but the energy fell to -0.009 J, a count's work lost at each count that followed a period
without one; on the filtered velocity it chattered with the counts of a handle held still and the energy
fell to -0.015 to -0.03 J (the damper let the force back when the count reversed, so it was higher at
the counts that gave energy than at those that took it).

So the controller bounds, rather than predicts, the next period's work. If the measured displacement
changes by at most `quantum` from one period to the next (two counts: a count's reversal), the work the
force F can do on the remote side next period is at most W(F) = F . d + |F| quantum, d the last period's
displacement. The controller keeps W(F_out) within what the observer holds plus a reserve,
W(F_out) <= E + reserve, scaling the force down (W is homogeneous in F) when the master's law asks for
more: the observed energy then never falls below -reserve, at rest, at a reversal or in motion, whatever
the counts do within the quantum. The force is never reversed and no damper acts on a quantized velocity;
the price is the force it withholds when the energy runs out (at rest, at most (E + reserve) / quantum in
magnitude): the operator feels the remote side less until motion into the force gives energy back.
"""

import math

from hapticsim.systems.rendering.passivity import PassivityController, observe


def energy_bounded_step(energy, last_force, displacement, force, reserve, quantum):
    """One period: (force out (3, N), energy observed (J), the force's scale in [0, 1]).

    energy: what the remote side has absorbed up to the last period (J); last_force: the force put out
    then (held since); displacement: the handle's measured motion over that period (m). The observer adds
    the held force's work on the remote side, -last_force . displacement. The force out is force scaled by
    the largest s in [0, 1] with W(s force) <= max(E + reserve, 0), W(F) = F . displacement + |F| quantum
    (the most work F can do next period if the displacement changes by at most quantum), s = 1 if W(force)
    is already within it: the next period's observed energy is then at least min(observed, -reserve) (module
    docstring).
    """
    observed = observe(energy, last_force, displacement)
    worst = (force[0] * displacement[0] + force[1] * displacement[1] + force[2] * displacement[2]
             + math.sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]) * quantum)
    budget = max(observed + reserve, 0.0)
    if worst <= budget:
        return list(force), observed, 1.0
    scale = budget / worst
    return [scale * f for f in force], observed, scale


class ChannelPassivityController(PassivityController):
    """Between the master's law and the device's controller: force in, desired_force out.

    .. pydrake_system::

        name: ChannelPassivityController
        input_ports:
        - force
        - handle_position
        output_ports:
        - desired_force
        - observed_energy
        - passivity_force_scale

    force (3, N): the master law's; handle_position (3, m, measured). desired_force (3, N): the force,
    scaled by energy_bounded_step; observed_energy (1, J): the energy the remote side has absorbed at the
    master's port; passivity_force_scale (1): the scale this period (1: the force passes).

    The observer's state is PassivityController's (systems/rendering/passivity.py); only the law of a
    period differs.

    Args:
        period: s (> 0). reserve: J (>= 0), how far below zero the observed energy may go.
        quantum: m (> 0), the largest change of the measured displacement from one period to the next
            that the bound covers (two of the encoder's counts at the handle, plus what the hand's
            acceleration adds in a period).
    """

    ACTION_PORT = "passivity_force_scale"

    def __init__(self, period, reserve, quantum):
        super().__init__(period)
        if not (math.isfinite(reserve) and reserve >= 0):
            raise ValueError(f"reserve must be a finite number >= 0 (got {reserve} J)")
        if not (math.isfinite(quantum) and quantum > 0):
            raise ValueError(f"quantum must be positive and finite (got {quantum} m)")
        self._reserve, self._quantum = float(reserve), float(quantum)

    def _step(self, energy, last_force, displacement, force):
        return energy_bounded_step(energy, last_force, displacement, force, self._reserve, self._quantum)
