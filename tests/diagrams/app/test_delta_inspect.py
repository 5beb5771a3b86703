"""`hapticsim inspect delta` as a user runs it."""

import json

import numpy as np
from cli import run_cli

KEYS = {"p_m", "joint_angles_rad", "end_force_N", "motor_torque_Nm", "active_jacobian", "potential_energy_J",
        "reachable", "parameters"}


def run(*args):
    return run_cli("inspect", "delta", *args)


def test_inspect_delta_json_at_home_is_a_consistent_static_balance():
    result = run("--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert set(report) == KEYS and report["reachable"] is True
    J_a = np.array(report["active_jacobian"])
    assert J_a.shape == (4, 3)
    # Eq. (11): the motor torques balance the end force through the active Jacobian.
    np.testing.assert_allclose(J_a.T @ np.array(report["motor_torque_Nm"]), report["end_force_N"], atol=1e-9)
    assert report["end_force_N"][2] > 0  # holding the platform up against gravity
    assert set(report["joint_angles_rad"]) == {"chain1", "chain2"}


def test_a_point_out_of_reach_is_an_error_unless_json():
    result = run("--p", "0,0,0.5")
    assert result.returncode == 2 and "out of" in result.stderr and "Traceback" not in result.stderr
    result = run("--p", "0,0,0.5", "--json")
    assert result.returncode == 0
    report = json.loads(result.stdout)
    assert report["reachable"] is False and report["end_force_N"] is None and report["p_m"] == [0.0, 0.0, 0.5]


def test_passive_on_takes_the_counterweight_force_off_the_motors():
    off, on = (json.loads(run("--json", "--passive", mode).stdout) for mode in ("off", "on"))
    f_n = on["parameters"]["counterweight_mass"] * on["parameters"]["g"] / on["parameters"]["leverage"]
    np.testing.assert_allclose(np.subtract(off["end_force_N"], on["end_force_N"]), [0.0, 0.0, f_n], atol=1e-12)
    J_a = np.array(on["active_jacobian"])
    np.testing.assert_allclose(J_a.T @ np.array(on["motor_torque_Nm"]), on["end_force_N"], atol=1e-9)
    assert np.linalg.norm(on["motor_torque_Nm"]) < np.linalg.norm(off["motor_torque_Nm"])
