"""The supervisor in a scenario's run: enabled by default and invisible, disabled on request, in the summary."""

import copy

import numpy as np
import pytest

from hapticsim.diagrams.scenarios.overrides import apply_overrides
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import simulate, summarize


def test_a_default_run_is_enabled_throughout_and_says_so():
    name, scenario = load_scenario("five-link-force-display")
    log = simulate(name, scenario, duration=0.3)
    assert np.all(log.signals["safety_state"] == 2.0) and np.all(log.signals["force_scale"] == 1.0)
    assert summarize(log)["safety"] == {"state": "ENABLED", "cause": "NONE", "fault_time_s": None}


def test_a_scenario_may_start_disabled_then_no_current_flows():
    name, scenario = load_scenario("delta-hold")
    scenario = apply_overrides(scenario, ["controller.safety.initial_state=DISABLED"])
    log = simulate(name, scenario, duration=0.1)
    assert np.all(log.signals["motor_current"] == 0.0)
    assert summarize(log)["safety"]["state"] == "DISABLED"


def test_a_fault_in_a_run_gives_its_cause_and_time():
    name, scenario = load_scenario("five-link-free-fall")
    scenario = copy.deepcopy(scenario)
    scenario.controller.safety.speed_limit_m_s = 0.5  # the fall passes 0.5 m/s
    summary = summarize(simulate(name, scenario, duration=1.0))
    assert summary["safety"]["cause"] == "VELOCITY" and summary["safety"]["fault_time_s"] > 0
    assert summary["fault"] is True


@pytest.mark.parametrize("setting", ["controller.safety.initial_state=ON", "controller.safety.ramp_s=-1"])
def test_bad_safety_settings_are_refused(setting):
    name, scenario = load_scenario("five-link-hold")
    with pytest.raises(ValueError, match="safety"):
        simulate(name, apply_overrides(scenario, [setting]), duration=0.01)
