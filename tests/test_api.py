"""The public API: `import hapticsim` names the library's entry points, resolved on first use."""

import dataclasses
import importlib
import re
import subprocess
import sys
import textwrap
from importlib.metadata import version

import numpy as np
import pytest

import hapticsim
from hapticsim.diagrams import devices
from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.rendering import environment
from hapticsim.diagrams.scenarios import scenario
from hapticsim.diagrams.simulation import run
from hapticsim.diagrams.studies.delta_paper.identified_compensation import DRAWING_ERRORS

PNG = b"\x89PNG\r\n\x1a\n"


def test_version_is_the_distributions():
    assert hapticsim.__version__ == version("hapticsim")


def test_names_are_the_library_objects():
    assert hapticsim.devices is devices
    assert hapticsim.build_diagram is run.build_scenario
    assert hapticsim.simulate is run.simulate
    assert hapticsim.summarize is run.summarize
    assert hapticsim.SimulationLog is run.SimulationLog
    assert hapticsim.SimulationInterrupted is run.SimulationInterrupted
    assert hapticsim.load_scenario is scenario.load_scenario
    assert hapticsim.builtin_scenario_names is scenario.builtin_scenario_names
    assert hapticsim.Scenario is scenario.Scenario
    assert hapticsim.ControllerConfig is ControllerConfig
    assert (hapticsim.Wall, hapticsim.Spring, hapticsim.Sphere, hapticsim.Field) == (
        environment.Wall, environment.Spring, environment.Sphere, environment.Field)
    assert hapticsim.studies is importlib.import_module("hapticsim.studies")


def test_every_listed_name_resolves_and_is_listed_by_dir():
    for name in hapticsim.__all__:
        assert getattr(hapticsim, name) is not None
        assert name in dir(hapticsim)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'simulation_log'"):
        hapticsim.simulation_log  # noqa: B018


def test_import_is_light():
    # The command line and worker processes import hapticsim.<subpackage>, which runs the package's
    # __init__ first: it must not load the simulation stack.
    code = "import sys, hapticsim; print('pydrake' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_docstring_example_runs():
    # The indented block of the module docstring, as written there.
    example = textwrap.dedent(re.search(r"\n((?:    .+\n)(?:    .*\n|\n)*)", hapticsim.__doc__).group(1))
    namespace = {}
    exec(example, namespace)
    assert namespace["log"].time[-1] == pytest.approx(0.5)
    assert "digraph" in namespace["built"].diagram.GetGraphvizString()


def test_studies_names_every_entry_point_it_documents():
    studies = hapticsim.studies
    assert sorted(studies.__all__) == sorted(set(studies.__all__))
    for name in studies.__all__:
        assert callable(getattr(studies, name)), name
        assert name in studies.__doc__, f"{name} is not in the studies docstring"


# ------------------------------------------------------------------------------ a scenario's environment


def _rendered(environment_, duration=1.0):
    """The five-link-wall scenario (a hand moves the handle about its start) with environment_: the
    handle's start, its measured positions (N, 3) and the desired force (N, 3)."""
    name, wall = hapticsim.load_scenario("five-link-wall")
    log = hapticsim.simulate(name, dataclasses.replace(wall, environment=environment_), duration=duration)
    return log.signals["handle_position"][0], log.signals["handle_measured"], log.signals["desired_force"], log


def test_wall_pushes_out_in_proportion_to_the_penetration():
    wall = hapticsim.Wall(point=[0.0, 0.0, -0.01], stiffness=400.0)
    start, p, force, _ = _rendered(wall)
    depth = np.maximum(start[2] + wall.point[2] - p[:, 2], 0.0)
    assert depth.max() > 1e-3  # the hand pressed into it
    np.testing.assert_allclose(force[:, 2], wall.stiffness * depth, atol=1e-9)
    np.testing.assert_allclose(force[:, :2], 0.0, atol=1e-9)


def test_spring_pulls_towards_its_anchor():
    spring = hapticsim.Spring(stiffness=100.0)
    start, p, force, _ = _rendered(spring)
    assert np.abs(force).max() > 0.5
    np.testing.assert_allclose(force, -spring.stiffness * (p - start), atol=1e-9)


def test_sphere_pushes_out_by_the_depth_below_its_surface():
    sphere = hapticsim.Sphere(centre=[0.0, 0.0, -0.035], radius=0.03, stiffness=400.0)
    start, p, force, _ = _rendered(sphere)
    depth = sphere.radius - np.linalg.norm(p - (start + np.array(sphere.centre)), axis=1)
    assert depth.max() > 1e-3
    np.testing.assert_allclose(np.linalg.norm(force, axis=1), sphere.stiffness * np.maximum(depth, 0.0), atol=2e-3)
    assert not force[depth < -1e-3].any()  # nothing outside it


def test_field_resists_the_motion():
    field = hapticsim.Field(damping=5.0)
    _, _, force, log = _rendered(field)
    velocity = log.signals["handle_velocity"]
    assert np.abs(force).max() > 0.05
    assert np.sum(force * velocity) * (log.time[1] - log.time[0]) < 0.0  # it takes energy out


# ------------------------------------------------------------------------------ studies, on quick settings


def _png(path) -> bool:
    with open(path, "rb") as f:
        return f.read(8) == PNG


@pytest.fixture(scope="module")
def delta():
    device = hapticsim.devices.get_device("delta")
    return device, device.load_parameters()


@pytest.mark.slow
def test_evaluate_five_link_reports_the_indices_and_their_figures(tmp_path):
    settings = hapticsim.studies.FiveLinkEvaluationSettings(
        workspace_samples=2_000, force_samples=200, sweep_levels=2, bandwidth_frequencies_hz=[10, 70],
        resolution_levels=40)
    full, quick = hapticsim.studies.FiveLinkEvaluationSettings(), hapticsim.studies.FiveLinkEvaluationSettings.quick()
    assert quick.workspace_samples < full.workspace_samples
    evaluation = hapticsim.studies.evaluate_five_link(None, settings, out_dir=tmp_path)
    assert set(evaluation["bandwidth_Hz"]) == {"x", "y", "z"}
    assert len(evaluation["workspace_m"]) == 3 and evaluation["workspace_volume_m3"] > 0
    assert evaluation["force_resolution_N"] > 0
    assert len(evaluation["figures"]) == 4 and all(_png(path) for path in evaluation["figures"].values())


def test_run_parasitic_force_reports_each_case(tmp_path):
    result = hapticsim.studies.run_parasitic_force(cases=("none",), cutoffs_hz=(), duration=0.3, out_dir=tmp_path)
    assert set(result["cases"]) == {"none"}
    assert {"peak_N", "tail_N", "ringing_N"} <= set(result["cases"]["none"])
    assert result["figures"] and all(_png(path) for path in result["figures"].values())


def test_delta_workspace_grid_holds_reachable_vertices(delta):
    _, params = delta
    grid = hapticsim.studies.delta_workspace_grid(params, 0.04)
    assert grid.count > 10 and grid.points.shape == (grid.count, 3)
    assert hapticsim.studies.delta_workspace_grid(params, 0.03).count > grid.count


@pytest.fixture(scope="module")
def passive(delta):
    _, params = delta
    grid = hapticsim.studies.delta_workspace_grid(params, 0.04)
    return grid, hapticsim.studies.optimize_passive(params, grid, population=10, generations=5)


def test_optimize_passive_reduces_the_largest_torque(passive):
    _, result = passive
    assert result["chosen"]["f_n_N"] > 0 and result["pareto"]
    assert result["max_torque_passive_Nm"] < result["max_torque_none_Nm"]
    assert result["reduction_percent"] < 0


def test_plot_pareto_writes_a_png(passive, tmp_path):
    hapticsim.studies.plot_pareto(passive[1], tmp_path / "pareto.png")
    assert _png(tmp_path / "pareto.png")


def test_plot_passive_comparison_writes_a_png(delta, passive, tmp_path):
    grid, result = passive
    hapticsim.studies.plot_passive_comparison(delta[1], grid, result["chosen"]["f_n_N"], tmp_path / "passive.png")
    assert _png(tmp_path / "passive.png")


@pytest.fixture(scope="module")
def grid_study(delta):
    return hapticsim.studies.grid_study(delta[1], (0.03, 0.04), device="delta")


def test_grid_study_reports_each_spacing(grid_study):
    assert grid_study["spacing_m"] == [0.03, 0.04]
    assert len(grid_study["max_deviation_N"]) == len(grid_study["vertices"]) == 2
    assert grid_study["vertices"][0] > grid_study["vertices"][1]
    assert "chosen_spacing_m" in grid_study


def test_plot_grid_study_writes_a_png(grid_study, tmp_path):
    hapticsim.studies.plot_grid_study(grid_study, tmp_path / "grid_study.png")
    assert _png(tmp_path / "grid_study.png")


@pytest.fixture(scope="module")
def compensation(tmp_path_factory):
    """The calibration-based compensation on its quick settings, shortened: a grid, the manipulation and
    the force display."""
    studies, out = hapticsim.studies, tmp_path_factory.mktemp("compensation")
    settings = studies.GravityCompensationSettings.quick()
    settings.manipulation_s, settings.display_duration_s, settings.workers = 1.5, 0.6, 1
    grid = studies.combined_grid(out, settings)
    return out, settings, grid, studies.manipulation(grid, settings), studies.force_display(grid, settings)


def test_gravity_compensation_settings_quick_is_shorter():
    quick, full = hapticsim.studies.GravityCompensationSettings.quick(), hapticsim.studies.GravityCompensationSettings()
    assert quick.manipulation_s < full.manipulation_s


@pytest.mark.slow
def test_combined_grid_is_calibrated_into_out_and_reused(compensation):
    out, settings, grid, _, _ = compensation
    assert grid.parent == out and grid.suffix == ".npz" and grid.exists()
    with np.load(grid) as first:
        written = {key: first[key] for key in first.files}
    assert hapticsim.studies.combined_grid(out, settings) == grid  # resumed: nothing left to calibrate
    with np.load(grid) as again:
        assert set(again.files) == set(written)
        for key in written:
            np.testing.assert_array_equal(again[key], written[key])


@pytest.mark.slow
def test_manipulation_compensation_reduces_the_hands_force(compensation):
    moved = compensation[3]
    cases = moved["cases"]
    assert set(cases) == {"none", "passive", "combined"}
    assert cases["combined"]["max_z_force_N"] < cases["none"]["max_z_force_N"]
    assert moved["combined_reduction_percent"] < 0


def test_force_display_reports_each_axis(compensation):
    shown = compensation[4]
    assert set(shown["max_deviation_N"]) == {"z", "x", "y"}
    assert all(value >= 0 for value in shown["max_deviation_N"].values())


def test_plot_manipulation_and_plot_force_display_write_pngs(compensation, tmp_path):
    _, _, _, moved, shown = compensation
    assert _png(hapticsim.studies.plot_manipulation(moved, tmp_path / "manipulation.png"))
    assert _png(hapticsim.studies.plot_force_display(shown, tmp_path / "force_display.png"))


def test_delta_drawing_gets_the_drawings_masses_wrong(delta):
    _, truth = delta
    drawing = hapticsim.studies.delta_drawing(truth)
    assert DRAWING_ERRORS
    for name, error in DRAWING_ERRORS.items():
        assert getattr(drawing, name) == pytest.approx(getattr(truth, name) + error)
    assert drawing.total_mass() < truth.total_mass()


@pytest.fixture(scope="module")
def identified(delta):
    """A model calibration of the device at 40 mm, recorded against its drawing, and its identification."""
    device, truth = delta
    drawing = hapticsim.studies.delta_drawing(truth)
    grid = device.setup(truth).model_calibration(0.04)
    grid.fingerprint = device.parameter_fingerprint(drawing)
    return device, drawing, grid, hapticsim.studies.identify(device, drawing, grid, passive=False)


def test_grid_measurements_are_the_valid_vertices(identified):
    grid = identified[2]
    positions, torques = hapticsim.studies.grid_measurements(grid)
    assert positions.shape == (grid.valid_count, 3) and torques.shape[0] == grid.valid_count


def test_identify_finds_the_true_gravity_from_a_noiseless_grid(identified):
    result = identified[3]
    assert result.base.rank == len(result.values) == 3
    assert result.vertices_used == identified[2].valid_count
    assert result.max_residual_Nm < 1e-6 < np.abs(result.values - result.nominal).max()


def test_predict_gives_the_grids_torques(identified):
    device, drawing, grid, result = identified
    positions, torques = hapticsim.studies.grid_measurements(grid)
    predicted = hapticsim.studies.predict(device, drawing, result, positions)
    assert predicted.shape == torques.shape
    np.testing.assert_allclose(predicted, torques, atol=1e-6)


@pytest.fixture(scope="module")
def vertex_curve(identified):
    device, drawing, grid, _ = identified
    return hapticsim.studies.vertex_count_curve(device, drawing, grid, (3, 6, 20), draws=2)


def test_vertex_count_curve_reports_each_count(vertex_curve):
    assert [row["vertices"] for row in vertex_curve["curve"]] == [3, 6, 20]
    assert vertex_curve["full_rms_torque_Nm"] < 1e-6
    assert vertex_curve["vertices_needed"] in (3, 6, 20, None)


def test_plot_vertex_count_writes_a_png(vertex_curve, tmp_path):
    assert _png(hapticsim.studies.plot_vertex_count(vertex_curve, tmp_path / "vertex_count.png"))


def test_start_device_binds_the_scenarios_device_to_its_parameters_and_start():
    """The setup of five-link-hold: its start is the scenario's initial_q, its handle there is what its
    kinematics give at the start's motor angles, and its force map is the Jacobian's transpose: a force F
    at the handle needs tau = T F, whose power tau . theta_dot equals F . v for a small motion (J v)."""
    name, scenario = hapticsim.load_scenario("five-link-hold")
    setup = hapticsim.start_device(name, scenario)
    np.testing.assert_allclose(setup.configuration, scenario.initial_q)
    theta = setup.initial_motor_angles
    np.testing.assert_allclose(setup.handle_position(theta), setup.initial_handle_position, atol=1e-12)
    dtheta, F = np.array([1e-7, -2e-7, 1.5e-7]), np.array([1.0, -2.0, 0.5])
    v = setup.handle_position(theta + dtheta) - setup.handle_position(theta)
    assert setup.force_map(theta) @ F @ dtheta == pytest.approx(F @ v, rel=1e-4)
    with pytest.raises(ValueError, match="scenario five-link-hold: initial_q outside the joint limits"):
        hapticsim.start_device(name, dataclasses.replace(scenario, initial_q=[0.0, 3.0, 0.0]))
