"""simulate(): an interrupted run hands back its log so far; durations must end; saturation is counted."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import (
    SimulationInterrupted,
    build_scenario,
    initial_context,
    saturated_fraction,
    simulate,
    station_alone,
    summarize,
)
from hapticsim.hardware.station_contract import ENCODER_ANGLE, SIMULATION_ONLY_PREFIX


def test_an_interrupt_hands_back_the_log_so_far_identical_to_a_run_that_short():
    name, scenario = load_scenario("five-link-force-display")

    def ctrl_c_at_a_quarter_second(context):
        if context.get_time() >= 0.25 - 1e-9:
            raise KeyboardInterrupt

    with pytest.raises(SimulationInterrupted) as stopped:
        simulate(name, scenario, duration=50.0, monitor=ctrl_c_at_a_quarter_second)
    assert isinstance(stopped.value, KeyboardInterrupt)  # a caller that ignores the log stops as before
    partial = stopped.value.log
    assert partial.interrupted and partial.time[-1] == pytest.approx(0.25)
    short = simulate(name, scenario, duration=0.25)
    assert not short.interrupted
    np.testing.assert_array_equal(partial.time, short.time)
    for signal, values in short.signals.items():
        np.testing.assert_array_equal(partial.signals[signal], values, err_msg=signal)
    summary = summarize(partial)
    assert summary["interrupted"] is True and summary["duration_s"] == pytest.approx(0.25)


@pytest.mark.parametrize("duration", [math.inf, math.nan, 0.0, -1.0])
def test_a_duration_that_would_not_end_is_refused(duration):
    name, scenario = load_scenario("five-link-hold")
    with pytest.raises(ValueError, match="positive finite"):
        simulate(name, scenario, duration=duration)


def test_saturated_fraction_counts_the_ticks_at_the_limit_per_motor():
    current = np.array([[5.0, 0.0, -5.0], [4.99, 0.0, -5.0], [-5.0, 1.0, 5.0], [0.0, 0.0, 5.0]])
    assert saturated_fraction(current, 5.0) == [0.5, 0.0, 1.0]


@pytest.mark.parametrize("scenario_name", ["five-link-force-display", "delta-operator-hand"])
def test_the_log_starts_with_the_signals_at_time_zero_each_in_its_own_size(scenario_name):
    """The first row is what the loop sees at t = 0 (not a hold's zero), every signal has its port's width."""
    name, scenario = load_scenario(scenario_name)
    built = build_scenario(name, scenario)
    context = initial_context(built)
    station = built.station.diagram
    station_context = station.GetMyContextFromRoot(context)
    at_start = {"encoder_angle": station.GetOutputPort(ENCODER_ANGLE).Eval(station_context)}
    for signal in ("plant_state", "joint_torque", *scenario.test_bed.signals):
        at_start[signal] = station.GetOutputPort(SIMULATION_ONLY_PREFIX + signal).Eval(station_context)
    log = simulate(name, scenario, duration=0.01)
    assert log.time[0] == 0.0 and len(log.time) == 11
    for signal, value in at_start.items():
        if signal == "plant_state":
            assert np.abs(log.signals["joint_angle"][0]).max() > 0  # the start is not the hold's zero
            continue
        assert log.signals[signal].shape == (11, len(value)), signal
        np.testing.assert_array_equal(log.signals[signal][0], value, err_msg=signal)
    assert np.abs(at_start["encoder_angle"]).max() > 0


def test_the_station_alone_starts_where_the_scenario_does_and_falls_without_current():
    """The plant of the bench's plant-only figure: the scenario's start, no controller holding it."""
    name, scenario = load_scenario("five-link-hold")
    held = simulate(name, scenario, duration=0.2)
    diagram, context = station_alone(name, scenario)
    station = diagram.GetSubsystemByName("station")
    encoders = station.GetOutputPort(ENCODER_ANGLE)
    np.testing.assert_array_equal(encoders.Eval(station.GetMyContextFromRoot(context)), held.signals["encoder_angle"][0])
    Simulator(diagram, context).AdvanceTo(0.2)
    fallen = encoders.Eval(station.GetMyContextFromRoot(context)) - held.signals["encoder_angle"][0]
    assert np.abs(fallen).max() > 10 * np.abs(held.signals["encoder_angle"][-1] - held.signals["encoder_angle"][0]).max()
