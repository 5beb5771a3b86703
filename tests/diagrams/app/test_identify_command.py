"""`hapticsim identify`: its JSON, the parameter file it writes, and its one-line refusals."""

import dataclasses
import json

import numpy as np
import pytest
from cli import run_cli

from hapticsim.diagrams.common.grid_file import load_grid, parameter_fingerprint
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.devices.delta.statics import gravity_balance_batch
from hapticsim.diagrams.studies.identification.fit import grid_base_parameters

SPACING_M = "0.04"  # 385 valid vertices of the delta device: a model calibration of a fraction of a second


@pytest.fixture(scope="module")
def measured_grid(tmp_path_factory):
    """A model grid of a delta device whose centres of mass and platform differ from the drawing's, carrying
    the drawing's fingerprint, as a grid measured on a real device would."""
    device = get_device("delta")
    drawing = device.load_parameters()
    truth = dataclasses.replace(drawing, l_C3P1=0.12, l_C2P4=0.02, m_e=0.36).validate()
    grid = device.setup(truth).model_calibration(float(SPACING_M))
    grid.fingerprint = parameter_fingerprint(drawing)
    path = tmp_path_factory.mktemp("identify") / "measured.npz"
    grid.save(path)
    return path, truth


def test_identify_writes_the_json_and_a_parameter_file_that_reproduces_the_grid(measured_grid, tmp_path):
    path, truth = measured_grid
    out, json_path = tmp_path / "identified.yaml", tmp_path / "identified.json"
    result = run_cli("identify", "delta", path, "--out", out, "--json", json_path)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert json.loads(json_path.read_text()) == answer
    for key in ("base_parameters", "rank", "cv_rms_torque_Nm", "max_residual_Nm", "vertices_used"):
        assert key in answer
    grid = load_grid(path)
    assert answer["rank"] == len(answer["base_parameters"]) == 3 and answer["vertices_used"] == grid.valid_count
    assert answer["cv_rms_torque_Nm"] < 1e-12
    assert "[identified]" in out.read_text()
    assert run_cli("inspect", "delta", "--params", out, "--json").returncode == 0  # it loads with --params
    identified = get_device("delta").load_parameters(out)
    points = grid.vertex_positions()[grid.valid]
    _, torques, ok = gravity_balance_batch(identified, points)  # eq. (11) with the identified parameters
    assert ok.all()
    np.testing.assert_allclose(torques, grid.torques_Nm[grid.valid], rtol=0, atol=1e-9 * np.abs(torques).max())


def _one_line_error(result, words):
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and words in result.stderr, result.stderr


def test_identify_refuses_bad_input_in_one_line(measured_grid, tmp_path):
    path, _ = measured_grid
    _one_line_error(run_cli("identify", "delta", tmp_path / "missing.npz"), "no grid file")
    _one_line_error(run_cli("identify", "five-link", path), "not of the five-link device")
    other = tmp_path / "other.yaml"
    other.write_text("m_e: 0.5\n")
    _one_line_error(run_cli("identify", "delta", path, "--params", other), "calibrated with other parameters")
    grid = load_grid(path)
    single = np.zeros_like(grid.valid)
    single[tuple(np.argwhere(grid.valid)[0])] = True
    grid.valid &= single
    few = tmp_path / "few.npz"
    grid.save(few)
    _one_line_error(run_cli("identify", "delta", few), "too few vertices")
    _one_line_error(run_cli("identify", "delta", path, "--folds", "1"), "at least 2 folds")


# The device as built: each mass 20-40 % off the drawing (the built-in parameters).
AS_BUILT = {"m_1": 0.26, "m_2": 0.08, "m_3": 0.21, "m_4": 0.06, "m_5": 0.048, "m_e": 0.39, "m_aux": 0.104}
SHORT = ("--move-s", "0.5", "--hold-s", "0.3", "--average-s", "0.1")  # as the procedure tests' QUICK


@pytest.fixture(scope="module")
def as_built_grid(tmp_path_factory):
    """A 12 cm procedure grid (14 vertices, short holds) of the device as built, calibrated by a calibrator
    that knows only the drawing."""
    folder = tmp_path_factory.mktemp("as-built")
    drawing, as_built, grid = folder / "drawing.yaml", folder / "as_built.yaml", folder / "grid.npz"
    drawing.write_text("m_e: 0.30\n")  # the built-in drawing, as a file
    as_built.write_text("".join(f"{key}: {value}\n" for key, value in AS_BUILT.items()))
    result = run_cli("calibrate", "delta", "--method", "procedure", "--spacing", "0.12", "--params", drawing,
                     "--device-params", as_built, "--out", grid, *SHORT)
    assert result.returncode == 0, result.stderr
    return drawing, as_built, grid


@pytest.mark.slow
def test_identify_recovers_the_device_as_built_from_a_grid_its_drawing_calibrated(as_built_grid):
    """The base parameters of the device as built, not of the drawing the grid is recorded against.

    The drawing's are 18-25 % off. On this 14-vertex grid the identified ones come within 0.5 % (the two
    large ones) and 4.6 % (m_2*l_C3P2 - m_4*l_C2P4 + 0.05*m_5, 0.0034 kg*m: its largest torque, g times
    it, 0.033 N*m, is three times the 0.012 N*m friction band each vertex's torques lie in); on the 6 cm grid
    of 118 vertices all three within 1 % (docs/identification.md)."""
    drawing, as_built, grid = as_built_grid
    result = run_cli("identify", "delta", grid, "--params", drawing)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    device = get_device("delta")
    base = grid_base_parameters(device, device.load_parameters(drawing), load_grid(grid), passive=False)
    truth = base.values(device.setup(device.load_parameters(as_built)).gravity_parameters().values)
    assert [entry["name"] for entry in answer["base_parameters"]] == base.names()
    for base, true, tolerance in zip(answer["base_parameters"], truth, (0.02, 0.10, 0.02)):
        assert abs(base["value"] / true - 1) < tolerance, base
        assert abs(base["nominal"] / true - 1) > 0.15  # the drawing is far off: this is not finding it again
    # The grid is the drawing's: only its parameter file is accepted.
    assert run_cli("identify", "delta", grid, "--params", as_built).returncode == 2


def test_a_resume_on_another_simulated_device_is_refused_in_one_line(as_built_grid, tmp_path):
    drawing, _, grid = as_built_grid
    other = tmp_path / "other.yaml"
    other.write_text("m_e: 0.45\n")
    result = run_cli("calibrate", "delta", "--method", "procedure", "--spacing", "0.12", "--params", drawing,
                     "--device-params", other, "--out", grid, "--resume", *SHORT)
    errors = [line for line in result.stderr.splitlines() if line.startswith("hapticsim: error")]
    assert result.returncode == 2 and len(errors) == 1 and "simulated device of fingerprint" in errors[0], result.stderr
    _one_line_error(run_cli("calibrate", "delta", "--device-params", other, "--out", tmp_path / "model.npz"),
                    "--device-params applies only to --method procedure")
