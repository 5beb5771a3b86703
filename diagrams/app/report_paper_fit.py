"""The report's "paper-fit" column: the papers' figures recomputed with the built-in `paper-fit` parameter sets.

The same evaluations and experiments as the report's own column, with `--params paper-fit` and always
with quick settings (`hapticsim report --quick`'s): the paper-fit column costs under a minute on two cores
beside the report's. The tables' rows are the report's own row functions applied to these results, so each
figure is computed and printed one way. docs/paper_fit.md says what was fitted and why some figures are
out of reach; five_link_notes and delta_notes say it on the page, their numbers computed from the run and the
parameters, with which figures each column was fitted to (roles.py) and which fitted values ended at a bound.
"""

import dataclasses
from pathlib import Path

from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.studies.delta_paper import gravity_compensation
from hapticsim.diagrams.studies.delta_paper import passive_optimization as passive
from hapticsim.diagrams.studies.delta_paper.grid_study import grid_study
from hapticsim.diagrams.studies.five_link_paper import resolution
from hapticsim.diagrams.studies.five_link_paper.clamped_handle import DAC_BITS, MAX_CURRENT_A
from hapticsim.diagrams.studies.five_link_paper.evaluation import (
    MEASUREMENT_POSE,
    EvaluationSettings,
    evaluate_five_link,
)
from hapticsim.diagrams.studies.five_link_paper.parasitic_force import run_parasitic_force
from hapticsim.diagrams.studies.paper_fit.roles import at_bounds, roles_cell

PAPER_FIT = "paper-fit"  # the built-in parameter sets' name (diagrams/devices/*/paper_fit_parameters.yaml)
# The parasitic-force rows run this scenario: the paper-fit device with the friction, encoders, stage and
# friction estimate fitted to Fig. 10 (builtin_scenarios.yaml, diagrams/studies/paper_fit/five_link.py).
PARASITIC_SCENARIO = "five-link-parasitic-force-paper-fit"
# The evaluation's clamp for the paper-fit device: its stiffness fitted to Fig. 7 with the lighter arm.
CLAMPED_SCENARIO = "five-link-force-display-paper-fit"
# The delta grid study's spacings in this column: 10 mm alone takes most of the study's time.
DELTA_SPACINGS_M = (0.015, 0.02, 0.025, 0.03, 0.04)
NOT_RECOMPUTED = "not recomputed"

# A pose 5 cm above the measurement pose's handle (theta2 from 0.6 to 0.81 rad), where motor 2's lever along y
# is longer: the resolution note's other pose.
HIGHER_POSE = (0.0, 0.81, -0.3)
ROLE_NOTE = ("Fit target or prediction: a fit target is a figure the column's parameters were fitted to (the "
             "defaults' [fit] values, the paper-fit fits of diagrams/studies/paper_fit/), so landing it shows the "
             "fit converged and no more; a prediction was not aimed at.")


def _bounds_note(device: str) -> str:
    count, ends = at_bounds(device)
    return (f"Of the {count} paper-fit values fitted, {len(ends)} ended within 5 % of their search range from a "
            "bound: " + ("; ".join(ends) if ends else "none") + ".")


def five_link_notes(fitted: dict) -> list[str]:
    """The five-link paper-fit notes, their numbers from the paper-fit column's run and parameters."""
    params = get_device("five-link").load_parameters(PAPER_FIT)
    model = FiveLinkModel(params)
    evaluation = fitted["evaluation"]
    yz = [f"{sign}{axis}" for axis in "yz" for sign in "+-"]
    best = max(evaluation["max_continuous_force_N"][d] for d in yz)
    manipulability = [evaluation["max_manipulability_force_N"][d] for d in yz]
    x_torque = params.K[0] * params.G[0] * MAX_CURRENT_A
    at_13 = resolution.predicted_resolution(model, params, MEASUREMENT_POSE, "y", resolution.dac_step_for(bits=13))
    higher = resolution.predicted_resolution(model, params, HIGHER_POSE, "y", resolution.dac_step_for())
    rise = model.handle_position(HIGHER_POSE)[2] - model.handle_position(MEASUREMENT_POSE)[2]
    return [
        "paper-fit column: the same figures with --params paper-fit (the five-link gripper and arm tube masses "
        "fitted to the parasitic peaks of Fig. 10, diagrams/devices/five_link/paper_fit_parameters.yaml), at quick "
        "settings; the parasitic rows run the scenario five-link-parasitic-force-paper-fit, where the joints' "
        "friction, the encoders, the stage's jerk time and the friction estimate are fitted to Fig. 10 too, and "
        "the clamped rows five-link-force-display-paper-fit, whose clamp's stiffness (not printed) is fitted to "
        "the 70 Hz of Fig. 7 with the lighter arm.",
        ROLE_NOTE,
        _bounds_note("five-link"),
        "Out of reach of physical values: the 14 N and 5-6 N. The x force is motor 1's alone, K G I_max / r "
        f"({x_torque:.1f} N*m over the handle's distance from the yaw axis), which no mass changes; y and z are "
        "carried by motors 2 and 3 together (the paper's differential drive) at a short lever, up to "
        f"{best:.0f} N at the best point and {min(manipulability):.0f}-{max(manipulability):.0f} N at maximum "
        "manipulability; a mass only moves force from one sense of an axis to the other through the gravity "
        "torque. The lengths and joint limits that set r are fitted to the workspace of Fig. 5 and stay.",
        f"Not fitted: the 0.007 N resolution, the {DAC_BITS}-bit DAC's step through J^-T at the measurement pose "
        "(the printed K and G, the workspace's lengths): the DAC's bit count is not printed but moves it by "
        f"factors of two (13 bits: {1000 * at_13:.1f} mN), and the pose is the evaluation's, shared by its other "
        f"figures ({100 * rise:.0f} cm higher, at {HIGHER_POSE} rad, the same DAC gives {1000 * higher:.1f} mN).",
    ]


def passive_share_note(gravity: dict) -> str:
    """The delta note on the passive share, for each column's gravity-compensation result ({column: result}):
    whether the hand carries more or less without compensation than the paper's share implies, and than the
    paper's own figure for it (the two disagree: docs/paper_fit.md)."""
    f_n = next(iter(gravity.values()))["max_torques"]["passive_force_N"]
    share, printed = DELTA["passive_z_force_reduction_percent"].value, DELTA["none_max_z_force_N"]
    implied = f_n / abs(share / 100)
    parts = []
    for column, result in gravity.items():
        carried = result["cases"]["none"]["max_z_force_N"]
        heavier = carried > implied
        parts.append(f"{column}: {carried:.2f} N, {'heavier' if heavier else 'lighter'} at the handle than that, "
                     f"so a {'smaller' if heavier else 'larger'} passive share ({result['passive_reduction_percent']:+.1f} "
                     f"%), and {'heavier' if carried > printed.value else 'lighter'} than the paper's {printed.printed}")
    return (f"The counterweight is the prototype's (f_n = {f_n:.2f} N); the paper's {share} % means the hand "
            f"carried at most {implied:.2f} N without compensation. Carried here: " + "; ".join(parts) + ".")


DELTA_NOTES = [
    "paper-fit column: the same figures with --params paper-fit (the delta masses and centres of mass fitted "
    "to Figs. 5, 8, 10 and 11 by their statics, diagrams/devices/delta/paper_fit_parameters.yaml), at quick "
    "settings (the calibrated torques on a 120 mm grid, 4 s of manipulation; docs/paper_fit.md gives the "
    "full experiment's figures).",
    ROLE_NOTE,
    "Out of reach together: more than 8 N of z force without compensation and -41.96 % with the prototype's "
    "counterweight. The mechanism pushes with f_n = 0.32 kg g / 2 = 1.57 N (eq. (12), leverage 2), so "
    "-41.96 % means a largest z force of 3.7 N; above 8 N it would be -20 % at most. The fit keeps -41.96 % "
    "(and the torque figures, which agree with it); the paper's own numbers agree with > 8 N only for "
    "f_n of 3.4 N or more.",
]


def delta_notes() -> list[str]:
    return DELTA_NOTES + [_bounds_note("delta")]


def paper_fit_results(out: Path, progress=None, workers: int | None = None, executor=None) -> dict:
    """Every figure of the report's tables with --params paper-fit, quick settings; figures under out/paper-fit,
    calibrations in out/calibration-paper-fit (reused by the next run, as the report's own), on executor (a
    Dask cluster's) if given, else in `workers` processes."""
    progress = progress or (lambda message: None)
    out = Path(out)
    figures_dir = out / "paper-fit"
    settings = dataclasses.replace(EvaluationSettings.quick(), clamped_scenario=CLAMPED_SCENARIO)
    progress("paper-fit: five-link evaluation (quick) ...")
    evaluation = evaluate_five_link(PAPER_FIT, settings, out_dir=figures_dir, progress=progress)
    progress("paper-fit: parasitic-force experiment ...")
    parasitic = run_parasitic_force(cutoffs_hz=(), out_dir=figures_dir, parameters=PAPER_FIT,
                                    scenario=PARASITIC_SCENARIO)
    progress("paper-fit: delta passive compensation, grid-spacing study ...")
    delta = get_device("delta").load_parameters(PAPER_FIT)
    optimization, _ = passive.optimize_delta_with_figures(delta, figures_dir / "delta_pareto.png",
                                                          figures_dir / "delta_passive.png")
    study_delta = grid_study(delta, DELTA_SPACINGS_M, device="delta")
    experiments = dataclasses.replace(gravity_compensation.ExperimentSettings.quick(), parameters=PAPER_FIT)
    if workers is not None:
        experiments.workers = workers
    calibration_dir = out / "calibration-paper-fit"
    gravity = gravity_compensation.gravity_compensation_experiment(calibration_dir, experiments, progress=progress,
                                                                   executor=executor)
    display = gravity_compensation.force_display_experiment(calibration_dir, experiments, progress=progress,
                                                            executor=executor)
    return {"evaluation": evaluation, "parasitic_force": parasitic, "delta_passive": optimization,
            "grid_study": {"delta": study_delta}, "gravity_compensation": gravity, "force_display": display,
            "settings": {"quick": True, "parameters": PAPER_FIT, "evaluation": dataclasses.asdict(settings),
                         "experiments": dataclasses.asdict(experiments)}}


def with_paper_fit_column(rows, fitted_rows, device: str, skip=()) -> list[tuple[str, ...]]:
    """(quantity, paper, hapticsim, paper-fit, fit target or prediction, how): rows of (quantity, paper,
    hapticsim, how, reference keys) with the hapticsim cell of fitted_rows beside theirs (both from the same row
    function) and each column's role for the row's figures (roles.py); rows whose index is in skip get
    NOT_RECOMPUTED."""
    merged = []
    for index, (row, fitted) in enumerate(zip(rows, fitted_rows, strict=True)):
        quantity, paper, value, how, figures = row
        merged.append((quantity, paper, value, NOT_RECOMPUTED if index in skip else fitted[2],
                       roles_cell(device, figures), how))
    return merged
