"""Keeps a non-finite or impossible encoder reading away from the controller-side model.

The model's kinematics and dynamics run on a MultibodyPlant, whose SetPositions aborts the process on
a NaN, and a closed chain's model raises where no configuration closes its loops: a glitching encoder
would kill the controller before the safety supervisor could turn the force off. The supervisor reads
the raw angles (a NaN faults it with cause NAN) and the guard's reading_ok (cause ENCODER); everything
that evaluates the model reads the angles through this guard.
"""

import math
import sys

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import AffineSystem, SymbolicVectorSystem

from hapticsim.systems.validation import positive_int

_GOOD, _NON_FINITE, _REJECTED = 0, 1, 2  # the verdict on a reading


class ReadingGuard(LeafSystem):
    """Passes finite joint angles through; holds the last finite reading in place of a non-finite one.

    .. pydrake_system::

        name: ReadingGuard
        input_ports:
        - joint_angle
        output_ports:
        - joint_angle
        - reading_ok

    joint_angle: (n,) rad in and out. The output is the input whenever it is good: every entry finite
    and accepted(theta) true (the same values, bit for bit); else the last good input, sampled every
    `period` (the initial value at initialization; zeros if even that was not good). reading_ok: (1,)
    1.0 for a good input, 0.0 for one that is finite but not accepted (a non-finite one is the
    supervisor's own NAN).

    Args:
        num_joints: n (>= 1).
        period: s, > 0, the control period.
        accepted: theta -> bool, the model's test of a finite reading (None: every finite one). Asked by
            each callback of a tick that needs the verdict, with the same reading: a memoized test costs once.
    """

    def __init__(self, num_joints, period, accepted=None):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        if accepted is not None and not callable(accepted):
            raise ValueError(f"accepted must be a callable theta -> bool or None, got {accepted!r}")
        self._accepted = accepted
        self._input = self.DeclareVectorInputPort("joint_angle", n)
        self._held = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._hold)
        self.DeclareInitializationDiscreteUpdateEvent(self._first_hold)
        self.DeclareVectorOutputPort("joint_angle", n, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort("reading_ok", 1, self._calc_ok, prerequisites_of_calc={self.all_input_ports_ticket()})

    def _verdict(self, angles) -> int:
        # Computed where each callback needs it rather than in a cache entry, whose calc would be one more
        # Python callback a tick: `accepted` is the model's memo, which answers a reading asked again at once.
        if not math.isfinite(sum(angles.tolist())):
            return _NON_FINITE
        return _GOOD if self._accepted is None or bool(self._accepted(angles)) else _REJECTED

    def _first_hold(self, context, discrete_state):
        # Finite is all that is asked at initialization: the station's own first reading may not be in
        # yet (a driver reads in its initialization event too), and the model must not be asked about
        # that placeholder (the five-link model fixes its constant velocity map at its first query).
        angles = self._input.Eval(context)
        if math.isfinite(sum(angles.tolist())):
            discrete_state.get_mutable_vector(self._held).SetFromVector(angles)

    def _hold(self, context, discrete_state):
        angles = self._input.Eval(context)
        if self._verdict(angles) == _GOOD:
            discrete_state.get_mutable_vector(self._held).SetFromVector(angles)

    def _calc(self, context, output):
        angles = self._input.Eval(context)
        output.SetFromVector(angles if self._verdict(angles) == _GOOD else context.get_discrete_state(self._held).value())

    def _calc_ok(self, context, output):
        output.SetAtIndex(0, 0.0 if self._verdict(self._input.Eval(context)) == _REJECTED else 1.0)


class FiniteReadingGuard(Diagram):
    """ReadingGuard for a model that takes every finite reading (accepted None), in C++.

    .. pydrake_system::

        name: FiniteReadingGuard
        input_ports:
        - joint_angle
        output_ports:
        - joint_angle
        - reading_ok

    Ports as ReadingGuard's; reading_ok is always 1.0. A SymbolicVectorSystem holds the last finite
    reading (zeros until one arrives), since a Python callback costs microseconds on the 1 kHz path.
    """

    def __init__(self, num_joints, period):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        angles, held = symbolic.MakeVectorVariable(n, "theta"), symbolic.MakeVectorVariable(n, "held")
        # A non-finite |sum| fails <= DBL_MAX (as MotorCurrentStage's test).
        finite = abs(sum(angles[i] for i in range(n))) <= sys.float_info.max
        passed = [symbolic.if_then_else(finite, angles[i], held[i]) for i in range(n)]
        builder = DiagramBuilder()
        guard = builder.AddNamedSystem("hold_last_finite", SymbolicVectorSystem(
            state=held, input=angles, dynamics=passed, output=passed, time_period=period))
        builder.ExportInput(guard.get_input_port(), "joint_angle")
        builder.ExportOutput(guard.get_output_port(), "joint_angle")
        ok = builder.AddNamedSystem("every_finite_reading_ok", _always_ok())
        builder.ExportOutput(ok.get_output_port(), "reading_ok")
        builder.BuildInto(self)
        self.set_name("FiniteReadingGuard")


def _always_ok() -> AffineSystem:
    """reading_ok = 1.0 in C++: an affine system with no state and no input (y = y0), whose output depends
    on nothing that changes, so what reads it is never recomputed for it (Drake's ConstantVectorSource
    declares a dependence on time, so its readers would recompute every tick; a Python system would
    cost every step a callback for its witness functions)."""
    return AffineSystem(A=np.zeros((0, 0)), B=np.zeros((0, 0)), f0=np.zeros(0), C=np.zeros((1, 0)),
                        D=np.zeros((1, 0)), y0=[1.0])
