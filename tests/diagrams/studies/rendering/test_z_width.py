"""The Z-width experiment: the contact classification and its thresholds' sensitivity, the damping at the handle,
the passivity bounds, walls either side of them, and the command line."""

import dataclasses
import json
import math

import numpy as np
import pytest
from cli import run_cli

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.studies.rendering import z_width
from hapticsim.diagrams.studies.rendering.z_width import (
    CURVATURE_FLOOR_M,
    ENERGY_FRACTION,
    ContactCase,
    ZWidthSettings,
    contact_case_result,
    handle_damping,
    is_stable,
    passivity_bound,
    passivity_bounds,
    run_contact,
    run_z_width,
)
from hapticsim.systems.compensation.friction import FrictionParameters


def _contact(rate, lag):
    """A 20 Hz contact swinging about its rest point with envelope exp(rate t), and the wall's force
    K d sampled `lag` periods late (a late spring gives energy back, an early one takes it)."""
    T, K, wall = 1e-3, 1000.0, 0.002
    t = np.arange(0.0, 1.2, T)
    z = -0.001 + 0.0005 * np.exp(rate * t) * np.sin(2 * np.pi * 20 * t)  # the rest penetration is 3 mm
    penetration = wall - z
    force = K * np.roll(penetration, lag)
    force[:max(lag, 0)] = force[max(lag, 0)]
    return contact_case_result(t, z, force, K, wall - z[0])


def test_a_growing_contact_fed_by_a_late_wall_is_unstable_and_a_decaying_one_stable():
    growing = _contact(0.8, 1)
    assert not growing["stable"] and growing["growth"] == pytest.approx(math.exp(0.8 * 0.4), rel=0.05)
    assert growing["energy_generated_J"] > 0
    decaying = _contact(-0.8, 1)
    assert decaying["stable"] and decaying["growth"] == pytest.approx(math.exp(-0.8 * 0.4), rel=0.05)
    # An early wall dissipates: the growth comes from elsewhere, not from the wall.
    assert _contact(0.8, -1)["energy_generated_J"] < 0 and _contact(0.8, -1)["stable"]


def _graded_contact(k):
    """The log of a growing 20 Hz contact on a wall of stiffness k (the arguments of contact_case_result) whose
    swing and generated energy both grow with k: at the default thresholds the wall's energy passes the energy
    threshold from 3000 N/m and the swing the curvature floor from 1800 N/m, so each threshold moves the boundary
    as it is halved or doubled (unstable takes both: above max(3000, 1800) N/m)."""
    T = 1e-3
    t = np.arange(0.0, 1.2, T)
    z = -6.19e-6 * (k / 4000.0) * np.exp(0.5 * t) * np.sin(2 * np.pi * 20 * t)
    wall = 0.003
    # the wall's spring, at the middle of each period (it does no net work), and a negative damper c v with
    # c ~ k^2: it generates a fraction of the swing's spring energy proportional to k
    z_next = np.append(z[1:], z[-1])
    force = k * (wall - 0.5 * (z + z_next)) + 1.346e-2 * (k / 4000.0) ** 2 * (z_next - z) / T
    return t, z, force, k, wall - z[0]


def _reference_largest_stable(stiffnesses, steps, energy_fraction, curvature_floor_m):
    """The grid and its bisections, each contact classified afresh by contact_case_result with the thresholds."""
    def stable(k):
        return contact_case_result(*_graded_contact(k), energy_fraction=energy_fraction,
                                   curvature_floor_m=curvature_floor_m)["stable"]
    unstable = [k for k in stiffnesses if not stable(k)]
    low, high = max([k for k in stiffnesses if k < unstable[0]]), unstable[0]
    for _ in range(steps):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


def test_the_sensitivity_reclassifies_the_contacts_with_the_halved_and_doubled_thresholds(monkeypatch):
    """The largest stable K at B = 0 under each threshold halved and doubled is what contact_case_result gives with
    those thresholds, from the sweep's contacts kept (the walls the new bisections reach simulated, and counted)."""
    for k in (1000.0, 2500.0, 4000.0):  # a cell's verdict, given again from its kept quantities
        cell = contact_case_result(*_graded_contact(k))
        assert is_stable(cell) == cell["stable"]
        for ef, cf in ((ENERGY_FRACTION / 2, CURVATURE_FLOOR_M), (ENERGY_FRACTION, 2 * CURVATURE_FLOOR_M)):
            assert is_stable(cell, ef, cf) == contact_case_result(*_graded_contact(k), energy_fraction=ef,
                                                                  curvature_floor_m=cf)["stable"]
    simulated = []

    def contact(case):
        simulated.append(case.stiffness)
        return contact_case_result(*_graded_contact(case.stiffness))
    monkeypatch.setattr(z_width, "run_contact", contact)
    grid = [1000.0, 4000.0, 16000.0]
    settings = ZWidthSettings(stiffness_N_per_m=grid, damping_N_s_per_m=[0.0], refine_steps=3, cutoffs_hz=[],
                              passivity_controller=False)
    result = run_z_width("five-link", settings)
    sensitivity = result["classifier_sensitivity"]
    default = result["max_stable_stiffness_N_per_m"]
    assert default == pytest.approx(_reference_largest_stable(grid, 3, ENERGY_FRACTION, CURVATURE_FLOOR_M))
    found = {(r["threshold"], r["factor"]): r for r in sensitivity["reclassified"]}
    assert set(found) == {(name, f) for name in ("energy_fraction", "curvature_floor_m") for f in (0.5, 2.0)}
    for (name, factor), r in found.items():
        thresholds = {"energy_fraction": ENERGY_FRACTION, "curvature_floor_m": CURVATURE_FLOOR_M}
        thresholds[name] *= factor
        assert (r["energy_fraction"], r["curvature_floor_m"]) == pytest.approx(
            (thresholds["energy_fraction"], thresholds["curvature_floor_m"]))
        assert r["max_stable_stiffness_N_per_m"] == pytest.approx(_reference_largest_stable(grid, 3, **thresholds))
    # halved: the curvature floor (1800 N/m) binds; doubled: 6000 N/m; the floor doubled: 3600 N/m
    assert found["energy_fraction", 0.5]["max_stable_stiffness_N_per_m"] < 1800.0 < default
    assert found["energy_fraction", 2.0]["max_stable_stiffness_N_per_m"] > 4000.0
    assert 3000.0 < found["curvature_floor_m", 2.0]["max_stable_stiffness_N_per_m"] < 3600.0
    assert found["curvature_floor_m", 0.5]["max_stable_stiffness_N_per_m"] == default  # energy binds
    # every wall simulated once; those the sweep had not simulated counted
    assert len(simulated) == len(set(simulated))
    assert sensitivity["contacts_simulated"] == len(simulated) - 3 - 3 > 0
    assert found["energy_fraction", 2.0]["grid_cells_changed"] == 1  # 4000 N/m becomes stable


def test_handle_damping_is_the_joint_friction_through_the_inverse_jacobian():
    device = get_device("five-link")
    params = device.load_parameters(None)
    model = device.setup(params).model
    J = model.jacobian(np.array([0.0, 0.6, -0.2]))  # five-link-hold's start
    friction = FrictionParameters(coulomb=[0.0] * 3, viscous=[0.1, 0.2, 0.3], stribeck=[0.0] * 3)
    J_inv = np.linalg.inv(J)  # joint rates per handle velocity
    expected = (J_inv.T @ np.diag([0.1, 0.2, 0.3]) @ J_inv)[2, 2]
    assert handle_damping("five-link", friction) == pytest.approx(expected, rel=1e-9)
    assert passivity_bound(0.5, 1e-3) == pytest.approx(1000.0) and passivity_bound(0.5, 1e-3, 0.7) == 0.0


def test_the_bounds_are_named_for_the_damping_they_use():
    """The device alone: its viscous joint friction at the handle (five-link: about 0.012 N*s/m, some 24 N/m);
    device and hand: that plus the hand's damper, which is nearly all of it for the relaxed grasp's 5 N*s/m."""
    bounds = passivity_bounds("five-link", 5.0)
    b = bounds["handle_damping_N_s_per_m"]
    assert b["hand"] == 5.0 and b["total"] == pytest.approx(b["device"] + 5.0) and 0.0 < b["device"] < 0.05
    T = bounds["control_period_s"]
    assert bounds["passivity_bound_device_N_per_m"] == pytest.approx(2 * b["device"] / T)
    assert bounds["passivity_bound_device_and_hand_N_per_m"] == pytest.approx(2 * (b["device"] + 5.0) / T)
    assert bounds["passivity_bound_device_N_per_m"] < 100.0 < 10000.0 < bounds["passivity_bound_device_and_hand_N_per_m"]


@pytest.mark.slow
def test_the_boundary_at_b_0_lies_within_20_percent_of_the_passivity_bound():
    """Viscous friction only, fine encoders, a 50 kHz current loop and an undamped grasp (no filter in the loop
    at B = 0): a wall at 0.8 times Colgate and Brown's bound 2 b / T is stable, one at 1.2 times it unstable."""
    friction = FrictionParameters(coulomb=[0.0] * 3, viscous=[0.1] * 3, stribeck=[0.0] * 3)
    b = handle_damping("five-link", friction)
    bound = passivity_bound(b, 1e-3)
    case = ContactCase("five-link", 0.8 * bound, 0.0, 1.2, 3.0, 3000.0, 0.0, friction=friction,
                       encoder_counts_per_revolution=400_000, current_loop_bandwidth_hz=50_000.0)
    assert run_contact(case)["stable"]
    assert not run_contact(dataclasses.replace(case, stiffness=1.2 * bound))["stable"]


def test_z_width_command_needs_a_device_and_refuses_the_delta_options():
    result = run_cli("experiment", "z-width")
    assert result.returncode == 2 and "needs a device" in result.stderr
    result = run_cli("experiment", "z-width", "delta", "--grid", "g.npz")
    assert result.returncode == 2 and "--grid" in result.stderr
    result = run_cli("experiment", "parasitic-force", "delta")
    assert result.returncode == 2 and "takes no device" in result.stderr


@pytest.mark.slow
def test_the_passivity_controller_steadies_a_wall_too_stiff_for_the_device():
    """The five-link device with its built-in friction, filters and encoders and the relaxed grasp (b = 5 N*s/m
    at the handle): a 16 000 N/m wall, over Colgate and Brown's bound of about 10 000 N/m, oscillates and grows;
    with the passivity observer and controller between wall and controller the same contact settles."""
    case = ContactCase("five-link", 16000.0, 0.0, 1.2, 3.0, 300.0, 5.0)
    assert passivity_bound(handle_damping("five-link", FrictionParameters(viscous=[0.002] * 3)) + 5.0, 1e-3) < 16000
    plain = run_contact(case)
    assert not plain["stable"] and plain["energy_generated_J"] > 0
    assert run_contact(dataclasses.replace(case, passivity_controller=True))["stable"]


def test_the_map_figure_is_drawn_whole(tmp_path):
    from images import ink_on_border

    from hapticsim.diagrams.studies.rendering.z_width_figure import plot_z_width

    result = {"device": "five-link", "stiffness_N_per_m": [1000.0, 4000.0, 16000.0], "damping_N_s_per_m": [0.0, 2.0],
              "stable": [[True, True, False], [True, False, False]], "max_stable_stiffness_N_per_m": 4700.0,
              "handle_damping_N_s_per_m": {"device": 0.012, "hand": 5.0, "total": 5.012}, "control_period_s": 1e-3,
              "with_passivity_controller": {"max_stable_stiffness_N_per_m": 12000.0},
              "classifier_sensitivity": {"reclassified": [{"max_stable_stiffness_N_per_m": k}
                                                          for k in (4000.0, 4700.0, 4700.0, 5657.0)]}}
    path = plot_z_width(result, tmp_path)
    assert path.read_bytes()[:4] == b"\x89PNG" and not ink_on_border(path)


@pytest.mark.slow
def test_a_small_sweep_is_stable_below_the_passivity_bound_and_unstable_above_it(tmp_path):
    """`run_z_width` over two walls either side of Colgate and Brown's bound (five-link, built-in friction and
    filters, the relaxed grasp's 5 N*s/m: 2 b / T about 10 000 N/m) and one bisection between them: the soft wall
    stable, the stiff one unstable (1.6 times the bound), the boundary found between them and so below the bound
    (with the filters and quantization Abbott and Okamura's tighter bound applies), the JSON keys of the issue,
    and the map's figure."""
    settings = ZWidthSettings(stiffness_N_per_m=[1000.0, 16000.0], damping_N_s_per_m=[0.0], refine_steps=1,
                              cutoffs_hz=[], passivity_controller=False)
    result = run_z_width("five-link", settings, out_dir=tmp_path)
    b = result["handle_damping_N_s_per_m"]["total"]
    # the hand's 5 N*s/m and the device's viscous joint friction (0.002 N*m*s/rad a joint, through links of
    # about 0.1 m: of the order of 0.2 N*s/m at most)
    assert settings.hand_damping < b < settings.hand_damping + 1.0
    bound = 2 * b / result["control_period_s"]
    assert result["passivity_bound_device_and_hand_N_per_m"] == pytest.approx(bound) and 1000.0 < bound < 16000.0
    device_bound = 2 * result["handle_damping_N_s_per_m"]["device"] / result["control_period_s"]
    assert result["passivity_bound_device_N_per_m"] == pytest.approx(device_bound) and device_bound < 1000.0
    assert result["stable"] == [[True, False]] and result["grid_edge"] is False
    # one geometric bisection between 1000 and 16 000 N/m tries sqrt(1000 * 16000) = 4000 N/m
    assert result["max_stable_stiffness_N_per_m"] in (pytest.approx(1000.0), pytest.approx(4000.0))
    assert result["measured_over_device_and_hand_bound"] == pytest.approx(result["max_stable_stiffness_N_per_m"] / bound)
    assert result["measured_over_device_and_hand_bound"] < 1.0
    # the sensitivity of the largest stable K to the classifier's thresholds, from the same contacts: whatever the
    # verdicts, the one bisection's wall (4000 N/m) was simulated already
    sensitivity = result["classifier_sensitivity"]
    assert len(sensitivity["reclassified"]) == 4 and sensitivity["contacts_simulated"] == 0
    assert all(r["max_stable_stiffness_N_per_m"] in (pytest.approx(1000.0), pytest.approx(4000.0))
               for r in sensitivity["reclassified"])
    stiff = result["growth"][0][1], result["energy_generated_J"][0][1]
    assert stiff[0] > 1.0 and stiff[1] > 0  # the unstable wall's oscillation grew, fed by the wall
    for key in ("stiffness_N_per_m", "damping_N_s_per_m", "with_passivity_controller", "cutoff_sweep"):
        assert key in result
    assert result["with_passivity_controller"]["max_stable_stiffness_N_per_m"] is None  # switched off
    assert result["cutoff_sweep"]["max_stable_stiffness_N_per_m"] == []
    json.dumps(result)  # the --json output
    assert open(result["figures"]["Z-width map"], "rb").read()[:4] == b"\x89PNG"
