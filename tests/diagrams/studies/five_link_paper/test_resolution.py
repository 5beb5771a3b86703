"""Force resolution: the DAC's command resolution and output quanta, derived and then measured on
the simulated clamped handle with small-step staircases (the paper's Fig. 8, Y direction)."""

import numpy as np
import pytest

from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.studies.five_link_paper.resolution import (
    command_steps,
    dac_step_for,
    force_quanta,
    measured_resolution,
    predicted_resolution,
    staircase,
    static_staircase_resolution,
)

THETA = [0.0, 0.6, -0.3]
DAC_STEP = 2 * 5.0 / 2**12  # A, 12 bits over +-5 A


@pytest.fixture(scope="module")
def model(five_link_params):
    return FiveLinkModel(five_link_params)


@pytest.fixture(scope="module")
def measured():
    return measured_resolution("y", initial_q=THETA, base_force_N=1.0)


def _codes(model, p, theta, axis, commands):
    """The current stage's DAC codes for commands f e_axis with gravity compensation (no saturation)."""
    a = model.jacobian(theta).T[:, axis]
    tau = np.outer(commands, a) + model.gravity_torque(theta)
    return np.rint(tau / (np.asarray(p.K) * np.asarray(p.G) * DAC_STEP)).astype(int)


def test_dac_step_is_2_max_current_over_2_to_the_bits():
    assert dac_step_for() == pytest.approx(DAC_STEP)
    assert dac_step_for(5.0, 16) == pytest.approx(10.0 / 65536)


def test_predicted_resolution_is_the_longest_command_run_without_a_code_change(model, five_link_params):
    """The derivation, checked on the quantizer itself: sweep the command finely over many steps and
    find the longest interval in which no channel's code changes."""
    p = five_link_params
    for theta, axis in ((THETA, 1), ([0.2, 0.8, -0.1], 1), ([0.3, 0.5, 0.2], 2), ([0.1, 0.7, -0.4], 0)):
        predicted = predicted_resolution(model, p, theta, "xyz"[axis], DAC_STEP)
        steps = command_steps(model, p, theta, axis, DAC_STEP)
        a = model.jacobian(theta).T[:, axis]
        with np.errstate(divide="ignore"):  # a channel the axis does not drive has an infinite step
            np.testing.assert_allclose(steps, np.asarray(p.K) * np.asarray(p.G) * DAC_STEP / np.abs(a))
        assert predicted == pytest.approx(steps.min())
        fine = predicted / 2000
        commands = 1.0 + fine * np.arange(int(60 * predicted / fine))
        changes = np.flatnonzero(np.any(np.diff(_codes(model, p, theta, axis, commands), axis=0) != 0, axis=1))
        longest = np.diff(commands[changes]).max()
        assert longest == pytest.approx(predicted, abs=2 * fine)


def test_equal_channel_steps_interleave_and_resolve_finer_than_the_bound(model, five_link_params):
    """At maximum manipulability L3 sin(theta2) = -L1 sin(theta3): motors 2 and 3 have the same command
    step along y, their code changes interleave at a fixed phase, and no interval between changes
    reaches that step (the bound holds, but is not attained)."""
    p = five_link_params
    theta = [0.0, 0.65901726, -0.57324172]  # max_manipulability_configuration() of the default device
    steps = command_steps(model, p, theta, "y", DAC_STEP)
    assert steps[1] == pytest.approx(steps[2], rel=1e-5)
    bound = predicted_resolution(model, p, theta, "y", DAC_STEP)
    commands = 1.0 + bound / 1000 * np.arange(30_000)  # 30 bounds
    codes = _codes(model, p, theta, 1, commands)
    changes = np.flatnonzero(np.any(np.diff(codes, axis=0) != 0, axis=1)) + 1
    largest = np.diff(commands[changes]).max()
    assert static_staircase_resolution(model, p, theta, "y", DAC_STEP, commands) == pytest.approx(largest)
    assert largest < 0.6 * bound  # 4.5 mN against 8.3 mN


def test_predicted_y_resolution_at_theta1_zero_is_motor_2s(model, five_link_params):
    """At theta1 = 0 motor 1 does not drive y; (J^T e_y)_2 = -L3 sin(theta2) sets the finer step."""
    p = five_link_params
    steps = command_steps(model, p, THETA, "y", DAC_STEP)
    assert steps[0] == np.inf
    expected = p.K[1] * p.G[1] * DAC_STEP / (p.L3 * np.sin(THETA[1]))
    assert predicted_resolution(model, p, THETA, "y", DAC_STEP) == pytest.approx(expected, rel=1e-9)
    assert 0.005 < expected < 0.012  # 9.0 mN; the paper reports 7 mN


@pytest.mark.slow
def test_measured_resolution_equals_the_predicted_one_along_y(model, five_link_params, measured):
    predicted = predicted_resolution(model, five_link_params, THETA, "y", DAC_STEP)
    assert measured.resolution_N == pytest.approx(predicted, rel=0.05)
    # The same as the quantizer alone gives for these commands, to one fine step.
    stair = measured.staircase
    fine_step = stair.commanded_N[1] - stair.commanded_N[0]
    alone = static_staircase_resolution(model, five_link_params, THETA, "y", DAC_STEP, stair.commanded_N)
    assert measured.resolution_N == pytest.approx(alone, abs=1.01 * fine_step)
    # Every change is one channel's quantum along y: motor 2's or motor 3's.
    quanta = force_quanta(model, five_link_params, THETA, DAC_STEP)[1, 1:]  # along y, motors 2 and 3
    for step in measured.quanta_N:
        assert min(abs(abs(step) - abs(q)) for q in quanta) < 0.02 * np.abs(quanta).min()


def test_small_command_steps_change_the_output_only_every_few_steps_where_the_codes_change(
    model, five_link_params, measured
):
    stair = measured.staircase
    fine_step = stair.commanded_N[1] - stair.commanded_N[0]
    assert fine_step < measured.resolution_N / 10
    # Changes at exactly the levels where the simulated current stage changed a code ...
    code_changes = np.flatnonzero(np.any(np.diff(stair.current_codes, axis=0) != 0, axis=1)) + 1
    np.testing.assert_array_equal(measured.change_levels, code_changes)
    # ... and where the quantizer, fed the commands, changes them: the count the derivation predicts.
    codes = _codes(model, five_link_params, THETA, 1, stair.commanded_N)
    assert len(measured.change_levels) == np.count_nonzero(np.any(np.diff(codes, axis=0) != 0, axis=1))
    assert len(measured.change_levels) < (len(stair.commanded_N) - 1) / 10
    # Between changes the sensor holds still, to the noise floor.
    still = np.setdiff1d(np.arange(1, len(stair.commanded_N)), measured.change_levels)
    assert np.abs(np.diff(stair.measured_N)[still - 1]).max() < measured.noise_floor_N
    # On average the output follows the command.
    rise = stair.measured_N[-1] - stair.measured_N[0]
    assert rise == pytest.approx(stair.commanded_N[-1] - stair.commanded_N[0], abs=0.007)


def test_a_staircase_of_steps_just_above_the_resolution_shows_every_step(model, five_link_params):
    step = 1.1 * predicted_resolution(model, five_link_params, THETA, "y", DAC_STEP)
    stair = staircase("y", step, 8, initial_q=THETA, base_force_N=1.0, dwell_s=0.07)
    np.testing.assert_allclose(stair.commanded_N, 1.0 + step * np.arange(8))
    assert np.all(np.abs(np.diff(stair.measured_N)) > 1e-5)


def test_resolution_refuses_bad_arguments(model, five_link_params):
    with pytest.raises(ValueError, match="axis"):
        predicted_resolution(model, five_link_params, THETA, "q", DAC_STEP)
    with pytest.raises(ValueError, match="dac_step"):
        predicted_resolution(model, five_link_params, THETA, "y", 0.0)
    with pytest.raises(ValueError, match="levels"):
        staircase("y", 0.001, 1, initial_q=THETA, base_force_N=1.0)
    with pytest.raises(ValueError, match="average_s"):
        staircase("y", 0.001, 3, initial_q=THETA, base_force_N=1.0, dwell_s=0.01, average_s=0.02)
    with pytest.raises(ValueError, match="noise_floor_N"):
        measured_resolution("y", initial_q=THETA, noise_floor_N=-1.0)
