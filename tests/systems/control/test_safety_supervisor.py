"""SafetySupervisor alone: inputs fixed, ticks run by a Simulator, outputs against the issue's rules."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hapticsim.systems.control.safety_supervisor import FaultCause, SafetyState, SafetySupervisor

H = 1e-3
T = np.array([[0.1, 0.0, 0.0], [0.0, 0.2, 0.1], [0.0, -0.1, 0.2]])  # tau = T F, a fixed force map
LIMIT = np.array([0.6, 0.6, 0.6])  # N*m per channel


def make(**kwargs):
    args = dict(force_limit=10.0, force_fault_limit=100.0, speed_limit=1.0, watchdog_time=0.03, ramp_time=0.1)
    args.update(kwargs)
    system = SafetySupervisor(3, H, LIMIT, **args)
    context = system.CreateDefaultContext()
    simulator = Simulator(system, context)
    return system, context, simulator


def fix(system, context, force=(0.0, 0.0, 0.0), compensation=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0),
        angle=(0.0, 0.0, 0.0), **optional):
    force = np.asarray(force, dtype=float)
    system.GetInputPort("rendering_torque").FixValue(context, T @ force)
    system.GetInputPort("compensation_torque").FixValue(context, np.asarray(compensation, dtype=float))
    system.GetInputPort("desired_force").FixValue(context, force)
    system.GetInputPort("joint_angle").FixValue(context, np.asarray(angle, dtype=float))
    system.GetInputPort("joint_velocity").FixValue(context, np.asarray(velocity, dtype=float))
    # The handle speed |T^T theta_dot| of the fixed force map (T = J^T), as HandleSpeed gives it.
    system.GetInputPort("handle_speed").FixValue(context, [float(np.linalg.norm(T.T @ np.asarray(velocity)))])
    for name, value in optional.items():
        system.GetInputPort(name).FixValue(context, [value])


def out(system, context, name):
    value = system.GetOutputPort(name).Eval(context)
    return value if name == "joint_torque" else value[0]


def step(simulator, ticks=1):
    # Each call runs exactly `ticks` periodic updates: targets half a period past a tick, never on one.
    tick = round(simulator.get_context().get_time() / H - 0.5) + 1 if simulator.get_context().get_time() else 0
    simulator.AdvanceTo((tick + ticks - 0.5) * H)


def angle_deg(a, b):
    return math.degrees(math.acos(min(1.0, np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b))))


def state(system, context):
    return SafetyState(int(out(system, context, "state"))), FaultCause(int(out(system, context, "cause")))


def test_enabled_by_default_passes_the_sum_through_unchanged():
    system, context, _ = make()
    fix(system, context, force=[1.0, 2.0, -1.0], compensation=[0.01, -0.02, 0.03])
    np.testing.assert_allclose(out(system, context, "joint_torque"),
                               T @ [1.0, 2.0, -1.0] + [0.01, -0.02, 0.03], rtol=0, atol=1e-15)
    assert out(system, context, "force_scale") == 1.0
    assert state(system, context) == (SafetyState.ENABLED, FaultCause.NONE)


def test_the_force_is_clamped_to_its_magnitude_keeping_its_direction():
    system, context, _ = make(force_limit=1.0)
    force = np.array([0.3, -1.2, 0.4])  # |F| = 1.3 N > 1 N, every channel within its limit
    compensation = np.array([0.05, 0.0, -0.05])
    fix(system, context, force=force, compensation=compensation)
    tau = out(system, context, "joint_torque")
    displayed = np.linalg.solve(T, tau - compensation)
    np.testing.assert_allclose(np.linalg.norm(displayed), 1.0, rtol=1e-12)
    np.testing.assert_allclose(displayed, force / 1.3, atol=1e-12)
    assert out(system, context, "force_scale") == pytest.approx(1.0 / 1.3)


def test_saturated_channels_are_scaled_together_where_a_per_channel_clip_turns_the_force():
    system, context, _ = make()
    force = np.array([2.0, 4.0, -1.0])  # T F = [0.2, 0.7, -0.6]: channel 2 beyond 0.6 N*m
    fix(system, context, force=force)
    tau = out(system, context, "joint_torque")
    assert np.abs(tau).max() == pytest.approx(0.6)
    scaled = np.linalg.solve(T, tau)
    clipped = np.linalg.solve(T, np.clip(T @ force, -LIMIT, LIMIT))
    assert angle_deg(scaled, force) < 1e-6
    assert angle_deg(clipped, force) > 3.0  # the clip turns the displayed force by degrees
    assert out(system, context, "force_scale") == pytest.approx(0.6 / 0.7)


def test_with_compensation_the_displayed_part_is_scaled_and_the_compensation_kept_whole():
    system, context, _ = make()
    force, compensation = np.array([2.0, 4.0, -1.0]), np.array([0.1, 0.2, -0.3])  # channels 2, 3: 0.9, -0.9 N*m
    fix(system, context, force=force, compensation=compensation)
    tau = out(system, context, "joint_torque")
    assert np.all(np.abs(tau) <= LIMIT + 1e-15) and np.abs(tau).max() == pytest.approx(0.6)
    displayed = np.linalg.solve(T, tau - compensation)
    assert angle_deg(displayed, force) < 1e-6
    np.testing.assert_allclose(displayed, out(system, context, "force_scale") * force, rtol=1e-12)


def test_without_scaling_the_command_is_left_to_the_current_stage():
    system, context, _ = make(scale_saturated=False)
    fix(system, context, force=[2.0, 4.0, -1.0])
    np.testing.assert_allclose(out(system, context, "joint_torque"), T @ [2.0, 4.0, -1.0])


@pytest.mark.parametrize("port", ["desired_force", "joint_angle", "joint_velocity", "compensation_torque"])
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_input_zeroes_the_torque_at_once_and_latches_nan(port, bad):
    system, context, simulator = make()
    fix(system, context, force=[1.0, 1.0, 1.0], encoder_sample=0.0)
    size = system.GetInputPort(port).size()
    value = np.ones(size)
    value[-1] = bad
    system.GetInputPort(port).FixValue(context, value)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))  # same tick
    assert out(system, context, "fault") == 1.0
    step(simulator)
    fix(system, context, force=[1.0, 1.0, 1.0], encoder_sample=1.0)  # finite again
    assert state(system, context) == (SafetyState.FAULT, FaultCause.NAN)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_encoder_sample_latches_nan_at_the_tick_and_zeroes_the_torque_from_the_next(bad):
    system, context, simulator = make()
    fix(system, context, force=[1.0, 1.0, 1.0], encoder_sample=0.0)
    step(simulator)
    system.GetInputPort("encoder_sample").FixValue(context, [bad])
    step(simulator)
    fix(system, context, force=[1.0, 1.0, 1.0], encoder_sample=2.0)  # finite again
    assert state(system, context) == (SafetyState.FAULT, FaultCause.NAN)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))


def test_a_force_beyond_the_fault_limit_is_a_force_fault():
    system, context, simulator = make()
    fix(system, context, force=[1e6, 0.0, 0.0])
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    step(simulator)
    fix(system, context, force=[1.0, 0.0, 0.0])
    assert state(system, context) == (SafetyState.FAULT, FaultCause.FORCE)


def test_overspeed_brakes_with_cause_velocity():
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0], velocity=[0.0, 6.0, 0.0])  # |T^T qd| = sqrt(1.2^2 + 0.6^2) > 1
    step(simulator)
    assert state(system, context) == (SafetyState.FAULT, FaultCause.VELOCITY)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))


def test_the_stop_input_is_a_software_fault_at_once():
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0], stop=1.0)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    step(simulator)
    assert state(system, context) == (SafetyState.FAULT, FaultCause.SOFTWARE)


@pytest.mark.parametrize("value, cause", [(1.0, FaultCause.SOFTWARE), (float(FaultCause.COMM_LOSS), FaultCause.COMM_LOSS),
                                          (float(FaultCause.WATCHDOG), FaultCause.WATCHDOG), (1.5, FaultCause.SOFTWARE),
                                          (float(FaultCause.NAN), FaultCause.SOFTWARE), (99.0, FaultCause.SOFTWARE)])
def test_a_stop_that_names_a_cause_latches_it(value, cause):
    """The link's guard stops with COMM_LOSS's code, and the supervisor latches COMM_LOSS; a plain stop (1),
    a value that is no cause's code, or NAN's (a stop is not a non-finite input), latch SOFTWARE."""
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0], stop=value)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    step(simulator)
    assert state(system, context) == (SafetyState.FAULT, cause)


def test_a_reading_the_model_rejects_is_an_encoder_fault_at_once():
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0], reading_ok=1.0)
    assert np.any(out(system, context, "joint_torque") != 0.0)
    system.GetInputPort("reading_ok").FixValue(context, [0.0])
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    step(simulator)
    system.GetInputPort("reading_ok").FixValue(context, [1.0])
    assert state(system, context) == (SafetyState.FAULT, FaultCause.ENCODER)


def test_the_watchdog_trips_after_its_time_of_unchanged_samples_and_not_before():
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0], encoder_sample=0.0)
    for k in range(1, 50):  # a new sample every tick: never trips
        system.GetInputPort("encoder_sample").FixValue(context, [float(k)])
        step(simulator)
    assert state(system, context)[0] == SafetyState.ENABLED
    ticks = 0
    while state(system, context)[0] == SafetyState.ENABLED:  # frozen from here
        step(simulator)
        ticks += 1
    assert state(system, context) == (SafetyState.FAULT, FaultCause.WATCHDOG)
    assert ticks == 30  # 30 ms at 1 ms


def test_an_unconnected_sample_input_means_no_watchdog():
    system, context, simulator = make()
    fix(system, context, force=[1.0, 0.0, 0.0])
    step(simulator, 100)
    assert state(system, context)[0] == SafetyState.ENABLED


def test_no_automatic_recovery_and_re_enable_only_once_the_cause_has_cleared():
    system, context, simulator = make()
    fix(system, context, force=[0.0, 0.0, 0.0], stop=1.0, enable=0.0)
    step(simulator)
    assert state(system, context) == (SafetyState.FAULT, FaultCause.SOFTWARE)
    system.GetInputPort("enable").FixValue(context, [1.0])  # enable while the stop is still on: refused
    step(simulator, 5)
    assert state(system, context)[0] == SafetyState.FAULT
    system.GetInputPort("stop").FixValue(context, [0.0])  # cleared, but the enable is not new
    step(simulator, 50)
    assert state(system, context) == (SafetyState.FAULT, FaultCause.SOFTWARE)
    system.GetInputPort("enable").FixValue(context, [0.0])
    step(simulator)
    system.GetInputPort("enable").FixValue(context, [1.0])  # a new enable
    step(simulator)
    assert state(system, context) == (SafetyState.ENABLING, FaultCause.NONE)


def test_enabling_waits_for_a_calm_command_then_ramps_linearly():
    system, context, simulator = make(initial_state=SafetyState.DISABLED)
    fix(system, context, force=[5.0, 0.0, 0.0], enable=0.0)
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    system.GetInputPort("enable").FixValue(context, [1.0])
    step(simulator, 200)  # a large force stays commanded: waits, no current
    assert state(system, context)[0] == SafetyState.ENABLING
    np.testing.assert_array_equal(out(system, context, "joint_torque"), np.zeros(3))
    fix(system, context, force=[0.1, 0.0, 0.0], enable=1.0)  # under 0.2 N
    step(simulator, 4)  # more than 3 calm ticks
    assert out(system, context, "force_scale") == 0.0
    scales = []
    for _ in range(100):
        step(simulator)
        scales.append(out(system, context, "force_scale"))
    np.testing.assert_allclose(np.diff(scales[:-1]), H / 0.1, rtol=1e-9)  # linear over ramp_time = 0.1 s
    assert state(system, context)[0] == SafetyState.ENABLED and scales[-1] == 1.0


def test_a_ramp_restarts_when_the_force_rises_before_it_engages():
    system, context, simulator = make(initial_state=SafetyState.DISABLED)
    fix(system, context, force=[0.0, 0.0, 0.0], enable=1.0)
    step(simulator, 3)
    fix(system, context, force=[1.0, 0.0, 0.0], enable=1.0)  # not yet more than 3 calm ticks
    step(simulator, 10)
    assert out(system, context, "force_scale") == 0.0


@pytest.mark.parametrize("kwargs", [dict(force_limit=0.0), dict(force_fault_limit=5.0), dict(speed_limit=-1.0),
                                    dict(watchdog_time=math.nan), dict(ramp_time=-1.0),
                                    dict(initial_state=SafetyState.FAULT)])
def test_bad_arguments_are_refused(kwargs):
    with pytest.raises(ValueError):
        make(**kwargs)


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError, match="torque_limit"):
        SafetySupervisor(3, H, [1.0, 1.0], force_limit=1.0, force_fault_limit=2.0, speed_limit=1.0)
    with pytest.raises(ValueError, match="num_motors"):
        SafetySupervisor(0, H, 1.0, force_limit=1.0, force_fault_limit=2.0, speed_limit=1.0)
