"""The command law speaks the supervisor's enums: the instant cause stage one finds, and the state and cause
the stages pass on, are SafetyState / FaultCause members, and they read the state machine's state by them."""

import math

import numpy as np
import pytest
from pydrake import symbolic

from hapticsim.systems.control.safety_supervisor import FaultCause, SafetyState
from hapticsim.systems.control.supervisor_law import (
    CAUSE,
    MACHINE_SIZE,
    RAMP,
    STATE,
    LawInputs,
    gate_law,
    scaling_law,
)

N = 3
FORCE_LIMIT, FAULT_LIMIT = 10.0, 20.0


def _evaluated(expressions, env):
    return [(e if isinstance(e, symbolic.Expression) else symbolic.Expression(e)).Evaluate(env) for e in expressions]


def _gates(state, cause=FaultCause.NONE, ramp=1.0, force=(1.0, 0.0, 0.0), angle=0.1, stop=0.0, rejected=0.0):
    """[instant_cause, fault, state, cause, rendering_gain, compensation_gain] for one situation: stage one's,
    and the fault flag that stage two makes of them."""
    u = LawInputs.make(N)
    machine = np.zeros(MACHINE_SIZE)
    machine[STATE], machine[CAUSE], machine[RAMP] = float(state), float(cause), ramp
    values = np.concatenate([np.full(N, 0.2), np.full(N, 0.1), force, np.full(N, angle), np.zeros(N),
                             [stop, rejected], machine])
    # Stage one passes the torques, the state and the cause on as its input Variables themselves.
    gates = _evaluated(gate_law(u, FORCE_LIMIT, FAULT_LIMIT), dict(zip(u.vector(), values)))
    stage = symbolic.MakeVectorVariable(len(gates), "stage")
    commands = _evaluated(scaling_law(stage[:2 * N], stage[2 * N:], [1.0] * N, True), dict(zip(stage, gates)))
    rendering_gain, compensation_gain, instant, passed_state, passed_cause = gates[2 * N:]
    assert commands[N + 1:] == [instant, commands[N + 2], passed_state, passed_cause]
    return [instant, commands[N + 2], passed_state, passed_cause, rendering_gain, compensation_gain]


@pytest.mark.parametrize("situation, expected_cause", [
    (dict(angle=math.inf), FaultCause.NAN),  # any non-finite value (a symbolic Environment takes no NaN)
    (dict(force=(0.0, 0.0, 25.0)), FaultCause.FORCE),
    (dict(rejected=1.0), FaultCause.ENCODER),
    (dict(stop=float(FaultCause.SOFTWARE)), FaultCause.SOFTWARE),
    (dict(stop=float(FaultCause.COMM_LOSS)), FaultCause.COMM_LOSS),
])
def test_an_instant_cause_is_the_fault_cause_member_and_turns_the_command_off(situation, expected_cause):
    instant, fault, state, cause, rendering_gain, compensation_gain = _gates(SafetyState.ENABLED, **situation)
    assert instant == float(expected_cause)
    assert FaultCause(int(instant)) is expected_cause
    assert (fault, rendering_gain, compensation_gain) == (1.0, 0.0, 0.0)
    assert (state, cause) == (float(SafetyState.ENABLED), float(FaultCause.NONE))


def test_the_latched_fault_state_and_its_cause_pass_through_as_members():
    instant, fault, state, cause, rendering_gain, _ = _gates(SafetyState.FAULT, cause=FaultCause.WATCHDOG)
    assert instant == float(FaultCause.NONE) and fault == 1.0 and rendering_gain == 0.0
    assert SafetyState(int(state)) is SafetyState.FAULT and FaultCause(int(cause)) is FaultCause.WATCHDOG


@pytest.mark.parametrize("state, ramp, gain", [
    (SafetyState.DISABLED, 0.5, 0.0),  # not active: off
    (SafetyState.ENABLING, 0.5, 0.5),  # the ramp's value
    (SafetyState.ENABLING, 0.0, 0.0),  # the ramp not started
    (SafetyState.ENABLED, 0.5, 1.0),  # the ramp is done: the full command, whatever the ramp slot holds
])
def test_the_law_reads_the_machine_state_by_the_safety_state_members(state, ramp, gain):
    instant, fault, passed_state, _, rendering_gain, compensation_gain = _gates(state, ramp=ramp)
    assert (instant, fault, passed_state) == (0.0, 0.0, float(state))
    assert rendering_gain == compensation_gain == gain


def test_the_force_clamp_scales_the_rendering_gain_only():
    *_, rendering_gain, compensation_gain = _gates(SafetyState.ENABLED, force=(0.0, 0.0, 15.0))
    assert rendering_gain == pytest.approx(FORCE_LIMIT / 15.0) and compensation_gain == 1.0
