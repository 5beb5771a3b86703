"""The sections of `hapticsim report`: independent studies, each a function of the report's directory and
settings, listed in one table (SECTIONS).

A section reads no other section's result and writes only its own files (each its own figures and its own
calibration files: out/calibration holds the compensation's grids and the identification's, under different
names; the paper-fit set has out/calibration-paper-fit), so sections can run in any order, in worker
processes (parallel_sections.py). Each returns what the page and report.json need, picklable. Adding a
section is one entry in SECTIONS and where build_report puts its result.
"""

from dataclasses import dataclass
from pathlib import Path

from hapticsim.diagrams.app.cluster import executor_at
from hapticsim.diagrams.app.report_identification import identification_table
from hapticsim.diagrams.app.report_paper_fit import paper_fit_results
from hapticsim.diagrams.app.report_rendering import rendering_section
from hapticsim.diagrams.app.report_teleoperation import teleoperation_section
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.diagrams.studies.delta_paper import gravity_compensation
from hapticsim.diagrams.studies.delta_paper import passive_optimization as passive
from hapticsim.diagrams.studies.delta_paper.grid_study import grid_study, plot_grid_study
from hapticsim.diagrams.studies.five_link_paper.evaluation import EvaluationSettings, evaluate_five_link
from hapticsim.diagrams.studies.five_link_paper.parasitic_force import run_parasitic_force


@dataclass
class ReportJob:
    """What every section is given: the report's directory, its settings, and the address of the Dask scheduler
    its calibrations run on (None: in the section's own process, or experiments.workers processes). A section
    in a worker process of its own opens its own client to that scheduler (executor_at)."""

    out: Path
    settings: EvaluationSettings
    experiments: gravity_compensation.ExperimentSettings
    dask: str | None = None


def five_link(job: ReportJob, progress) -> dict:
    """The five-link paper's evaluation and its parasitic-force experiment, with their figures."""
    evaluation = evaluate_five_link(settings=job.settings, out_dir=job.out, progress=progress)
    progress("parasitic-force experiment ...")
    parasitic = run_parasitic_force(**job.settings.parasitic_kwargs(), out_dir=job.out, progress=progress)
    return {"evaluation": evaluation, "parasitic_force": parasitic,
            "figures": {**evaluation["figures"], **parasitic.get("figures", {})}}


def delta_passive(job: ReportJob, progress) -> dict:
    """The delta device's passive compensation (NSGA-II), its figures and the workspace grid's vertex count."""
    progress("delta device: passive compensation (NSGA-II) ...")
    optimization, grid = passive.optimize_delta_with_figures(load_delta_parameters(), job.out / "delta_pareto.png",
                                                             job.out / "delta_passive.png")
    figures = {"Delta: Pareto front of the passive compensation (Fig. 5)": str(job.out / "delta_pareto.png"),
               "Delta: z force and maximum motor torque, none against passive (Fig. 6)":
                   str(job.out / "delta_passive.png")}
    return {"optimization": optimization, "vertices": grid.count, "figures": figures}


def grid_spacing(job: ReportJob, progress) -> dict:
    """The grid-spacing study of both devices, with its figures."""
    progress("grid-spacing study, delta and five-link ...")
    # The delta study from 10 mm: 5 mm alone (194 443 vertices) takes 22 s of the 25 and is far under the threshold.
    study_delta = grid_study(load_delta_parameters(), (0.01, 0.015, 0.02, 0.025, 0.03, 0.04), device="delta")
    study_five_link = grid_study(load_five_link_parameters(), device="five-link")
    plot_grid_study(study_delta, job.out / "grid_study_delta.png")
    plot_grid_study(study_five_link, job.out / "grid_study_five_link.png")
    return {"delta": study_delta, "five-link": study_five_link}


def calibrated_compensation(job: ReportJob, progress) -> dict:
    """The delta paper's calibration-based compensation: maximum torques, the operator's run, the force display
    (the calibrations in out/calibration, reused by the next run)."""
    calibration_dir = job.out / "calibration"
    with executor_at(job.dask) as executor:
        gravity = gravity_compensation.gravity_compensation_experiment(calibration_dir, job.experiments,
                                                                       progress=progress, executor=executor)
        display = gravity_compensation.force_display_experiment(calibration_dir, job.experiments,
                                                                progress=progress, executor=executor)
    return {"gravity": gravity, "display": display}


def paper_fit(job: ReportJob, progress) -> dict:
    with executor_at(job.dask) as executor:
        return paper_fit_results(job.out, progress, workers=job.experiments.workers, executor=executor)


def rendering(job: ReportJob, progress) -> str:
    return rendering_section(job.out, progress)


def teleoperation(job: ReportJob, progress) -> tuple[str, dict]:
    """The teleoperation section's (HTML, numbers)."""
    return teleoperation_section(job.out, progress)


def identification(job: ReportJob, progress) -> tuple[list, list]:
    """The gravity identification's (rows, notes)."""
    with executor_at(job.dask) as executor:
        return identification_table(job.out, job.experiments, progress, executor=executor)


# name (as progress shows it) -> section. Longest first (measured on two cores), so that worker processes
# taking them in this order finish near one another; a serial run takes them in the same order.
SECTIONS = {
    "paper-fit": paper_fit,
    "calibration-based compensation": calibrated_compensation,
    "five-link evaluation": five_link,
    "haptic rendering": rendering,
    "teleoperation": teleoperation,
    "grid-spacing study": grid_spacing,
    "gravity identification": identification,
    "delta passive compensation": delta_passive,
}
