"""The delta device on the test beds the five-link device has: a force clamp at the platform point P_e and
a linear stage dragging it."""

import copy

import numpy as np
import pytest

from hapticsim.diagrams.common import metrics
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.test_beds import ForceClamp, LinearStage


def delta_on(test_bed, **fields):
    """delta-hold (model gravity compensation, passive off, at home) on another test bed."""
    name, scenario = load_scenario("delta-hold")
    scenario = copy.deepcopy(scenario)
    scenario.test_bed = test_bed
    for key, value in fields.items():
        setattr(scenario, key, value)
    assert not scenario.passive_compensation and scenario.controller.gravity
    return name, scenario.validate()


@pytest.mark.parametrize("axis", [2, 0, 1], ids=["z", "x", "y"])
def test_clamped_delta_displays_3N_within_0p1N(axis):
    force = [0.0, 0.0, 0.0]
    force[axis] = 3.0
    name, scenario = delta_on(ForceClamp(), desired_force=force, desired_force_start=0.1, duration=0.6)
    log = simulate(name, scenario)
    sensed = log.signals["sensor_force"]
    # The sensor reads what the device pushes with (the five-link tests' convention): +3 N for +3 N.
    assert metrics.force_error(log.time, sensed, log.signals["desired_force"], after=0.4) <= 0.1
    assert sensed[-1, axis] == pytest.approx(3.0, abs=0.1)
    # Before the command the compensated device leans on the clamp with almost nothing.
    assert np.abs(sensed[log.time < 0.1]).max() < 0.05
    # The clamp holds the platform where it started: 3 N on 3e4 N/m is 0.1 mm.
    assert metrics.handle_drift(log.signals["handle_position"]) < 2e-4


def test_linear_stage_drags_the_platform_along_x():
    stage = LinearStage()
    name, scenario = delta_on(stage, duration=0.2)
    log = simulate(name, scenario)
    travel = log.signals["stage_state"][:, 0]
    moved = log.signals["handle_position"] - log.signals["handle_position"][0]
    expected, _, _ = stage.profile(log.time)
    np.testing.assert_allclose(travel, expected, atol=1e-4)
    assert travel[-1] > 0.01
    # The platform follows the carriage through the sensor's spring: |lag| = |force| / k.
    lag = np.abs(moved[:, 0] - travel)
    assert lag.max() < np.abs(log.signals["sensor_force"][:, 0]).max() / stage.stiffness + 1e-4
    # Accelerated toward +x, the platform lags behind the anchor: the sensor reads a pull toward -x.
    accelerating = (log.time > stage.start_time + stage.jerk_time) & (log.time < stage.acceleration_end())
    assert np.all(log.signals["sensor_force"][accelerating, 0] < -0.5)
