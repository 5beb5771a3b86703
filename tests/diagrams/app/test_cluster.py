"""--dask: a procedure calibration on a local Dask cluster equals the serial one; what is refused, and how."""

import dataclasses
import importlib.util
import multiprocessing
import sys

import numpy as np
import pytest

from tests.cli import run_cli

SHORT = ("calibrate", "delta", "--method", "procedure", "--spacing", "0.12", "--move-s", "0.2", "--hold-s", "0.1",
         "--average-s", "0.05")  # 27 vertices, 14 of them candidates: seconds, not the paper's hour


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                    reason="distributed is not installed (pip install '.[cluster]' or '.[test]')")
@pytest.mark.slow
def test_a_procedure_calibration_on_a_local_dask_cluster_equals_the_serial_one(tmp_path):
    serial = run_cli(*SHORT, "--out", tmp_path / "serial.npz")
    assert serial.returncode == 0, serial.stderr
    # The cluster lives as long as the command: its worker processes are gone when it returns.
    on_dask = run_cli(*SHORT, "--out", tmp_path / "dask.npz", "--dask", "local:2")
    assert on_dask.returncode == 0, on_dask.stderr
    assert "on the Dask cluster local:2" in on_dask.stderr
    assert not multiprocessing.active_children()
    a, b = np.load(tmp_path / "serial.npz"), np.load(tmp_path / "dask.npz")
    assert a.files == b.files
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert a["done"].all() and a["valid"].any() and np.abs(a["torques_Nm"]).max() > 0


def test_dask_without_distributed_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # an import of it fails, as when not installed
    result = run_cli(*SHORT, "--out", tmp_path / "grid.npz", "--dask", "local:2")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1] == (
        "hapticsim: error: --dask needs the optional dependency distributed: pip install 'hapticsim[cluster]'")
    assert not (tmp_path / "grid.npz").exists()


@pytest.mark.parametrize("extra, message", [
    (("--dask", "local:0"), "positive whole number"),
    (("--dask", "local:two"), "positive whole number"),
    (("--dask", "local:2", "--workers", "2"), "give one"),
])
def test_a_dask_option_that_names_no_cluster_is_refused_before_any_work(tmp_path, extra, message):
    result = run_cli(*SHORT, "--out", tmp_path / "grid.npz", *extra)
    assert result.returncode == 2 and message in result.stderr
    assert not (tmp_path / "grid.npz").exists()


def test_dask_is_refused_where_nothing_runs_on_workers(tmp_path):
    model = run_cli("calibrate", "delta", "--dask", "local:2", "--out", tmp_path / "grid.npz")
    assert model.returncode == 2 and "--method procedure" in model.stderr
    parasitic = run_cli("experiment", "parasitic-force", "--dask", "local:2", "--out", tmp_path / "p")
    assert parasitic.returncode == 2 and "delta experiments" in parasitic.stderr


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                    reason="distributed is not installed (pip install '.[cluster]' or '.[test]')")
@pytest.mark.slow
def test_a_report_sections_calibration_runs_on_the_reports_dask_cluster_and_gives_the_same_grid(tmp_path):
    from distributed import Client

    from hapticsim.diagrams.app.cluster import dask_scheduler
    from hapticsim.diagrams.app.report_sections import ReportJob, identification
    from hapticsim.diagrams.studies.delta_paper.gravity_compensation import ExperimentSettings
    from hapticsim.diagrams.studies.five_link_paper.evaluation import EvaluationSettings

    experiments = dataclasses.replace(ExperimentSettings.quick(), workers=1)
    here = identification(ReportJob(tmp_path / "here", EvaluationSettings.quick(), experiments), None)
    with dask_scheduler("local:2") as address:
        on_dask = identification(ReportJob(tmp_path / "dask", EvaluationSettings.quick(), experiments, address), None)
        with Client(address) as client:  # the tasks the scheduler has moved through their states
            transitions = client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.transition_counter)
    assert not multiprocessing.active_children()  # the local cluster's workers are gone with it
    assert transitions > 0
    assert on_dask == here
    grid = "calibration/identification-drawing-120mm.npz"
    a, b = np.load(tmp_path / "here" / grid), np.load(tmp_path / "dask" / grid)
    assert a.files == b.files and a["done"].all()
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.mark.parametrize("extra, message", [
    (("--dask", "local:0"), "positive whole number"),
    (("--dask", "somewhere", "--workers", "0"), "--workers must be at least 1"),
])
def test_a_reports_dask_option_that_names_no_cluster_is_refused_before_any_work(tmp_path, extra, message):
    result = run_cli("report", "--quick", "--out", tmp_path / "report", *extra)
    assert result.returncode == 2 and message in result.stderr
    assert not (tmp_path / "report" / "index.html").exists()


def test_a_report_on_dask_without_distributed_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    result = run_cli("report", "--quick", "--out", tmp_path / "report", "--dask", "local:2")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1] == (
        "hapticsim: error: --dask needs the optional dependency distributed: pip install 'hapticsim[cluster]'")
    assert not list((tmp_path / "report").glob("**/*.png"))
