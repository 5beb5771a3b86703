"""The safety supervisor's command law as symbolic expressions, evaluated in C++ every tick, in two stages.

What the supervisor sends on (SafetySupervisor's docstring states the rules) is a pure function of
this tick's inputs and its state machine's state: the instant causes (non-finite input, rejected
reading, stop, force beyond the fault limit), the ramp, the force clamp and the scaling of the
rendered part at a saturated channel. Written as Expressions, a SymbolicVectorSystem evaluates it
without a Python callback; only the state machine's update stays in Python. Two stages, because an
Expression has no shared subexpressions: the gates (stage one) would otherwise be evaluated again
inside every channel's torque. Stage one's output is stage two's whole input (it passes the two torques
on), and stage two passes the machine's values on beside the command, so that the supervisor needs no
Multiplexer between the stages and one Demultiplexer after them: each leaf of a Diagram costs a tick
about as much as a hundred symbolic nodes (docs/safety.md, "Its cost"). The fault flag is stage two's,
from stage one's instant cause and state as Variables, not a second evaluation of the instant causes.

Drake's symbolic evaluation throws on a division by zero and on sqrt of a NaN, and if_then_else
evaluates only the branch it takes: every division and square root below sits in the branch whose
condition excludes a zero or a NaN.
"""

import sys
from dataclasses import dataclass

import numpy as np
from pydrake import symbolic

from hapticsim.systems.control.safety_states import FaultCause, SafetyState

_DBL_MAX = sys.float_info.max
# Machine layout (SupervisorLogic's discrete state) and the values the law reads from it.
STATE, CAUSE, RAMP, CALM, LAST_SAMPLE, STALE, LAST_ENABLE = range(7)
MACHINE_SIZE = 7
_ENABLING, _ENABLED, _FAULT = float(SafetyState.ENABLING), float(SafetyState.ENABLED), float(SafetyState.FAULT)
# The causes the law finds itself (a stop brings its own, SupervisorLogic._stop_cause).
_NAN, _FORCE, _ENCODER = float(FaultCause.NAN), float(FaultCause.FORCE), float(FaultCause.ENCODER)


@dataclass
class LawInputs:
    """The law's input Variables, in the order of its one input vector."""

    rendering: np.ndarray  # (n,) T F
    compensation: np.ndarray  # (n,)
    force: np.ndarray  # (3,) F
    angle: np.ndarray  # (n,)
    velocity: np.ndarray  # (n,)
    flags: np.ndarray  # (2,) the stop's cause (0: none), reading rejected (SupervisorLogic's)
    machine: np.ndarray  # (MACHINE_SIZE,)

    @staticmethod
    def make(n: int) -> "LawInputs":
        v = symbolic.MakeVectorVariable
        return LawInputs(v(n, "rendering"), v(n, "compensation"), v(3, "F"), v(n, "theta"), v(n, "theta_dot"),
                         v(2, "flag"), v(MACHINE_SIZE, "machine"))

    def sizes(self) -> list[int]:
        return [len(self.rendering), len(self.compensation), 3, len(self.angle), len(self.velocity), 2, MACHINE_SIZE]

    def vector(self) -> np.ndarray:
        return np.concatenate([self.rendering, self.compensation, self.force, self.angle, self.velocity, self.flags,
                               self.machine])


def _finite(values) -> symbolic.Formula:
    # A NaN or inf anywhere makes the sum non-finite, and a non-finite |sum| fails <= DBL_MAX.
    return abs(sum(values)) <= _DBL_MAX


def _any(formulas) -> symbolic.Formula:
    result = formulas[0]
    for formula in formulas[1:]:
        result = symbolic.logical_or(result, formula)
    return result


def _joint_scale(shown, held, limits):
    """The largest j in [0, 1] with |j shown_i + held_i| <= limit_i (where held alone is within limits)."""
    joint = symbolic.Expression(1.0)
    for a, b, limit in zip(shown, held, limits):
        # |a + b| > limit with |b| <= limit means a != 0.
        bound = symbolic.if_then_else(a > 0, (limit - b) / a, (-limit - b) / a)
        joint = symbolic.min(joint, symbolic.if_then_else(abs(a + b) > limit, bound, 1.0))
    return joint


def _whole_scale(tau, limits):
    """The largest factor that brings every channel of tau within its limit (the compensation saturates)."""
    scale = symbolic.Expression(np.inf)
    for t, limit in zip(tau, limits):
        scale = symbolic.min(scale, symbolic.if_then_else(t != 0.0, limit / abs(t), np.inf))
    return scale


GATES = ("rendering_gain", "compensation_gain", "instant_cause", "state", "cause")  # after the two torques


def gate_law(u: LawInputs, force_limit: float, force_fault_limit: float):
    """Stage one, Expressions [rendering (n), compensation (n), rendering_gain, compensation_gain,
    instant_cause, state, cause]: the torques passed on, the factors on T F (ramp times clamp) and on the
    compensation (ramp), zero whenever the command is off, and the instant causes."""
    finite = _finite(list(u.rendering) + list(u.compensation) + list(u.force) + list(u.angle) + list(u.velocity))
    # |F|, read only where every input is finite (in instant's finite branch, and under `on`, which needs
    # instant == 0): an Expression is evaluated wherever it appears, so the finite test, a sum over
    # every input, is not repeated inside it.
    magnitude = symbolic.sqrt(u.force[0] * u.force[0] + u.force[1] * u.force[1] + u.force[2] * u.force[2])
    instant = symbolic.if_then_else(
        symbolic.logical_not(finite), _NAN,
        symbolic.if_then_else(u.flags[1] > 0.5, _ENCODER, symbolic.if_then_else(
            u.flags[0] > 0.5, u.flags[0], symbolic.if_then_else(magnitude > force_fault_limit, _FORCE, 0.0))))
    state = u.machine[STATE]
    ramp = symbolic.if_then_else(state == _ENABLING, u.machine[RAMP], 1.0)
    active = symbolic.logical_or(state == _ENABLING, state == _ENABLED)
    on = symbolic.logical_and(symbolic.logical_and(instant == 0.0, active), ramp > 0.0)
    clamp = symbolic.if_then_else(magnitude > force_limit, force_limit / magnitude, 1.0) \
        if force_limit < np.inf else symbolic.Expression(1.0)
    return list(u.rendering) + list(u.compensation) + [
        symbolic.if_then_else(on, ramp * clamp, 0.0), symbolic.if_then_else(on, ramp, 0.0), instant, state,
        u.machine[CAUSE]]


def scaling_law(torques, gates, torque_limit, scale_saturated: bool):
    """Stage two, Expressions [joint_torque (n), force_scale, instant_cause, fault, state, cause] from the
    Variables of stage one's output (torques: T F and the compensation, gates: GATES): the rendered part
    scaled at a saturated channel (when scale_saturated); fault 1.0 in FAULT or while an instant cause is
    present."""
    n = len(torques) // 2
    rendering, compensation = torques[:n], torques[n:]
    rendering_gain, compensation_gain, instant, state, cause = gates
    passed = [instant, symbolic.if_then_else(symbolic.logical_or(state == _FAULT, instant != 0.0), 1.0, 0.0),
              state, cause]
    on = compensation_gain > 0.0  # stage one's gains are zero (and its inputs maybe NaN) when off
    shown = [rendering_gain * rendering[i] for i in range(n)]
    held = [compensation_gain * compensation[i] for i in range(n)]
    tau = [shown[i] + held[i] for i in range(n)]
    if not scale_saturated:
        return [symbolic.if_then_else(on, t, 0.0) for t in tau] + [rendering_gain] + passed
    saturated = _any([abs(tau[i]) > torque_limit[i] for i in range(n)])
    held_saturated = _any([abs(held[i]) > torque_limit[i] for i in range(n)])
    joint, whole = _joint_scale(shown, held, torque_limit), _whole_scale(tau, torque_limit)
    torque = [symbolic.if_then_else(on, symbolic.if_then_else(saturated, symbolic.if_then_else(
        held_saturated, tau[i] * whole, joint * shown[i] + held[i]), tau[i]), 0.0) for i in range(n)]
    return torque + [symbolic.if_then_else(on, rendering_gain * symbolic.if_then_else(saturated, symbolic.if_then_else(
        held_saturated, whole, joint), 1.0), 0.0)] + passed
