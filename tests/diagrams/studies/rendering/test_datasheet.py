"""The datasheet's force and workspace figures, and its command's table."""

import numpy as np
import pytest
from cli import run_cli

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.scenarios.scenario import OperatorHand, load_scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.diagrams.studies.rendering import datasheet as sheet_module
from hapticsim.diagrams.studies.rendering import z_width
from hapticsim.diagrams.studies.rendering.datasheet import COMMERCIAL, format_datasheet, max_continuous_force


@pytest.mark.parametrize("name", ["five-link", "delta"])
def test_the_continuous_force_is_displayable_in_every_direction_and_no_more(name):
    """At the force found, no direction needs more than a motor's max_current, to the direction lattice's
    resolution (random directions, not the lattice's); and some direction needs all of one."""
    device = get_device(name)
    scenario_name, scenario = load_scenario(device.hold_scenario)
    setup = start_device(scenario_name, scenario)
    T = setup.force_map(setup.initial_motor_angles)
    K, G = setup.motor_constants()
    force = max_continuous_force(name)
    u = np.random.default_rng(0).normal(size=(5000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    current = np.abs(force * u @ np.asarray(T).T) / (np.asarray(K) * np.asarray(G))  # A per motor
    assert current.max() <= scenario.controller.max_current * 1.02
    assert current.max() >= scenario.controller.max_current * 0.95


def test_the_table_shows_the_device_beside_chai3d():
    sheet = {"device": "delta", "max_continuous_force_N": 7.1, "max_stable_stiffness_N_per_m": 2500.0,
             "max_damping_N_s_per_m": 16.0, "workspace_radius_m": 0.1, "commercial": COMMERCIAL}
    text = format_datasheet(sheet)
    assert "hapticsim delta" in text and "omega.3" in text and "5000" in text and "10.0 cm" in text
    result = run_cli("datasheet", "delta", "--workers", "0")
    assert result.returncode == 2 and "--workers must be at least 1" in result.stderr


def test_the_datasheets_walls_are_pressed_by_the_literature_hand(monkeypatch):
    """Every wall contact of the datasheet has the literature's fingertip (OperatorHand.from_literature()), whatever
    the sweep's settings say, and the sheet names it; the contacts are stood in for by a classification that is
    stable below Colgate and Brown's bound for that hand's damping (no simulation)."""
    hand, cases = OperatorHand.from_literature(), []

    def contact(case):
        cases.append(case)
        return {"stable": case.stiffness < 2 * case.hand_damping / 1e-3 and case.damping < 10.0}

    monkeypatch.setattr(z_width, "run_contact", contact)
    monkeypatch.setattr(sheet_module, "workspace_ball", lambda name: (np.zeros(3), 0.1))  # tested below
    settings = z_width.ZWidthSettings(stiffness_N_per_m=[1000.0, 4000.0, 16000.0], refine_steps=0)
    sheet = sheet_module.datasheet("five-link", settings)
    assert cases and all((c.hand_mass, c.hand_stiffness, c.hand_damping) == (hand.mass, hand.stiffness, hand.damping)
                         for c in cases)
    assert sheet["conditions"]["hand"] == {"mass_kg": hand.mass, "stiffness_N_per_m": hand.stiffness,
                                           "damping_N_s_per_m": hand.damping, "preload_N": settings.preload_N}
    assert sheet["max_stable_stiffness_N_per_m"] == 4000.0  # 2 * 3 N*s/m / 1 ms = 6000 N/m lies between 4000 and 16 000
    assert sheet["max_damping_N_s_per_m"] == 4.0  # the stand-in's B < 10 N*s/m, of the steps 1, 4, 16, 64


def test_the_workspace_ball_is_reached_everywhere_and_is_the_largest_about_its_centre():
    """Random points inside the ball (not the directions it was measured on) all reach; a ball 5 % larger
    about the same centre has unreachable points; and it is at least the ball about the start (the
    five-link device starts near a joint limit, where that ball is small)."""
    centre, radius = sheet_module.workspace_ball("five-link")
    rng = np.random.default_rng(1)
    u = rng.normal(size=(600, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    inside = centre + u * radius * rng.uniform(0.0, 1.0, (600, 1)) ** (1 / 3)
    scenario_name, scenario = load_scenario(get_device("five-link").hold_scenario)
    setup = start_device(scenario_name, scenario)
    assert all(setup.configuration_at(p) is not None for p in inside)
    assert any(setup.configuration_at(p) is None for p in centre + 1.05 * radius * u)
    about_start = sheet_module._radius_about(setup, setup.initial_handle_position, 0.5, sheet_module._directions(100), 20)
    assert radius >= about_start


@pytest.mark.slow
def test_the_datasheets_stiffness_comes_from_real_wall_contacts(monkeypatch):
    """End to end, on two walls only: the five-link device pressed by the literature hand (3 N*s/m: Colgate and
    Brown's bound about 2 b / T = 6000 N/m) displays 1000 N/m stably and not 16 000 N/m."""
    monkeypatch.setattr(sheet_module, "_max_stable_damping", lambda *args: 0.0)  # not the figure tested here
    monkeypatch.setattr(sheet_module, "workspace_ball", lambda name: (np.zeros(3), 0.1))
    monkeypatch.setattr(sheet_module, "max_continuous_force", lambda name: 1.0)
    settings = z_width.ZWidthSettings(stiffness_N_per_m=[1000.0, 16000.0], refine_steps=0)
    assert sheet_module.datasheet("five-link", settings)["max_stable_stiffness_N_per_m"] == 1000.0
