"""calibrate, grid and the commands that load a grid: the warning about a grid calibrated with short times."""

import dataclasses

import pytest
from cli import run_cli

from hapticsim.diagrams.common.grid_file import load_grid
from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings

SHORT = ("--move-s", "0.5", "--hold-s", "0.3", "--average-s", "0.1")
WARNING = "hapticsim: warning:"


@pytest.fixture(scope="module")
def short_calibration(tmp_path_factory):
    """A procedure calibration of the delta device's 14 vertices at 120 mm with short times."""
    path = tmp_path_factory.mktemp("grids") / "short.npz"
    result = run_cli("calibrate", "delta", "--method", "procedure", "--spacing", "0.12", *SHORT, "--out", path)
    assert result.returncode == 0, result.stderr
    return path, result


@pytest.mark.slow
def test_calibrating_with_short_times_warns_in_one_line(short_calibration):
    _, result = short_calibration
    warnings = [line for line in result.stderr.splitlines() if line.startswith(WARNING)]
    assert len(warnings) == 1 and "move_s 0.5 s (default 2 s)" in warnings[0]


def test_grid_info_and_query_warn_about_a_grid_of_short_times(short_calibration):
    path, _ = short_calibration
    result = run_cli("grid", "info", path, "--json")
    assert result.returncode == 0 and f"{WARNING} {path} was calibrated with times far below" in result.stderr
    assert "hold_s 0.3 s (default 1 s)" in result.stderr
    assert WARNING in run_cli("grid", "query", path, "--p", "0.2,0,-0.2").stderr


def test_a_grid_of_the_default_times_is_not_warned_about(short_calibration, tmp_path):
    path, _ = short_calibration
    grid = load_grid(path)
    usual = dataclasses.replace(grid, settings={**grid.settings, **dataclasses.asdict(ProcedureSettings())})
    usual.save(tmp_path / "usual.npz")
    result = run_cli("grid", "info", tmp_path / "usual.npz")
    assert result.returncode == 0 and WARNING not in result.stderr


def test_a_scenario_compensating_with_a_grid_of_short_times_warns(short_calibration, tmp_path):
    path, _ = short_calibration
    result = run_cli("simulate", "delta-hold", "--duration", "0.05", "--out", tmp_path,
                     "--set", f"controller.gravity_grid={path}")
    assert result.returncode == 0, result.stderr
    assert f"{WARNING} {path} was calibrated with times far below" in result.stderr
    plain = run_cli("simulate", "delta-hold", "--duration", "0.05", "--out", tmp_path)
    assert WARNING not in plain.stderr
