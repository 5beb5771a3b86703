"""FilteredDerivative: derivatives of polynomials, no start-up kick, and the -3 dB point of the velocity path."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import DiscreteDerivative, LinearSystem, LogVectorOutput, Sine

from hapticsim.systems.control.filtered_derivative import FilteredDerivative

PERIOD = 1e-3  # s


class Signal(LeafSystem):
    """theta(t) from a Python function of time."""

    def __init__(self, function, size):
        super().__init__()
        self.DeclareVectorOutputPort("joint_angle", size, lambda context, out: out.SetFromVector(function(context.get_time())))


def simulate(source, num_joints, cutoff_hz, duration, period=PERIOD):
    """Samples of (t, theta_dot, theta_ddot), one per period, from the source driving a FilteredDerivative."""
    builder = DiagramBuilder()
    source = builder.AddSystem(source)
    filt = builder.AddSystem(FilteredDerivative(num_joints, period, cutoff_hz))
    builder.Connect(source.get_output_port(0), filt.GetInputPort("joint_angle"))
    velocity = LogVectorOutput(filt.GetOutputPort("joint_velocity"), builder, publish_period=period)
    acceleration = LogVectorOutput(filt.GetOutputPort("joint_acceleration"), builder, publish_period=period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    return (velocity.FindLog(context).sample_times(), velocity.FindLog(context).data(),
            acceleration.FindLog(context).data())


def test_ramp_gives_its_slope_and_zero_acceleration():
    w = np.array([2.0, -0.5, 0.0])  # rad/s
    t, theta_dot, theta_ddot = simulate(Signal(lambda t: 0.3 + w * t, 3), 3, 50.0, 0.3)
    settled = t > 0.15  # the transient lasts a few 1/(2 pi 50 Hz) = 3.2 ms time constants
    np.testing.assert_allclose(theta_dot[:, settled].T, np.tile(w, (settled.sum(), 1)), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(theta_ddot[:, settled], 0.0, atol=1e-8)


def test_parabola_gives_its_constant_acceleration():
    c = np.array([4.0, -1.0])  # rad/s^2
    t, theta_dot, theta_ddot = simulate(Signal(lambda t: -0.2 + 0.5 * c * t**2, 2), 2, 50.0, 0.3)
    settled = t > 0.15
    np.testing.assert_allclose(theta_ddot[:, settled].T, np.tile(c, (settled.sum(), 1)), rtol=1e-6)
    # The velocity follows c t with the filter's constant lag; its slope is c.
    np.testing.assert_allclose(np.diff(theta_dot[:, settled], axis=1).T / PERIOD,
                               np.tile(c, (settled.sum() - 1, 1)), rtol=1e-6)


@pytest.mark.parametrize("theta0", [[0.7], [0.7, -1.2, 3.0]])
def test_constant_input_gives_exactly_zero_from_the_first_sample(theta0):
    system = FilteredDerivative(len(theta0), PERIOD, 70.0)
    context = system.CreateDefaultContext()
    system.GetInputPort("joint_angle").FixValue(context, theta0)
    simulator = Simulator(system, context)
    for k in range(12):
        simulator.AdvanceTo(k * PERIOD)
        for name in ("joint_velocity", "joint_acceleration"):
            np.testing.assert_array_equal(system.GetOutputPort(name).Eval(context), np.zeros(len(theta0)))
        simulator.AdvanceTo((k + 0.5) * PERIOD)  # and between samples
        np.testing.assert_array_equal(system.GetOutputPort("joint_velocity").Eval(context), np.zeros(len(theta0)))


def velocity_gain(frequency_hz, cutoff_hz, amplitude=0.01):
    """|theta_dot| / (2 pi f |theta|) in steady state, for theta = amplitude sin(2 pi f t)."""
    omega = 2 * math.pi * frequency_hz
    transient = 12 / (2 * math.pi * cutoff_hz)  # twelve filter time constants, twice over (two filters)
    window = max(6 / frequency_hz, 0.05)
    t, theta_dot, _ = simulate(Sine(amplitude, omega, 0.0, 1), 1, cutoff_hz, 2 * transient + window)
    keep = t >= 2 * transient
    basis = np.column_stack([np.sin(omega * t[keep]), np.cos(omega * t[keep]), np.ones(keep.sum())])
    coefficients, *_ = np.linalg.lstsq(basis, theta_dot[0, keep], rcond=None)
    return math.hypot(coefficients[0], coefficients[1]) / (omega * amplitude)


@pytest.mark.parametrize("cutoff_hz", [20.0, 50.0, 100.0])
def test_velocity_path_is_3db_down_at_the_cutoff(cutoff_hz):
    assert velocity_gain(0.05 * cutoff_hz, cutoff_hz) == pytest.approx(1.0, abs=0.01)  # flat well below
    low, high = 0.1 * cutoff_hz, min(5 * cutoff_hz, 0.45 / PERIOD)
    for _ in range(14):
        middle = math.sqrt(low * high)
        if velocity_gain(middle, cutoff_hz) > 1 / math.sqrt(2):
            low = middle
        else:
            high = middle
    assert math.sqrt(low * high) == pytest.approx(cutoff_hz, rel=0.10)


def test_discrete_only_with_read_only_settings():
    system = FilteredDerivative(3, PERIOD, 50.0)
    context = system.CreateDefaultContext()
    assert context.num_continuous_states() == 0 and context.num_discrete_state_groups() > 0
    assert system.period == PERIOD and system.cutoff_hz == 50.0
    with pytest.raises(AttributeError):
        system.cutoff_hz = 10.0
    assert [system.get_input_port(i).get_name() for i in range(system.num_input_ports())] == ["joint_angle"]
    assert [system.get_output_port(i).get_name() for i in range(system.num_output_ports())] == [
        "joint_velocity", "joint_acceleration"]
    assert all(system.get_output_port(i).size() == 3 for i in range(2))


@pytest.mark.parametrize("args, name", [((0, PERIOD, 50.0), "num_joints"), ((3, 0.0, 50.0), "period"),
                                        ((3, -1e-3, 50.0), "period"), ((3, PERIOD, 0.0), "cutoff_hz"),
                                        ((3, PERIOD, 600.0), "cutoff_hz")])
def test_bad_arguments_name_themselves(args, name):
    with pytest.raises(ValueError, match=name):
        FilteredDerivative(*args)


def _primitive_chain(n, period, cutoff_hz):
    """The same filter built from Drake's DiscreteDerivative and a first-order LinearSystem low-pass
    (y_k = a y_{k-1} + (1 - a) u_k), the independent reference of the one-system version."""
    a = math.exp(-2.0 * math.pi * cutoff_hz * period)
    eye = np.eye(n)
    builder = DiagramBuilder()
    stages = []
    for _ in range(2):
        derivative = builder.AddSystem(DiscreteDerivative(n, period, suppress_initial_transient=True))
        low_pass = builder.AddSystem(LinearSystem(A=a * eye, B=(1 - a) * eye, C=a * eye, D=(1 - a) * eye,
                                                  time_period=period))
        builder.Connect(derivative.get_output_port(), low_pass.get_input_port())
        stages.append((derivative, low_pass))
    builder.Connect(stages[0][1].get_output_port(), stages[1][0].get_input_port())
    builder.ExportInput(stages[0][0].get_input_port(), "joint_angle")
    builder.ExportOutput(stages[0][1].get_output_port(), "joint_velocity")
    builder.ExportOutput(stages[1][1].get_output_port(), "joint_acceleration")
    return builder.Build()


def test_equals_drakes_derivative_and_low_pass_primitives_to_the_bit():
    """A random walk of encoder readings (with a repeated reading and a jump) through both versions."""
    n, cutoff_hz, ticks = 3, 30.0, 300
    rng = np.random.default_rng(1)
    readings = 0.3 + np.cumsum(rng.normal(scale=1e-3, size=(ticks, n)), axis=0)
    readings[100] = readings[99]
    readings[200:] += 0.05
    outputs = []
    for system in (FilteredDerivative(n, PERIOD, cutoff_hz), _primitive_chain(n, PERIOD, cutoff_hz)):
        context = system.CreateDefaultContext()
        simulator = Simulator(system, context)
        rows = []
        for k, reading in enumerate(readings):
            system.GetInputPort("joint_angle").FixValue(context, reading)
            simulator.AdvanceTo(k * PERIOD)
            rows.append(np.concatenate([system.GetOutputPort(name).Eval(context)
                                        for name in ("joint_velocity", "joint_acceleration")]))
        outputs.append(np.array(rows))
    assert np.abs(outputs[0]).max() > 1.0  # rad/s or rad/s^2: the readings move
    np.testing.assert_array_equal(outputs[0], outputs[1])
