"""The handle state from the encoders, and the passivity observer and controller."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from hapticsim.systems.rendering.handle_state import HandleState
from hapticsim.systems.rendering.passivity import PassivityController, passivity_step


def _run_handle_state(cutoff_hz, fk, angles_at, end=0.2, period=1e-3):
    builder = DiagramBuilder()
    state = builder.AddSystem(HandleState(fk, 2, period, cutoff_hz))
    times = np.linspace(0.0, end, 201)
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, angles_at(times))))
    builder.Connect(source.get_output_port(), state.get_input_port())
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    simulator.AdvanceTo(end)
    context = state.GetMyContextFromRoot(simulator.get_context())
    return state.GetOutputPort("handle_position").Eval(context), state.GetOutputPort("handle_velocity").Eval(context)


def _linear_fk(angles):
    return np.array([0.1 * angles[0], 0.2 * angles[1], 0.05])


def test_handle_velocity_is_the_difference_of_the_forward_kinematics():
    # Angles ramping at (1, -2) rad/s: the handle moves at (0.1, -0.4, 0) m/s; a ramp's backward difference is
    # exact, and the filter's steady state passes it whole (its DC gain is 1) once 0.2 s >> 1 / (2 pi 30 Hz).
    def ramp(t):
        return np.vstack([t, -2 * t])
    for cutoff in (None, 30.0):
        p, v = _run_handle_state(cutoff, _linear_fk, ramp)
        np.testing.assert_allclose(p, [0.02, -0.08, 0.05], atol=1e-12)
        np.testing.assert_allclose(v, [0.1, -0.4, 0.0], rtol=1e-6, atol=1e-9)


def test_a_reading_the_kinematics_refuses_holds_the_last_position():
    def fk(angles):
        if angles[0] > 0.1:
            raise ValueError("no configuration")
        return _linear_fk(angles)
    p, v = _run_handle_state(None, fk, lambda t: np.vstack([t, 0 * t]))
    np.testing.assert_allclose(p, [0.01, 0.0, 0.05], atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_passivity_step_counts_the_held_force_and_damps_a_deficit():
    T = 1e-3
    # Energy in store: the new force passes unchanged; the store falls by the held force's work, F . dp.
    force, energy, alpha = passivity_step(1e-3, [2.0, 0.0, 0.0], [1e-4, 0.0, 0.0], [3.0, 0.0, 0.0], T, math.inf)
    assert force == [3.0, 0.0, 0.0] and alpha == 0.0
    assert energy == pytest.approx(1e-3 - 2.0 * 1e-4)
    # The store is negative: the damper that would dissipate the deficit over a period at this speed.
    force, energy, alpha = passivity_step(1e-4, [2.0, 0.0, 0.0], [1e-4, 0.0, 0.0], [3.0, 0.0, 0.0], T, math.inf)
    deficit = 1e-4 - 2.0 * 1e-4
    assert energy == pytest.approx(deficit)
    assert alpha == pytest.approx(-deficit / (T * 0.1**2))
    assert force[0] == pytest.approx(3.0 - alpha * 0.1)
    assert alpha * 0.1**2 * T == pytest.approx(-deficit)  # its dissipation over the next period
    # A ceiling on the damper.
    assert passivity_step(1e-4, [2.0, 0.0, 0.0], [1e-4, 0.0, 0.0], [3.0, 0.0, 0.0], T, 1.0)[2] == 1.0


def test_passivity_controller_keeps_an_active_element_passive():
    """A negative damper, F = +2 v (it pushes the handle along its motion: active), driven through a
    sinusoidal motion: alone it would hand the operator the integral of 2 v^2, 0.018 J over the run; behind
    the controller the energy it has absorbed never falls below zero by more than two periods' work of the
    force at its largest, 2 * 2 v_max^2 T."""
    T, builder = 1e-3, DiagramBuilder()
    pc = builder.AddSystem(PassivityController(T))
    times = np.arange(0.0, 0.5, T)
    p = np.vstack([0.01 * np.sin(2 * np.pi * 3 * times), 0 * times, 0 * times])
    v = np.vstack([0.01 * 2 * np.pi * 3 * np.cos(2 * np.pi * 3 * times), 0 * times, 0 * times])
    position = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, p)))
    force = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, 2.0 * v)))
    builder.Connect(position.get_output_port(), pc.GetInputPort("handle_position"))
    builder.Connect(force.get_output_port(), pc.GetInputPort("force"))
    simulator = Simulator(builder.Build())
    context = pc.GetMyContextFromRoot(simulator.get_context())
    simulator.Initialize()
    v_max = 0.01 * 2 * np.pi * 3
    assert 2 * v_max**2 / 2 * 0.5 == pytest.approx(0.0178, rel=0.01)  # the mean of 2 v^2 times 0.5 s
    damped = 0
    for t in times[1:-1:7]:
        simulator.AdvanceTo(t)
        assert pc.GetOutputPort("observed_energy").Eval(context)[0] >= -2 * 2 * v_max**2 * T
        damped += pc.GetOutputPort("passivity_damping").Eval(context)[0] > 0
    assert damped > 10  # the controller acted
