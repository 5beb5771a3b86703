"""`hapticsim inspect five-link --json` and `hapticsim params five-link`, as a user runs them."""

import json

import numpy as np
from cli import run_cli

from hapticsim.diagrams.devices.five_link import analytic

SYMBOLS = {
    "L1", "L2", "L3", "L_ac", "L_bc", "L_cc", "L_dc", "L_ec", "d",
    "M_G", "M_Ar", "M_A", "M_B", "M_BC", "M_Cr", "M_C", "M_BD", "M_Dr", "M_D", "M_E", "g",
} | {f"I_{axis}{link}" for axis in ("xx", "yy", "zz") for link in "ABCDE"}


def hapticsim(*args):
    result = run_cli(*args)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_inspect_json_has_exactly_the_documented_keys_and_the_physics(five_link_params):
    report = json.loads(hapticsim("inspect", "five-link", "--q", "0.3,0.6,-0.2", "--json"))
    assert set(report) == {"q", "handle_position_m", "jacobian", "gravity_torque_Nm", "mass_matrix",
                           "rotor_inertia_reflected", "parameters"}
    p, q = five_link_params, np.array([0.3, 0.6, -0.2])
    assert report["q"] == q.tolist()
    np.testing.assert_allclose(report["handle_position_m"], analytic.handle_position(p, q), atol=1e-12)
    # theta1 = 0 points along +y: at theta1 = 0.3 the handle has swung to -x.
    assert report["handle_position_m"][0] < 0 < report["handle_position_m"][1]
    np.testing.assert_allclose(report["jacobian"], analytic.jacobian(p, q), atol=1e-12)
    np.testing.assert_allclose(report["gravity_torque_Nm"], analytic.gravity_torque(p, q), atol=1e-12)
    np.testing.assert_allclose(report["mass_matrix"], analytic.mass_matrix(p, q), atol=1e-12)
    np.testing.assert_allclose(report["rotor_inertia_reflected"],
                               np.asarray(p.G) ** 2 * np.asarray(p.rotor_inertia))
    assert SYMBOLS <= set(report["parameters"])
    assert report["parameters"]["M_A"] == p.M_G + p.M_Ar


def test_inspect_table_is_readable():
    out = hapticsim("inspect", "five-link", "--q", "0.3,0.6,-0.2")
    assert "handle position (m)" in out and "gravity torque N (N*m)" in out


def test_params_prints_a_loadable_file(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(hapticsim("params", "five-link").replace("M_G: 0.12", "M_G: 0.30"))
    report = json.loads(hapticsim("inspect", "five-link", "--params", str(path), "--json"))
    assert report["parameters"]["M_G"] == 0.30
