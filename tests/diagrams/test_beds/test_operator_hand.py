"""The OperatorHand test bed: its path, its scenario entry, and both devices held by it."""

import copy

import numpy as np
import pytest

from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.delta.statics import gravity_balance
from hapticsim.diagrams.scenarios.scenario import Scenario, load_scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.test_beds import OperatorHand
from hapticsim.hardware.simulated_device import SimulatedDevice
from hapticsim.hardware.stub_driver import DriverStub
from hapticsim.systems.instruments.hand_path import PATH_OVERSHOOT_BOUND


def test_the_path_is_the_seeds_whatever_the_duration_asked():
    hand = OperatorHand(seed=3)
    t = np.linspace(0.0, 8.0, 8001)
    x, v = hand.path(t)
    # Asking as far as 700 s builds the spline over many more waypoints: the first 8 s stay the same.
    x_long, v_long = hand.path(np.append(t, 700.0))
    np.testing.assert_allclose(x_long[:-1], x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(v_long[:-1], v, rtol=0, atol=1e-12)
    x_again, _ = OperatorHand(seed=3).path(t)
    np.testing.assert_array_equal(x_again, x)
    # One instant at a time (as the simulation asks) gives the same as the array.
    for i in (0, 1234, 5000, 8000):
        xi, vi = hand.path(t[i])
        assert xi.shape == (3,) and vi.shape == (3,)
        np.testing.assert_allclose(xi, x[i], atol=1e-15)
        np.testing.assert_allclose(vi, v[i], atol=1e-15)
    assert np.abs(OperatorHand(seed=4).path(t)[0] - x).max() > 0.01
    # A longer list of waypoints begins with a shorter one.
    np.testing.assert_array_equal(hand.waypoints(50)[:10], hand.waypoints(10))


def test_the_path_starts_at_rest_at_the_start_and_moves_after_start_time():
    hand = OperatorHand()
    x, v = hand.path([0.0, 0.1, hand.start_time])
    assert np.all(x == 0.0) and np.all(v == 0.0)
    # Just after start_time it leaves with zero velocity (the spline is clamped there).
    x1, v1 = hand.path(hand.start_time + 1e-3)
    assert np.linalg.norm(x1) < 1e-6 and np.linalg.norm(v1) < 1e-3
    x2, v2 = hand.path(hand.start_time + 0.5)
    assert np.linalg.norm(x2) > 1e-3 and np.linalg.norm(v2) > 1e-3


def test_the_path_passes_its_waypoints_drawn_in_the_amplitude_box():
    hand = OperatorHand(amplitude_m=[0.03, 0.01, 0.02], segment_time=0.5, seed=7)
    count = 201
    waypoints = hand.waypoints(count)
    box = np.asarray(hand.amplitude_m)
    assert np.all(waypoints[0] == 0.0)
    assert np.all(np.abs(waypoints) <= box)
    # The waypoints fill the box (uniformly drawn), not a corner of it.
    assert np.all(np.abs(waypoints).max(axis=0) > 0.9 * box)
    times = hand.start_time + hand.segment_time * np.arange(count)
    np.testing.assert_allclose(hand.path(times)[0], waypoints, atol=1e-15)
    # Between them the interpolating spline may swing past the box, by a bounded factor.
    x, _ = hand.path(np.linspace(0.0, times[-1], 20001))
    assert np.all(np.abs(x) <= PATH_OVERSHOOT_BOUND * box)


def test_the_path_is_smooth_through_its_waypoints():
    hand = OperatorHand(seed=1)
    knots = hand.start_time + hand.segment_time * np.arange(1, 6)
    eps = 1e-7
    before, after = hand.path(knots - eps), hand.path(knots + eps)
    np.testing.assert_allclose(after[0], before[0], atol=1e-8)  # position
    np.testing.assert_allclose(after[1], before[1], atol=1e-6)  # velocity
    # C2: the velocity's slope is continuous too.
    h = 1e-4

    def slope(t):
        return (hand.path(t + h)[1] - hand.path(t - h)[1]) / (2 * h)

    np.testing.assert_allclose(slope(knots + 2 * h), slope(knots - 2 * h), atol=0.01)
    # The velocity is the position's derivative.
    t = np.linspace(0.3, 5.0, 50)
    numeric = (hand.path(t + 1e-6)[0] - hand.path(t - 1e-6)[0]) / 2e-6
    np.testing.assert_allclose(hand.path(t)[1], numeric, atol=1e-6)


@pytest.mark.parametrize("bad, message", [
    (dict(stiffness=0.0), "stiffness"),
    (dict(damping=-1.0), "damping"),
    (dict(amplitude_m=[0.03, 0.03]), "amplitude_m"),
    (dict(amplitude_m=[0.03, -0.01, 0.03]), "amplitude_m"),
    (dict(segment_time=0.0), "segment_time"),
    (dict(start_time=-0.1), "start_time"),
    (dict(seed=-1), "seed"),
])
def test_bad_hands_are_refused_in_one_line(bad, message):
    with pytest.raises(ValueError, match=message) as error:
        OperatorHand(**bad).validate()
    assert "\n" not in str(error.value)


def test_a_scenario_file_with_an_operator_hand_loads_and_is_validated(tmp_path):
    path = tmp_path / "hand.yaml"
    path.write_text("device: delta\ntest_bed: !OperatorHand {stiffness: 500, amplitude_m: [0.01, 0.02, 0.0], seed: 4}\n")
    _, scenario = load_scenario(str(path))
    assert scenario.test_bed == OperatorHand(stiffness=500.0, amplitude_m=[0.01, 0.02, 0.0], seed=4)
    path.write_text("device: delta\ntest_bed: !OperatorHand {segment_time: -1}\n")
    with pytest.raises(ValueError, match="OperatorHand.segment_time"):
        load_scenario(str(path))
    with pytest.raises(ValueError, match="OperatorHand test bed needs the SimulatedDevice"):
        Scenario(device="delta", backend=DriverStub(), test_bed=OperatorHand()).validate()


def delta_held(hand: OperatorHand, **fields):
    name, scenario = load_scenario("delta-hold")  # model gravity compensation, passive off, at home
    scenario = copy.deepcopy(scenario)
    scenario.test_bed = hand
    for key, value in fields.items():
        setattr(scenario, key, value)
    assert not scenario.passive_compensation
    return name, scenario.validate()


def follows(log, hand):
    """(largest hand-handle distance (m), largest sensor force (N), the hand's largest excursion (m))."""
    hand_position = log.signals["hand_position"]
    gap = np.linalg.norm(log.signals["handle_position"] - hand_position, axis=1).max()
    force = np.linalg.norm(log.signals["sensor_force"], axis=1).max()
    excursion = np.linalg.norm(hand_position - hand_position[0], axis=1).max()
    return gap, force, excursion


@pytest.mark.slow
def test_the_compensated_delta_platform_follows_the_hand():
    hand = OperatorHand()
    name, scenario = delta_held(hand, duration=2.0)
    log = simulate(name, scenario)
    np.testing.assert_allclose(log.signals["hand_position"][0], log.signals["handle_position"][0], atol=1e-12)
    # Each logged row holds the sample-and-hold of the tick before (for every signal alike).
    np.testing.assert_allclose(log.signals["hand_position"][1:] - log.signals["hand_position"][0],
                               hand.path(log.time[:-1])[0], atol=1e-12)
    gap, force, excursion = follows(log, hand)
    assert excursion > 0.02  # the hand did move
    assert gap < force / hand.stiffness + 5e-4
    assert gap < 0.1 * excursion
    # Gravity compensated: the hand only feels the device's inertia and friction, little on average.
    assert force < 1.0
    assert np.linalg.norm(log.signals["sensor_force"].mean(axis=0)) < 0.1


def test_without_compensation_the_hand_holds_the_delta_devices_weight():
    # A firmer, well damped grasp, so that the sag (1 cm) and its transient are over by start_time;
    # no joint friction, which would hold part of the weight while the platform settles.
    hand = OperatorHand(stiffness=1000.0, damping=30.0, start_time=0.6)
    name, scenario = delta_held(hand, duration=0.6, backend=SimulatedDevice())
    scenario.controller.gravity = False
    log = simulate(name, scenario)
    assert np.all(log.signals["motor_current"] == 0.0)
    sensed = log.signals["sensor_force"][-1]
    params = load_delta_parameters()
    home, rest = log.signals["handle_position"][0], log.signals["handle_position"][-1]
    assert 0.005 < home[2] - rest[2] < 0.015  # it sagged into the grasp
    # The sensor reads the weight at the platform, -F_e (F_e is what holds the device up).
    at_home = -gravity_balance(params, home).F_e
    assert at_home[2] < -5.0
    assert np.linalg.norm(sensed - at_home) < 0.03 * np.linalg.norm(at_home)
    at_rest = -gravity_balance(params, rest).F_e
    assert np.linalg.norm(sensed - at_rest) < 0.005 * np.linalg.norm(at_rest)
    assert np.abs(log.signals["sensor_force"][-100:] - sensed).max() < 0.02  # at rest


def test_the_five_link_handle_follows_the_hand():
    hand = OperatorHand()
    name, scenario = load_scenario("five-link-hold")  # gravity compensated, joint friction
    scenario = copy.deepcopy(scenario)
    scenario.test_bed = hand
    scenario.initial_q = []  # home, where the hand's whole box (and its overshoot) is in reach
    log = simulate(name, scenario.validate(), duration=1.2)
    gap, force, excursion = follows(log, hand)
    assert excursion > 0.01
    assert gap < force / hand.stiffness + 5e-4
    assert gap < 0.1 * excursion
