"""`hapticsim evaluate`, `experiment parasitic-force` and `report` as a user runs them (quick settings)."""

import json
import os
import re

import pytest
from browser import image_check, needs_chromium
from cli import run_cli, run_installed
from images import ink_on_border

from hapticsim.diagrams.app.report import render_html
from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.studies.delta_paper.gravity_compensation import ExperimentSettings


def hapticsim(*args):
    result = run_cli(*args)
    assert result.returncode == 0, result.stderr
    return result


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    # End to end: the installed command, as a user runs the main job. The bound only stops a hung run: a 2-core
    # machine loaded far past its cores has taken the quick report past ten minutes.
    result = run_installed("report", "--quick", "--out", str(out), timeout=1800)
    assert result.returncode == 0, result.stderr
    assert "parasitic-force" in result.stderr and "workspace" in result.stderr  # progress was shown
    return out


@pytest.mark.slow
def test_report_page_has_the_comparison_table_and_every_figure(report_dir):
    page = (report_dir / "index.html").read_text()
    for paper_figure in ("60 x 30 x 80 cm", "14 N", "5-6 N", "70 Hz", "0.007 N", "1.5 N -&gt; 1.0 N", "0.8 N -&gt; 0.4 N",
                         "-79.98 % at f_n = 3.20 N", "20 mm: 0.097 N, 3023 vertices", "-45.43 %", "-41.96 %",
                         "-94.98 %, &lt; 0.49 N", "&lt; 0.6 N"):
        assert paper_figure in page
    images = re.findall(r'<img src="([^"]+)"', page)
    assert len(images) >= 13
    for name in images:
        assert (report_dir / name).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
@needs_chromium
def test_every_image_on_the_report_page_loads_in_headless_chromium(report_dir, tmp_path):
    """The page opened from its directory, as a user opens it: every <img> loaded (decoded, with a width), no
    script error or failed load; the same check on a page with a missing image finds it."""
    expected = len(re.findall(r"<img ", (report_dir / "index.html").read_text()))
    check = image_check(report_dir / "index.html", tmp_path / "profile")
    assert check["images"] == expected > 0 and check["broken"] == [] and check["errors"] == []
    broken = tmp_path / "broken.html"
    broken.write_text('<!DOCTYPE html><html><body><img src="missing.png"></body></html>')
    assert image_check(broken, tmp_path / "profile")["broken"] == ["missing.png"]


@pytest.mark.slow
def test_no_report_figure_is_cut_off_at_its_edge(report_dir):
    figures = sorted(report_dir.rglob("*.png"))
    assert len(figures) >= 13
    assert [path.name for path in figures if ink_on_border(path)] == []


@pytest.mark.slow
def test_report_says_which_configuration_each_force_sweep_panel_shows(report_dir):
    details = json.loads((report_dir / "report.json").read_text())["evaluation"]["details"]
    sweeps = details["force_sweep"]
    assert set(sweeps) == {"x", "y", "z"}
    page = (report_dir / "index.html").read_text()
    for axis, sweep in sweeps.items():
        # The panel's limit beside its pose, in the table with the best-point and manipulability rows.
        assert f"{axis} {sweep['static_limit_N']:.1f} N at the {sweep['pose']} (" in page
        assert sweep["q"] != details["max_manipulability_q"] and sweep["q"] != details["best_point_q"][f"+{axis}"]
    assert "not the table&#x27;s best point or maximum manipulability" in page


@pytest.mark.slow
def test_a_quick_report_says_so_at_its_top_and_in_its_json(report_dir):
    page = (report_dir / "index.html").read_text()
    banner = page.find('class="quick"')
    assert 0 < banner < page.find("<h2>") and "hapticsim report --quick" in page[banner:page.find("<h2>")]
    data = json.loads((report_dir / "report.json").read_text())
    assert data["settings"]["quick"] is True
    assert data["settings"]["evaluation"]["bandwidth_frequencies_hz"] == [10, 40, 70, 150]
    # Added beside the results, none of which moved.
    assert {"evaluation", "parasitic_force", "delta_passive", "grid_study", "gravity_compensation",
            "force_display"} < set(data)


def test_only_a_quick_report_page_has_the_banner():
    sections = ["<h2>Five-link device</h2>"]
    assert 'class="quick"' in render_html(sections, quick=True)
    assert 'class="quick"' not in render_html(sections) and "--quick" not in render_html(sections)


@pytest.mark.slow
def test_report_json_holds_the_evaluation_and_the_experiment(report_dir):
    data = json.loads((report_dir / "report.json").read_text())
    evaluation, parasitic = data["evaluation"], data["parasitic_force"]
    delta = data["delta_passive"]
    assert -100 < delta["reduction_percent"] < 0 and delta["max_torque_passive_Nm"] < delta["max_torque_none_Nm"]
    assert {"workspace_m", "workspace_volume_m3", "max_continuous_force_N", "max_manipulability_force_N",
            "bandwidth_Hz", "force_resolution_N"} <= set(evaluation)
    directions = {"+x", "-x", "+y", "-y", "+z", "-z"}
    assert set(evaluation["max_continuous_force_N"]) == directions == set(evaluation["max_manipulability_force_N"])
    assert set(evaluation["bandwidth_Hz"]) == {"x", "y", "z"}
    # The best point gives at least what the point of maximum manipulability gives, in every direction.
    for d in directions:
        assert evaluation["max_continuous_force_N"][d] >= evaluation["max_manipulability_force_N"][d] - 1e-9
    assert set(parasitic["cases"]) == {"none", "dynamics", "dynamics+coulomb"}
    for case in parasitic["cases"].values():
        assert {"peak_N", "tail_N", "ringing_N"} <= set(case)
    # Coulomb compensation lowers the tail the operator feels.
    assert parasitic["cases"]["dynamics+coulomb"]["tail_N"] < parasitic["cases"]["none"]["tail_N"]
    assert len(parasitic["cutoff_sweep"]["cutoff_Hz"]) == len(parasitic["cutoff_sweep"]["ringing_N"])
    # The sections ran in worker processes (one per core), so each calibrated in its own: no pool inside one.
    workers = 1 if (os.cpu_count() or 1) > 1 else ExperimentSettings.quick().workers
    assert data["settings"]["experiments"]["workers"] == workers
    assert data["paper_fit"]["settings"]["experiments"]["workers"] == workers


@pytest.mark.slow
def test_report_json_holds_the_calibration_based_compensation(report_dir):
    data = json.loads((report_dir / "report.json").read_text())
    for device in ("delta", "five-link"):
        study = data["grid_study"][device]
        assert {"spacing_m", "max_deviation_N", "vertices", "chosen_spacing_m"} <= set(study)
        assert study["chosen_spacing_m"] in study["spacing_m"]
    gravity = data["gravity_compensation"]
    assert set(gravity["cases"]) == {"none", "passive", "combined"}
    assert {"passive_reduction_percent", "combined_reduction_percent", "max_torque_reduction_percent"} <= set(gravity)
    z = {case: gravity["cases"][case]["max_z_force_N"] for case in gravity["cases"]}
    # Without compensation the hand carries the device's weight; the mechanism takes a share of it, and
    # the grid nearly all of the rest.
    assert z["none"] > 8.0 and z["combined"] < 0.2 * z["passive"] < z["passive"] < z["none"]
    assert gravity["max_torque_reduction_percent"] < 0
    display = data["force_display"]
    assert display["desired_N"] == 6.0 and set(display["max_deviation_N"]) == {"x", "y", "z"}
    assert max(display["max_deviation_N"].values()) < 0.6


def test_delta_experiment_input_errors_are_one_line(tmp_path):
    for args, message in ((["force-display", "--workers", "0"], "--workers"),
                          (["force-display", "--grid", str(tmp_path / "missing.npz")], "no grid file"),
                          (["parasitic-force", "--grid", "x.npz"], "delta experiments")):
        result = run_cli("experiment", *args)
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


@pytest.mark.slow
def test_evaluate_json_has_exactly_the_documented_keys(tmp_path):
    path = tmp_path / "e.json"
    hapticsim("evaluate", "five-link", "--quick", "--out", str(tmp_path), "--json", str(path))
    data = json.loads(path.read_text())
    assert {"workspace_m", "workspace_volume_m3", "max_continuous_force_N", "max_manipulability_force_N",
            "bandwidth_Hz", "force_resolution_N"} <= set(data)
    assert len(data["workspace_m"]) == 3 and all(0.1 < e < 2.0 for e in data["workspace_m"])


def test_bad_parameter_file_stops_evaluate_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("M_A: 1.0\n")
    result = run_cli("evaluate", "five-link", "--params", str(bad))
    assert result.returncode == 2 and "M_A" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.slow
def test_report_identifies_the_device_from_a_calibration_by_its_drawing(report_dir):
    """The built-in device calibrated by a calibrator that knows only its drawing (DRAWING_ERRORS): the identified
    base parameters are the device's, within the joint friction's band of held-out error (0.01 N*m Coulomb per
    joint plus half a DAC step: tests/diagrams/studies/identification/test_procedure_identification.py), and
    the two the drawing gets wrong (by 6 % and 12 %) come back within 2 %."""
    page = (report_dir / "index.html").read_text()
    assert "gravity identified from a calibration" in page and "calibrated by the drawing" in page
    results = json.loads((report_dir / "identification.json").read_text())
    assert len(results) == 1
    (result,) = results.values()
    assert result["rank"] == len(result["base_parameters"]) == 3 and not result["passive_compensation"]
    assert 0 < result["cv_rms_torque_Nm"] < 0.012
    for entry in result["base_parameters"]:
        assert abs(entry["error_percent"]) < 2.0, entry
    wrong = [entry for entry in result["base_parameters"] if abs(entry["nominal"] / entry["true"] - 1) > 0.05]
    assert len(wrong) == 2


@pytest.mark.slow
def test_report_sets_the_paper_fit_column_beside_its_own(report_dir):
    """The papers' tables gain a paper-fit column (the same figures with --params paper-fit, quick settings);
    the figures the fit cannot reach are said why on the page, and report.json holds the column's results."""
    page = (report_dir / "index.html").read_text()
    assert page.count("<th>paper-fit</th>") == 3
    assert "driven differentially" in page or "differential drive" in page
    assert "0.32 kg g / 2 = 1.57 N" in page and "not recomputed" in page
    data = json.loads((report_dir / "report.json").read_text())
    fitted = data["paper_fit"]
    # The other reading of the best point: one point's force in every direction, at most each direction's best.
    for evaluation in (data["evaluation"], fitted["evaluation"]):
        assert 0 < evaluation["max_uniform_force_N"] <= min(evaluation["max_continuous_force_N"].values()) + 1e-9
    assert "in every direction at one point" in page
    assert fitted["settings"] == fitted["settings"] | {"quick": True, "parameters": "paper-fit"}
    # The prototype's counterweight at leverage 2 (eq. (12)): the paper-fit set leaves the mechanism as printed.
    f_n = DELTA["counterweight_kg"].value * 9.81 / 2
    assert fitted["gravity_compensation"]["max_torques"]["passive_force_N"] == pytest.approx(f_n)
    # The fit moves the delta's passive optimum to the paper's (Fig. 5), within 15 %.
    paper = DELTA["passive_f_n_N"].value
    assert abs(fitted["delta_passive"]["chosen"]["f_n_N"] - paper) <= 0.15 * paper


def test_a_bandwidth_beyond_the_measured_frequencies_reads_as_above_the_highest():
    # bandwidth.py gives nan where the gain never falls to -3 dB within the frequencies measured.
    from hapticsim.diagrams.app.report import _bandwidths

    gain = {"frequency_Hz": [10.0, 40.0, 70.0, 150.0], "gain": [1.0, 1.2, 1.3, 0.9]}
    evaluation = {"bandwidth_Hz": {"x": float("nan"), "y": 69.93, "z": float("nan")},
                  "details": {"bandwidth_gain": {"x": gain, "y": gain, "z": gain}}}
    assert _bandwidths(evaluation) == "x > 150 Hz, y 69.9 Hz, z > 150 Hz"


@pytest.mark.slow
def test_report_json_holds_the_teleoperation_checks(report_dir):
    """The teleoperation section: position-force's analytic boundary shrinks as the wall stiffens; past it the
    passivity controller keeps the loop stable; the wave channel's energy is never negative at 200 ms."""
    data = json.loads((report_dir / "report.json").read_text())["teleoperation"]
    boundary = data["position_force_boundary_ms"]
    finite = [boundary[k] for k in ("5000", "10000", "30000")]
    assert finite[0] > finite[1] > finite[2] > 0
    passivity = data["passivity"]
    assert not passivity["without_controller"]["stable"] and passivity["with_controller"]["stable"]
    assert passivity["with_controller"]["observed_energy_min_J"] >= -1e-3
    tracking = passivity["tracking"]  # where both are stable, what the controller costs
    assert tracking["with_controller"]["observed_energy_min_J"] >= -1e-3 and not tracking["with_controller"]["fault"]
    assert data["wave_variables"]["stable"] and data["wave_variables"]["channel_energy_min_J"] >= -1e-9
    assert "Teleoperation" in (report_dir / "index.html").read_text()
