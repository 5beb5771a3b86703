"""Keeps a non-finite encoder reading away from the controller-side model.

The model's kinematics and dynamics run on a MultibodyPlant, whose SetPositions aborts the process on
a NaN: a glitching encoder would kill the controller before the safety supervisor could turn the
force off. The supervisor reads the raw angles (and faults with cause NAN); everything that evaluates
the model reads them through this guard.
"""

import math

from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import positive_int


class ReadingGuard(LeafSystem):
    """Passes finite joint angles through; holds the last finite reading in place of a non-finite one.

    .. pydrake_system::

        name: ReadingGuard
        input_ports:
        - joint_angle
        output_ports:
        - joint_angle

    joint_angle: (n,) rad in and out. The output is the input whenever every entry is finite (the
    same values, bit for bit), else the last input that was finite, sampled every `period` (the
    initial value at initialization; zeros if even that was not finite).

    Args:
        num_joints: n (>= 1).
        period: s, > 0, the control period.
    """

    def __init__(self, num_joints, period):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        self._input = self.DeclareVectorInputPort("joint_angle", n)
        self._held = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._hold)
        self.DeclareInitializationDiscreteUpdateEvent(self._hold)
        self.DeclareVectorOutputPort("joint_angle", n, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()})

    def _hold(self, context, discrete_state):
        angles = self._input.Eval(context)
        if math.isfinite(angles.sum()):
            discrete_state.get_mutable_vector(self._held).SetFromVector(angles)

    def _calc(self, context, output):
        angles = self._input.Eval(context)
        output.SetFromVector(angles if math.isfinite(angles.sum()) else context.get_discrete_state(self._held).value())
