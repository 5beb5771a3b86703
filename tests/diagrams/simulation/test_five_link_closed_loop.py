"""The five-link force-control diagram on the simulated device: it holds, it falls without compensation,
it displays forces on a clamped handle, and it saturates where the motors do."""

import numpy as np
import pytest

from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.diagrams.scenarios.overrides import apply_overrides
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import simulate, summarize


def run(name, *overrides, duration=None):
    scenario_name, scenario = load_scenario(name)
    return simulate(scenario_name, apply_overrides(scenario, list(overrides)), duration=duration)


@pytest.mark.parametrize(
    "compensation",
    [
        [],  # the built-in setting: gravity
        ["controller.inertia=true"],  # the paper's dynamics compensation
        ["controller.inertia=true", "controller.friction=true"],  # ... plus Coulomb friction
    ],
    ids=["gravity", "dynamics", "dynamics+coulomb"],
)
@pytest.mark.slow
def test_compensated_device_holds_within_1mm_for_5s(compensation):
    log = run("five-link-hold", *compensation)
    assert log.time[-1] == pytest.approx(5.0)
    assert summarize(log)["handle_drift_m"] < 1e-3
    assert np.abs(log.signals["motor_current"]).max() > 0.5  # it is the motors that hold it


def test_uncompensated_device_falls_far():
    log = run("five-link-free-fall")
    assert summarize(log)["handle_drift_m"] > 0.05
    assert np.all(log.signals["motor_current"] == 0.0)
    # It falls: the handle ends lower than it started.
    assert log.signals["handle_position"][-1, 2] < log.signals["handle_position"][0, 2] - 0.05


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("magnitude", [1.0, 3.0, 5.0])
def test_force_display_error_is_below_0p1N(axis, magnitude):
    """Desired 1 to 5 N along each axis, at a well-conditioned configuration (near the home pose)."""
    force = np.zeros(3)
    force[axis] = -magnitude if axis == 2 else magnitude
    log = run("five-link-force-display", f"desired_force={force.tolist()}", "initial_q=[0.0, 0.6, -0.3]",
              duration=1.0)
    summary = summarize(log)
    assert summary["desired_force_N"] == force.tolist()
    assert summary["force_error_N"] <= 0.1
    # The force really is there: the sensor reads it, not zero.
    assert log.signals["sensor_force"][-1, axis] == pytest.approx(force[axis], abs=0.1)
    assert np.abs(log.signals["motor_current"]).max() <= 5.0


def test_currents_saturate_and_the_measured_force_plateaus():
    """Along x at theta1 = 0 only motor 1 works: the force tops out at K G I_max / r, however large the command."""
    measured = {}
    for command in (10.0, 20.0, 40.0):
        log = run("five-link-force-display", f"desired_force=[{command}, 0.0, 0.0]", "initial_q=[0.0, 0.6, -0.3]",
                  duration=0.8)
        assert np.abs(log.signals["motor_current"]).max() <= 5.0 + 1e-12
        measured[command] = log.signals["sensor_force"][-1, 0]
    assert measured[10.0] == pytest.approx(measured[20.0], rel=1e-3) == pytest.approx(measured[40.0], rel=1e-3)
    p = load_five_link_parameters()
    r = -FiveLinkModel(p).jacobian([0.0, 0.6, -0.3])[0, 0]  # dx/dtheta1 = -r at theta1 = 0
    plateau = p.K[0] * p.G[0] * 5.0 / r
    assert measured[40.0] == pytest.approx(plateau, rel=0.01)
    assert measured[40.0] < 10.0  # the command was far beyond it


def test_same_seed_same_log():
    a = run("five-link-hold", duration=0.3)
    b = run("five-link-hold", duration=0.3)
    for signal in a.signals:
        np.testing.assert_array_equal(a.signals[signal], b.signals[signal])


@pytest.mark.parametrize("name", ["five-link-hold", "five-link-force-display", "five-link-free-fall"])
def test_every_builtin_scenario_runs_briefly_with_finite_outputs(name):
    log = run(name, duration=0.2)
    assert log.time[-1] == pytest.approx(0.2)
    for signal, values in log.signals.items():
        assert np.all(np.isfinite(values)), signal
    summary = summarize(log)
    assert {"scenario", "duration_s", "realtime_factor"} <= set(summary)
