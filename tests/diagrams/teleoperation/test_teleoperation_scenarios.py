"""The built-in teleoperation scenarios run through `simulate` with the device's own chain, and a bad
!Teleoperation is refused with its field named."""

import dataclasses

import numpy as np
import pytest

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import simulate


@pytest.mark.parametrize("name", ["five-link-teleop-wall", "delta-teleop-wall"])
def test_the_builtin_scenarios_press_the_remote_wall(name):
    _, scenario = load_scenario(name)
    log = simulate(name, scenario, duration=0.4)
    s = log.signals
    for signal in ("slave_position", "tool_force", "channel_energy", "handle_measured", "safety_state"):
        assert np.all(np.isfinite(s[signal])), signal
    # the hand presses the handle down; the slave follows it into the wall, which pushes back up
    assert s["slave_position"][-1, 2] < 0 and s["tool_force"][-1, 2] > 0
    assert not s["fault"].any()


@pytest.mark.parametrize("change, field", [
    (dict(architecture="four-channel"), "architecture"),
    (dict(delay_s=-0.01), "delay_s"),
    (dict(loss=1.0), "loss"),
    (dict(wave_impedance=0.0), "wave_impedance"),
    (dict(passivity_reserve_J=-1e-4), "passivity_reserve_J"),
    (dict(passivity_quantum_m=0.0), "passivity_quantum_m"),
])
def test_a_bad_teleoperation_is_refused(change, field):
    _, scenario = load_scenario("five-link-teleop-wall")
    bad = dataclasses.replace(scenario, environment=dataclasses.replace(scenario.environment, **change))
    with pytest.raises(ValueError, match=field):
        bad.validate("x")
