"""Model calibration grids and their files: faithful to the statics, round-tripped, and refused when wrong."""

import dataclasses
import json

import numpy as np
import pytest
from cli import run_cli

from hapticsim.diagrams.common.grid_file import load_grid, parameter_fingerprint
from hapticsim.diagrams.devices.delta import statics
from hapticsim.diagrams.devices.delta.calibration import calibrate_delta_by_model
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.calibration import calibrate_five_link_by_model
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.systems.compensation.grid_interpolation import GridInterpolator


@pytest.fixture(scope="module")
def delta_grid():
    return calibrate_delta_by_model(load_delta_parameters(), 0.03)


def test_delta_model_grid_holds_the_statics_at_its_vertices(delta_grid):
    params = load_delta_parameters()
    points = delta_grid.vertex_positions()[delta_grid.valid]
    for p, F, M in list(zip(points, delta_grid.forces_N[delta_grid.valid], delta_grid.torques_Nm[delta_grid.valid]))[::50]:
        balance = statics.gravity_balance(params, p)
        np.testing.assert_allclose(F, balance.F_e, atol=1e-9)
        np.testing.assert_allclose(M, balance.M_a, atol=1e-9)
    # Interpolating the grid at a vertex gives it back exactly.
    grid = GridInterpolator(delta_grid.origin_m, delta_grid.spacing_m, delta_grid.forces_N, delta_grid.valid)
    np.testing.assert_allclose(grid(points[7]), delta_grid.forces_N[delta_grid.valid][7], atol=1e-12)


def test_five_link_model_grid_forces_hold_the_gravity_torque():
    params = load_five_link_parameters()
    grid = calibrate_five_link_by_model(params, 0.05)
    from hapticsim.diagrams.devices.five_link.kinematics import five_link_inverse_kinematics

    for p, F, N in list(zip(grid.vertex_positions()[grid.valid], grid.forces_N[grid.valid], grid.torques_Nm[grid.valid]))[::20]:
        theta = five_link_inverse_kinematics(params, p)
        np.testing.assert_allclose(analytic.jacobian(params, theta).T @ F, N, atol=1e-9)  # J^T F = N


def test_a_grid_file_round_trips(delta_grid, tmp_path):
    path = delta_grid.save(tmp_path / "g.npz")
    loaded = load_grid(path, device="delta", fingerprint=parameter_fingerprint(load_delta_parameters()))
    for field in ("valid", "forces_N", "torques_Nm", "done", "origin_m"):
        np.testing.assert_array_equal(getattr(loaded, field), getattr(delta_grid, field))
    assert loaded.method == "model" and loaded.spacing_m == delta_grid.spacing_m


def test_wrong_truncated_or_foreign_files_are_refused(delta_grid, tmp_path):
    path = delta_grid.save(tmp_path / "g.npz")
    with pytest.raises(ValueError, match="five-link"):
        load_grid(path, device="five-link")
    other = dataclasses.replace(load_delta_parameters(), m_e=0.5)
    with pytest.raises(ValueError, match="other parameters"):
        load_grid(path, fingerprint=parameter_fingerprint(other))
    truncated = tmp_path / "t.npz"
    truncated.write_bytes(path.read_bytes()[:2000])
    with pytest.raises(ValueError, match="truncated or corrupted"):
        load_grid(truncated)
    foreign = tmp_path / "f.npz"
    np.savez(foreign, x=np.zeros(3))
    with pytest.raises(ValueError, match="truncated or corrupted|not a hapticsim"):
        load_grid(foreign)


def test_grid_cli_info_and_query(tmp_path):
    path = tmp_path / "d.npz"
    assert run_cli("calibrate", "delta", "--spacing", "0.03", "--out", str(path)).returncode == 0
    info = json.loads(run_cli("grid", "info", str(path), "--json").stdout)
    assert {"device", "origin_m", "spacing_m", "shape", "valid_count", "method"} <= set(info)
    assert info["device"] == "delta" and info["spacing_m"] == 0.03
    home = [0.28, 0.0, -0.14]
    answer = json.loads(run_cli("grid", "query", str(path), "--p", ",".join(map(str, home)),
                                        "--json").stdout)
    assert {"force_N", "weights", "valid_vertices"} <= set(answer)
    assert sum(answer["weights"]) == pytest.approx(1.0)
    # Interpolated, not exact: within a few per cent of the statics at a point between vertices.
    exact = statics.gravity_balance(load_delta_parameters(), np.array(home)).F_e
    assert np.linalg.norm(np.subtract(answer["force_N"], exact)) < 0.05 * np.linalg.norm(exact)
    for flags, message in ((["--method", "procedure", "--workers", "0"], "workers"),
                           (["--method", "model", "--resume"], "--resume applies only to --method procedure"),
                           (["--spacing", "-0.02"], "--spacing")):
        result = run_cli("calibrate", "delta", *flags, "--out", str(tmp_path / "x.npz"))
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_grid_study_error_shrinks_with_the_spacing_and_picks_the_coarsest_passing_one(tmp_path):
    path = tmp_path / "study.json"
    result = run_cli("grid-study", "delta", "--spacings", "0.02,0.03,0.04", "--json", str(path),
                             "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    study = json.loads(path.read_text())
    assert {"spacing_m", "max_deviation_N", "vertices", "chosen_spacing_m"} <= set(study)
    deviation, vertices = study["max_deviation_N"], study["vertices"]
    assert deviation[0] < deviation[1] < deviation[2]  # finer grids interpolate better ...
    assert vertices[0] > vertices[1] > vertices[2]  # ... with more vertices
    passing = [s for s, d in zip(study["spacing_m"], deviation) if d < study["threshold_N"]]
    assert study["chosen_spacing_m"] == (max(passing) if passing else None)
