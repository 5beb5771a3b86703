"""The teleoperation loop simulated with the five-link device as master, against the analysis and the
theory: position-force's delay boundary, the wave channel's energy at a long delay, the passivity
controller's energy bound, and Z_t at zero delay against Lawrence's formula."""

import numpy as np
import pytest

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.studies.teleoperation import master_identification, stability, transparency
from hapticsim.diagrams.studies.teleoperation.experiment import _transparency_summary, loop_model, observed_energy
from hapticsim.diagrams.studies.teleoperation.two_port import POSITION_POSITION, position_force_boundary


@pytest.fixture(scope="module")
def five_link():
    name, scenario = load_scenario("five-link-teleop-wall")
    return name, scenario


@pytest.fixture(scope="module")
def master(five_link):
    name, scenario = five_link
    master = master_identification.identify_master(name, scenario)
    assert 0.1 < master.mass < 1.0  # the handle's effective mass along z, a few hundred grams
    # held by the hand across z, the handle's inertia couples to a lateral motion the grasp resists
    assert 0.0 < master.coupling_mass < master.mass and master.hold_stiffness == scenario.test_bed.stiffness
    return master


@pytest.fixture(scope="module")
def boundary(five_link, master):
    _, scenario = five_link
    return position_force_boundary(loop_model(scenario, master), 10000.0)["delay_s"]


@pytest.mark.slow
def test_position_force_is_stable_below_the_analytic_boundary_and_unstable_above(five_link, boundary):
    name, scenario = five_link
    assert 0.01 < boundary < 0.1
    below = stability.stability_run(name, scenario, architecture="position-force", delay_s=0.75 * boundary,
                                    stiffness=10000.0, quick=True)
    above = stability.stability_run(name, scenario, architecture="position-force", delay_s=1.25 * boundary,
                                    stiffness=10000.0, quick=True)
    assert stability.run_is_stable(below)
    assert not stability.run_is_stable(above)
    # stable, the tool presses the wall with what the hand's press holds: the loop closed through the contact
    assert below.signals["tool_force"][-1, 2] > 0.5


@pytest.mark.slow
def test_the_wave_channel_stores_energy_and_stays_stable_at_200_ms(five_link):
    name, scenario = five_link
    log = stability.stability_run(name, scenario, architecture="wave-variables", delay_s=0.2, stiffness=30000.0,
                                  quick=True)
    energy = log.signals["channel_energy"][:, 0]
    assert energy.min() >= -1e-9 and energy.max() > 1e-4  # the waves in flight carry energy, never less than none
    assert stability.run_is_stable(log)


@pytest.mark.slow
def test_the_passivity_controller_stabilizes_position_force_and_holds_its_energy(five_link, boundary):
    name, scenario = five_link
    delay = 1.6 * boundary  # past position-force's boundary on this wall
    without = stability.stability_run(name, scenario, architecture="position-force", delay_s=delay,
                                      stiffness=10000.0, quick=True)
    with_pc = stability.stability_run(name, scenario, architecture="position-force", delay_s=delay,
                                      stiffness=10000.0, passivity=True, quick=True)
    assert not stability.run_is_stable(without)
    assert observed_energy(without).min() < -1e-2  # the delayed remote side gave energy back: active
    assert stability.run_is_stable(with_pc)
    assert np.min(with_pc.signals["passivity_force_scale"]) < 0.5  # it had to act
    # the observer of the log (the held force's work on the measured handle) agrees with the controller's
    assert np.allclose(with_pc.signals["observed_energy"][:, 0], observed_energy(with_pc), atol=1e-9)
    reserve = scenario.environment.passivity_reserve_J
    assert -1e-3 <= -reserve <= with_pc.signals["observed_energy"].min() + 1e-9


def test_the_passivity_controller_holds_a_stiffer_wall_over_a_longer_delay(five_link):
    # position-force alone is unstable here too (its observer's energy falls to about -0.09 J): the
    # experiment's passivity runs show it; this one checks the controller's side only
    name, scenario = five_link
    log = stability.stability_run(name, scenario, architecture="position-force", delay_s=0.1, stiffness=30000.0,
                                  passivity=True, quick=True)
    assert stability.run_is_stable(log)
    assert observed_energy(log).min() >= -scenario.environment.passivity_reserve_J - 1e-9
    assert log.signals["tool_force"][-1, 2] > 0.5  # still pressing the wall, not let go of it


@pytest.mark.slow
def test_position_position_at_zero_delay_matches_lawrences_formula_within_3_dB(five_link, master):
    """One period of the hand's multisine in free space: Z_t at every component from 0.5 to 10 Hz against
    the two-port's prediction (the master identified, the slave and the laws modelled)."""
    name, scenario = five_link
    run = transparency.transparency_scenario(scenario, architecture=POSITION_POSITION, passivity=False,
                                             remote="free", stiffness=300.0, periods=1)
    measured = transparency.transparency_run(name, run)
    assert len(measured["frequency_Hz"]) == 20
    summary = _transparency_summary(loop_model(scenario, master), POSITION_POSITION, {"free": measured}, 300.0)
    assert summary["free"]["largest_gap_dB"] < 3.0
    # at 0.5 Hz the slave's PD, tracking the handle, shows as a damper of several N*s/m: the phase is far
    # from a mass's 90 degrees, and the prediction follows it
    assert summary["free"]["Zt_phase_deg"][0] < 45 and summary["free"]["Zt_predicted_phase_deg"][0] < 45
