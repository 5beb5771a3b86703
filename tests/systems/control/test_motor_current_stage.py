"""MotorCurrentStage: I = tau / (K G), saturated per channel, quantized by the DAC, latched off on NaN/inf."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hapticsim.systems.control.motor_current_stage import MotorCurrentStage, dac_resolution_for_bits

K = np.array([0.0603, 0.0603, 0.0603])  # N*m/A, the five-link paper's motors
G = np.array([10.0, 10.7, 10.7])
MAX_CURRENT = 5.0  # A
RESOLUTION = dac_resolution_for_bits(12, MAX_CURRENT)  # A
PERIOD = 1e-3  # s


def stage(max_current=MAX_CURRENT, resolution=RESOLUTION):
    return MotorCurrentStage(K, G, max_current, resolution, PERIOD)


def outputs(system, context, tau):
    system.GetInputPort("joint_torque").FixValue(context, tau)
    return system.GetOutputPort("motor_current").Eval(context), system.GetOutputPort("fault").Eval(context)[0]


def test_dac_resolution_and_the_torque_step_it_sets():
    assert RESOLUTION == pytest.approx(2.44e-3, rel=1e-3)
    assert RESOLUTION * 0.0603 * 10.7 == pytest.approx(1.6e-3, rel=0.02)
    assert dac_resolution_for_bits(16, 1.0) == 2.0 / 65536


def test_small_torques_give_tau_over_KG_within_half_a_dac_step():
    system = stage()
    context = system.CreateDefaultContext()
    rng = np.random.default_rng(0)
    for tau in rng.uniform(-2.0, 2.0, (20, 3)):  # |tau / (K G)| < 3.4 A, inside the limit
        current, fault = outputs(system, context, tau)
        assert fault == 0.0
        np.testing.assert_array_less(np.abs(current - tau / (K * G)), RESOLUTION / 2 + 1e-12)
        codes = current / RESOLUTION
        np.testing.assert_allclose(codes, np.round(codes), atol=1e-9)  # integer multiples of the step


def test_a_current_halfway_between_two_dac_codes_rounds_to_the_even_code():
    # Currents at k + 1/2 steps (exact in binary: the step is a power of two), for odd and even k,
    # positive and negative: the DAC rounds half to even, as numpy.round does.
    system = MotorCurrentStage(np.ones(3), np.ones(3), 1.0, 2.0**-8, PERIOD)
    context = system.CreateDefaultContext()
    halfway = np.array([2.5, 3.5, -2.5]) * 2.0**-8
    current, _ = outputs(system, context, halfway)
    np.testing.assert_array_equal(current, np.array([2.0, 4.0, -2.0]) * 2.0**-8)
    np.testing.assert_array_equal(current, np.round(halfway / 2.0**-8) * 2.0**-8)


def test_ideal_dac_gives_the_exact_current():
    system = stage(resolution=0.0)
    context = system.CreateDefaultContext()
    for tau in ([0.1, -0.2, 0.3], [1e-6, 0.0, -1e-6]):
        np.testing.assert_allclose(outputs(system, context, tau)[0], np.array(tau) / (K * G), rtol=1e-14)


@pytest.mark.parametrize("resolution", [0.0, 2.0**-9, 0.25])  # steps that divide every limit
def test_saturates_at_exactly_max_current_per_channel(resolution):
    limits = np.array([1.0, 2.0, 3.0])
    system = stage(max_current=limits, resolution=resolution)
    context = system.CreateDefaultContext()
    for sign in (1.0, -1.0):
        for tau in (sign * np.array([50.0, 60.0, 70.0]), sign * np.array([1e6, 1e300, 5.0])):
            np.testing.assert_array_equal(outputs(system, context, tau)[0], sign * limits)
    # Just inside the limits, each channel is unsaturated on its own.
    inside = 0.5 * limits * K * G
    np.testing.assert_allclose(outputs(system, context, inside)[0], 0.5 * limits, atol=resolution / 2 + 1e-12)


def test_the_paper_dac_reaches_exactly_its_full_scale():
    system = stage()
    current, _ = outputs(system, system.CreateDefaultContext(), [100.0, -100.0, 3.0])
    np.testing.assert_array_equal(current[:2], [MAX_CURRENT, -MAX_CURRENT])


def test_never_exceeds_max_current_when_it_is_not_a_multiple_of_the_step():
    system = stage(max_current=1.0, resolution=0.3)
    context = system.CreateDefaultContext()
    for amps in (0.95, 1.0, 1.2, 100.0):
        current, _ = outputs(system, context, amps * K * G)
        np.testing.assert_allclose(current, 0.9)  # the largest code within 1 A, not round(1/0.3) = 3 steps
        assert np.all(np.abs(current) <= 1.0)
    np.testing.assert_allclose(outputs(system, context, 0.8 * K * G)[0], 0.9)  # 0.8 A rounds to the nearest step


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_torque_zeroes_every_channel_at_once(bad):
    system = stage()
    context = system.CreateDefaultContext()
    current, fault = outputs(system, context, [0.5, bad, -0.5])
    np.testing.assert_array_equal(current, np.zeros(3))
    assert fault == 1.0


def test_fault_latches_and_current_stays_zero_after_the_input_recovers():
    system = stage()
    context = system.CreateDefaultContext()
    simulator = Simulator(system, context)
    healthy = np.array([0.5, -0.3, 0.2])
    log = []

    def run(tau, until):
        system.GetInputPort("joint_torque").FixValue(context, tau)
        while context.get_time() < until - 1e-12:
            simulator.AdvanceTo(context.get_time() + PERIOD / 2)
            log.append(outputs(system, context, tau))

    run(healthy, 3 * PERIOD)
    assert all(fault == 0.0 and np.all(current != 0.0) for current, fault in log)
    run([0.5, np.nan, 0.2], 5 * PERIOD)
    run(healthy, 10 * PERIOD)
    after_nan = log[6:]
    assert all(fault == 1.0 and np.all(current == 0.0) for current, fault in after_nan)
    assert all(np.all(np.isfinite(current)) for current, _ in log)
    # A new context starts healthy again.
    assert outputs(system, system.CreateDefaultContext(), healthy)[1] == 0.0


def test_ports_are_named_for_their_signals():
    system = stage()
    assert system.GetInputPort("joint_torque").size() == 3
    assert system.GetOutputPort("motor_current").size() == 3
    assert system.GetOutputPort("fault").size() == 1
    assert system.num_input_ports() == 1 and system.num_output_ports() == 2


@pytest.mark.parametrize("kwargs, name", [
    (dict(torque_constant=[0.06, -0.06, 0.06]), "torque_constant"),
    (dict(torque_constant=[]), "torque_constant"),
    (dict(gear_ratio=[10.0, 10.0]), "gear_ratio"),
    (dict(gear_ratio=[10.0, 0.0, 10.0]), "gear_ratio"),
    (dict(max_current=-5.0), "max_current"),
    (dict(max_current=[5.0, 5.0]), "max_current"),
    (dict(dac_resolution=-1e-3), "dac_resolution"),
    (dict(dac_resolution=10.0), "dac_resolution"),
    (dict(period=0.0), "period"),
    (dict(period=float("nan")), "period"),
])
def test_bad_arguments_name_themselves(kwargs, name):
    args = dict(torque_constant=K, gear_ratio=G, max_current=MAX_CURRENT, dac_resolution=RESOLUTION, period=PERIOD)
    with pytest.raises(ValueError, match=name):
        MotorCurrentStage(**{**args, **kwargs})


@pytest.mark.parametrize("bits, max_current, name", [(0, 5.0, "bits"), (12, 0.0, "max_current")])
def test_dac_helper_rejects_bad_arguments(bits, max_current, name):
    with pytest.raises(ValueError, match=name):
        dac_resolution_for_bits(bits, max_current)
