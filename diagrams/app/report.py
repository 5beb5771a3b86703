"""`hapticsim report`: the built-in devices evaluated as their papers do, in one HTML page.

Runs the five-link evaluation (workspace, maximum force, bandwidth, resolution), the parasitic-force
experiment and the delta device's passive-compensation optimization, and writes DIR/index.html with
every figure and tables of hapticsim's figures beside the papers', plus DIR/report.json with all the
numbers. The sections (report_sections.py) are independent and run in worker processes at once
(parallel_sections.py); this module puts their results on the page.
"""

import dataclasses
import html
import math
from contextlib import nullcontext
from pathlib import Path

from hapticsim.diagrams.app.cluster import dask_scheduler
from hapticsim.diagrams.app.parallel_sections import default_workers, run_jobs
from hapticsim.diagrams.app.progress import Progress
from hapticsim.diagrams.app.report_paper_fit import (
    delta_notes,
    five_link_notes,
    passive_share_note,
    with_paper_fit_column,
)
from hapticsim.diagrams.app.report_sections import SECTIONS, ReportJob
from hapticsim.diagrams.common.files import write_atomically, write_json
from hapticsim.diagrams.common.reference import DELTA, DELTA_TITLE, FIVE_LINK, FIVE_LINK_TITLE
from hapticsim.diagrams.studies.delta_paper import gravity_compensation
from hapticsim.diagrams.studies.five_link_paper.evaluation import REPORT_NOTES, EvaluationSettings


def _fmt(value, digits=3):
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def _sweep_limits(sweeps: dict) -> str:
    """'x 5.1 N at the measurement pose (0, 0.6, -0.3); ...': each Fig. 6 panel's static limit and pose."""
    return "; ".join(f"{axis} {sweep['static_limit_N']:.1f} N at the {sweep['pose']} ("
                     + ", ".join(f"{t:.2g}" for t in sweep["q"]) + " rad)" for axis, sweep in sweeps.items())


def _bandwidths(evaluation: dict) -> str:
    """Per axis, the -3 dB frequency, or "> F Hz" where the gain never fell that low up to the highest F measured
    (bandwidth.py gives nan there)."""
    gains = evaluation["details"].get("bandwidth_gain", {})
    parts = []
    for axis, hz in evaluation["bandwidth_Hz"].items():
        if hz is not None and math.isnan(hz):
            measured = gains.get(axis, {}).get("frequency_Hz", [])
            parts.append(f"{axis} > {max(measured):g} Hz" if measured else f"{axis} n/a")
        else:
            parts.append(f"{axis} {_fmt(hz)} Hz")
    return ", ".join(parts)


def comparison_rows(evaluation: dict, parasitic: dict) -> list[tuple]:
    """(quantity, paper, hapticsim, how it was obtained, the reference.FIVE_LINK keys of its paper cell)."""
    ext = evaluation["workspace_m"]
    best = evaluation["max_continuous_force_N"]
    manip = evaluation["max_manipulability_force_N"]
    cases = parasitic["cases"]
    paper = {key: figure.printed for key, figure in FIVE_LINK.items()}
    return [
        ("Workspace (x, y, z)", paper["workspace_m"],
         " x ".join(f"{100 * e:.0f}" for e in ext) + f" cm ({evaluation['workspace_volume_m3'] * 1e3:.0f} L)",
         "reachable points within the joint limits and the singularity margin", ("workspace_m",)),
        ("Maximum continuous force, best point", paper["max_continuous_force_N"],
         f"{max(best.values()):.1f} N (" + ", ".join(f"{k} {v:.1f}" for k, v in best.items()) + ")",
         "largest force per direction anywhere in the workspace, 5 A per channel, gravity compensated",
         ("max_continuous_force_N",)),
        ("Maximum continuous force in every direction at one point", paper["max_continuous_force_N"],
         f"{evaluation['max_uniform_force_N']:.1f} N",
         "the other reading of the paper's best point: the configuration whose weakest of +-x, +-y, +-z is strongest",
         ("max_continuous_force_N",)),
        ("Maximum force at maximum manipulability", paper["max_manipulability_force_N"],
         f"{min(manip.values()):.1f}-{max(manip.values()):.1f} N (" + ", ".join(f"{k} {v:.1f}" for k, v in manip.items()) + ")",
         "at the configuration of largest |det J|", ("max_manipulability_force_N",)),
        ("Force sweep beyond saturation (Fig. 6 panels)", "x stays at its maximum; y, z fall beyond it",
         _sweep_limits(evaluation["details"]["force_sweep"]),
         "clamped handle, commanded force swept to twice the static limit at two fixed poses, neither of the rows above",
         ()),
        ("Force bandwidth (-3 dB)", paper["bandwidth_Hz"], _bandwidths(evaluation),
         "stepped sine on the clamped handle through the whole chain", ("bandwidth_Hz",)),
        ("Force resolution", paper["force_resolution_N"], f"{_fmt(evaluation['force_resolution_N'])} N",
         "smallest command step giving a distinguishable measured step (12-bit DAC)", ("force_resolution_N",)),
        ("Parasitic force peak: none -> dynamics",
         f"{paper['parasitic_peak_none_N']} -> {paper['parasitic_peak_dynamics_N']}",
         f"{cases['none']['peak_N']:.2f} N -> {cases['dynamics']['peak_N']:.2f} N",
         "linear stage dragging the handle along x, zero force commanded",
         ("parasitic_peak_none_N", "parasitic_peak_dynamics_N")),
        ("Parasitic tail: none -> dynamics + Coulomb",
         f"{paper['parasitic_tail_none_N']} -> {paper['parasitic_tail_dynamics_coulomb_N']}",
         f"{cases['none']['tail_N']:.2f} N -> {cases['dynamics+coulomb']['tail_N']:.2f} N",
         "mean |F_x| at constant stage speed", ("parasitic_tail_none_N", "parasitic_tail_dynamics_coulomb_N")),
        ("Ringing with friction compensation", paper["parasitic_ringing_dynamics_coulomb"],
         f"{cases['dynamics+coulomb']['ringing_N']:.3f} N (none: {cases['none']['ringing_N']:.3f} N)",
         "oscillation of F_x about its mean in the tail", ("parasitic_ringing_dynamics_coulomb",)),
    ]


def delta_passive_rows(result: dict) -> list[tuple]:
    """(quantity, paper, hapticsim, how, reference.DELTA keys) for the delta device's passive compensation."""
    chosen = result["chosen"]
    paper = {key: figure.printed for key, figure in DELTA.items()}
    return [
        ("Reduction of the global maximum motor torque",
         f"{paper['passive_torque_reduction_percent']} at f_n = {paper['passive_f_n_N']} (simulation)",
         f"{result['reduction_percent']:+.2f} % at f_n = {chosen['f_n_N']:.2f} N",
         "NSGA-II (pymoo) over f_n, objectives: max |M_a| over the 20 mm grid and |f_n|; chosen: least torque",
         ("passive_torque_reduction_percent", "passive_f_n_N")),
        ("Maximum motor torque, none / passive", "not printed",
         f"{result['max_torque_none_Nm']:.3f} / {result['max_torque_passive_Nm']:.3f} N*m",
         "minimum-norm torques (eq. (11)) over every reachable vertex", ()),
        ("Counterweight (leverage 2)", f"{paper['counterweight_kg']} on the prototype",
         f"{chosen['counterweight_kg']:.2f} kg", "m = leverage f_n / g, from eq. (12)", ("counterweight_kg",)),
    ]


def delta_active_rows(study_delta: dict, study_five_link: dict, gravity: dict, display: dict) -> list:
    """(quantity, paper, hapticsim, how, reference.DELTA keys) for the calibration-based compensation (Sections 4, 5)."""
    def chosen(study):
        if study["chosen_spacing_m"] is None:
            return "no spacing under 0.1 N"
        return (f"{1000 * study['chosen_spacing_m']:.0f} mm: {study['chosen_max_deviation_N']:.3f} N, "
                f"{study['chosen_vertices']} vertices")

    spacing = DELTA["grid_spacing_m"].value
    at_spacing = dict(zip(study_delta["spacing_m"], study_delta["max_deviation_N"]))
    paper = {key: figure.printed for key, figure in DELTA.items()}
    cases = gravity["cases"]
    torques = gravity["max_torques"]
    return [
        (f"Grid spacing for a {paper['grid_threshold_N']} interpolation error (delta)",
         f"{paper['grid_spacing_m']}: {paper['grid_max_deviation_N']}, {paper['grid_vertices']}",
         chosen(study_delta) + (f" ({paper['grid_spacing_m']}: {at_spacing[spacing]:.3f} N)"
                                if spacing in at_spacing else ""),
         "model calibration per spacing; largest error at cube centres, face centres and random points",
         ("grid_spacing_m", "grid_max_deviation_N", "grid_vertices")),
        ("Same, five-link device", "not in the papers", chosen(study_five_link), "same study", ()),
        ("Calibrated maximum motor torque, none -> passive",
         paper["calibrated_torque_reduction_percent"],
         f"{gravity['max_torque_reduction_percent']:+.2f} % ({torques['max_torque_Nm']['none']:.3f} -> "
         f"{torques['max_torque_Nm']['passive']:.3f} N*m; statics on 20 mm: "
         f"{torques['statics_20mm']['reduction_percent']:+.2f} %)",
         f"procedure calibration on a {1000 * torques['spacing_m']:.0f} mm grid "
         f"({torques['vertices']} vertices), counterweight 0.32 kg (f_n = {torques['passive_force_N']:.2f} N)",
         ("calibrated_torque_reduction_percent",)),
        ("Operator's required z force, no compensation", paper["none_max_z_force_N"],
         f"{cases['none']['max_z_force_N']:.2f} N",
         "OperatorHand: random smooth path through a 2000 N/m grasp, largest |F_z| of the hand",
         ("none_max_z_force_N",)),
        ("Same, passive", paper["passive_z_force_reduction_percent"],
         f"{gravity['passive_reduction_percent']:+.2f} % "
         f"({cases['passive']['max_z_force_N']:.2f} N)", "counterweight mechanism, motors off",
         ("passive_z_force_reduction_percent",)),
        ("Same, combined (passive + grid)",
         f"{paper['combined_z_force_reduction_percent']}, {paper['combined_max_z_force_N']}",
         f"{gravity['combined_reduction_percent']:+.2f} % "
         f"({cases['combined']['max_z_force_N']:.2f} N)", "mechanism + procedure-calibrated 20 mm grid",
         ("combined_z_force_reduction_percent", "combined_max_z_force_N")),
        ("Force display deviation, 6 N along z / x / y", paper["force_display_deviation_N"],
         " / ".join(f"{display['max_deviation_N'][a]:.3f}" for a in ("z", "x", "y")) + " N",
         "platform clamped through a force sensor at a 20 mm cube's centre next to home, combined compensation",
         ("force_display_deviation_N",)),
    ]


DELTA_ACTIVE_NOTES = [
    "The procedure calibration drives the simulated device (delta-hold's friction, 4000-count motor encoders, "
    "5 A current limit, 12-bit DAC) to each vertex with a handle-space PID, holds it, and averages the commanded "
    "torques over the end of the hold; every vertex is an independent run, so calibrations run in parallel and "
    "resume exactly (hapticsim calibrate --method procedure --resume --workers N).",
    "The combined grid covers the region the operator's path and the force display use (plus one spacing); a "
    "whole-workspace grid at 20 mm is 3046 vertices, about an hour on two workers at the paper's 2 s + 1 s per "
    "vertex (hapticsim calibrate delta --method procedure --passive on).",
]


def _section(title: str, reference: str, rows, notes, figures: dict[str, str]) -> str:
    """rows of four cells (quantity, paper, hapticsim, how), or six with the paper-fit column and each column's
    role (fit target or prediction) before how."""
    paper_fit = ["paper-fit", "Fit target or prediction"] if rows and len(rows[0]) == 6 else []
    columns = ["Quantity", "Paper", "hapticsim"] + paper_fit + ["How"]
    header = "".join(f"<th>{html.escape(column)}</th>" for column in columns)
    table = "\n".join(
        "<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>" for row in rows
    )
    figs = "\n".join(
        f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        for caption, name in figures.items()
    )
    note_items = "\n".join(f"<li>{html.escape(n)}</li>" for n in notes)
    return f"""<h2>{html.escape(title)}</h2>
<p>Reference: <em>{html.escape(reference)}</em>.</p>
<table><tr>{header}</tr>
{table}
</table>
<ul>{note_items}</ul>
{figs}
"""


QUICK_BANNER = (
    '<p class="quick"><strong>Quick settings</strong> (<code>hapticsim report --quick</code>): coarser '
    "grids, fewer samples and shorter runs than the full report, so the numbers below differ from a full "
    "report's (the bandwidths among them). Run <code>hapticsim report</code> without <code>--quick</code> "
    "for the figures to set beside the papers'.</p>"
)


def render_html(sections: list[str], quick: bool = False) -> str:
    """The report page from rendered sections; quick: the page says at its top it has quick settings."""
    body = "\n".join(sections)
    banner = QUICK_BANNER if quick else ""
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>hapticsim report</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }}
table {{ border-collapse: collapse; width: 100%; }}
td, th {{ border: 1px solid #ccc; padding: 4px 8px; text-align: left; vertical-align: top; }}
th {{ background: #eee; }}
figure {{ display: inline-block; margin: 1em 0.5em; max-width: 100%; }}
img {{ max-width: 100%; }}
figcaption {{ font-size: 90%; color: #555; }}
.quick {{ background: #fff3cd; border: 1px solid #d4a017; padding: 0.6em 1em; }}
</style></head><body>
<h1>hapticsim beside the papers</h1>
{banner}
<p>Numbers in the hapticsim column come from the built-in device parameters (<code>hapticsim params
five-link</code>, <code>hapticsim params delta</code>); those in the paper-fit column from the built-in
<code>paper-fit</code> sets (<code>--params paper-fit</code>: the parameters the papers do not print, fitted
within physical bounds to the figures they do print; docs/paper_fit.md), always at quick settings. All of them
are in <code>report.json</code> (the paper-fit ones under <code>"paper_fit"</code>).</p>
{body}
</body></html>
"""


def names(figures):
    return {caption: Path(path).name for caption, path in figures.items()}


def _tables(own: dict, fitted: dict, figures: dict, vertices: int) -> list[str]:
    """The three tables of the papers' figures, each with the paper-fit column beside the report's own."""
    def rows(function, *keys):
        return function(*(own[key] for key in keys)), function(*(fitted[key] for key in keys))

    five_link = with_paper_fit_column(*rows(comparison_rows, "evaluation", "parasitic_force"), "five-link")
    delta_passive = with_paper_fit_column(*rows(delta_passive_rows, "delta_passive"), "delta")
    studies = own["grid_study"]
    active = with_paper_fit_column(
        delta_active_rows(studies["delta"], studies["five-link"], own["gravity_compensation"], own["force_display"]),
        delta_active_rows(fitted["grid_study"]["delta"], studies["five-link"], fitted["gravity_compensation"],
                          fitted["force_display"]),
        "delta", skip={1})  # the five-link grid study: not a paper's figure
    share = passive_share_note({"hapticsim": own["gravity_compensation"], "paper-fit": fitted["gravity_compensation"]})
    return [
        _section("Five-link device", FIVE_LINK_TITLE, five_link, REPORT_NOTES + five_link_notes(fitted),
                 figures["five-link"]),
        _section("Delta-like device: passive gravity compensation", DELTA_TITLE, delta_passive,
                 [f"Workspace: {vertices} vertices on a 20 mm grid (paper: {DELTA['grid_vertices'].value}). "
                  "The paper prints no "
                  "dimensions or masses; every delta parameter is chosen (diagrams/devices/delta/default_parameters.yaml).",
                  "The mechanism's own mass is not in this statics: the paper has the pantographs balanced by "
                  "their own weight."] + delta_notes(),
                 figures["delta"]),
        _section("Delta-like device: calibration-based gravity compensation", DELTA_TITLE, active,
                 DELTA_ACTIVE_NOTES + [share], figures["active"]),
    ]


def build_report(out_dir="out/report", settings=None, progress=None, experiment_settings=None,
                 quick: bool = False, workers: int | None = None, dask: str | None = None) -> Path:
    """Runs every evaluation and experiment with the built-in devices; writes out_dir/index.html.

    quick: the settings are the quick ones (`--quick`), said on the page and in report.json's "settings".
    workers: processes the sections (report_sections.SECTIONS) run in at once (None: the machine's cores;
    1: one after another, here); the page and report.json are the same whatever the count, but for the
    calibrations' worker count in report.json's settings: with the sections in worker processes each section
    calibrates in its own process (experiment_settings.workers serves a report run one section at a time).
    dask: `local:N` or a scheduler's address (cluster.py): the calibrations of every section run on that Dask
    cluster instead, each section's sent from its own process; the results are the same.
    """

    settings = settings or EvaluationSettings()
    progress = progress or Progress()
    out = Path(out_dir)
    experiments = experiment_settings or gravity_compensation.ExperimentSettings()
    workers = default_workers() if workers is None else workers
    if workers > 1:
        # The sections take the cores: a calibration's pool inside a section would add processes that only take
        # turns with the sections, each starting anew (pydrake imported, the simulation built): a first report
        # took 282 s of CPU so, 209 s without. The vertices are independent runs, the same numbers in any process.
        experiments = dataclasses.replace(experiments, workers=1)
    with nullcontext() if dask is None else dask_scheduler(dask) as address:
        if address is not None:
            progress(f"the calibrations on the Dask cluster {dask} ({address})")
        done = run_jobs(SECTIONS, ReportJob(out, settings, experiments, address), workers=workers, progress=progress)
    five_link, delta, studies = done["five-link evaluation"], done["delta passive compensation"], done["grid-spacing study"]
    calibrated = done["calibration-based compensation"]
    gravity, display = calibrated["gravity"], calibrated["display"]
    active_figures = {
        "Grid spacing study, delta (Fig. 8)": str(out / "grid_study_delta.png"),
        "Grid spacing study, five-link": str(out / "grid_study_five_link.png"),
        "Calibrated maximum motor torques, none against passive (Fig. 10)": gravity["figures"]["torques"],
        "Operator's z force along a random path: none, passive, combined (Fig. 11)":
            gravity["figures"]["manipulation"],
        "Force display with combined compensation (Fig. 12)": display["figures"]["force_display"],
    }

    figures = {"five-link": names(five_link["figures"]), "delta": names(delta["figures"]),
               "active": {caption: str(Path(path).relative_to(out)) for caption, path in active_figures.items()}}
    results = {"evaluation": five_link["evaluation"], "parasitic_force": five_link["parasitic_force"],
               "delta_passive": delta["optimization"], "grid_study": studies,
               "gravity_compensation": gravity, "force_display": display}
    fitted = done["paper-fit"]
    sections = _tables(results, fitted, figures, delta["vertices"])
    sections.append(done["haptic rendering"])
    teleoperation_html, results["teleoperation"] = done["teleoperation"]
    sections.append(teleoperation_html)
    write_json(out / "report.json", results | {
        "paper_fit": fitted, "settings": {"quick": quick, "evaluation": dataclasses.asdict(settings),
                                          "experiments": dataclasses.asdict(experiments)}})
    rows, notes = done["gravity identification"]
    sections.append(_section("Delta-like device: gravity identified from a calibration", DELTA_TITLE, rows, notes, {}))
    page = render_html(sections, quick=quick)
    path = write_atomically(out / "index.html", lambda tmp: tmp.write_text(page))
    progress(f"wrote {path}")
    return path
