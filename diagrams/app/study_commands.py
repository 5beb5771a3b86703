"""Subcommands that run studies: optimize-passive, bench, evaluate, experiment, report."""

import os
import sys
from pathlib import Path

from hapticsim.diagrams.app.bench import run_bench
from hapticsim.diagrams.app.cli_support import check_outputs, emit, load_grid_warning, refuse_given
from hapticsim.diagrams.app.cluster import check_workers, executor_for
from hapticsim.diagrams.app.progress import Progress
from hapticsim.diagrams.app.report import build_report
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.studies.delta_paper import gravity_compensation as experiments
from hapticsim.diagrams.studies.delta_paper import identified_compensation as comparison
from hapticsim.diagrams.studies.delta_paper import passive_optimization as passive
from hapticsim.diagrams.studies.five_link_paper.evaluation import EvaluationSettings, evaluate_five_link
from hapticsim.diagrams.studies.five_link_paper.parasitic_force import SCENARIO, run_parasitic_force
from hapticsim.diagrams.studies.rendering.datasheet import datasheet, format_datasheet
from hapticsim.diagrams.studies.rendering.z_width import ZWidthSettings, run_z_width
from hapticsim.diagrams.studies.teleoperation.experiment import TeleoperationSettings, run_teleoperation


def cmd_optimize_passive(args) -> int:
    if args.seed < 0:
        raise ValueError(f"--seed must be a non-negative integer (got {args.seed})")
    device = get_device(args.device)
    if not device.has_passive_compensation:
        refuse_given(args, ["vary_lever"], f"a device with a counterweight mechanism; the {device.name} device has none")
    progress = Progress()
    params = device.load_parameters(args.params)
    out = Path(args.out or f"out/optimize-passive-{args.device}")
    check_outputs(out_dir=out, json_path=args.json)
    # A device with a counterweight mechanism optimizes its force f_n; the five-link device its
    # counterbalance masses.
    if device.has_passive_compensation:
        result, _ = passive.optimize_delta_with_figures(
            params, out / "pareto.png", out / "passive_comparison.png",
            vary=passive.VARY_LEVER if args.vary_lever else passive.VARY_F_N, random_seed=args.seed, progress=progress)
        result["figures"] = {"Pareto front (Fig. 5)": str(out / "pareto.png"),
                             "z force and maximum motor torque, none against passive (Fig. 6)":
                                 str(out / "passive_comparison.png")}
    else:
        progress("NSGA-II over the counterbalances M_BC, M_BD ...")
        result = passive.optimize_five_link_counterbalances(params, random_seed=args.seed)
        result["figures"] = {"Pareto front": str(out / "pareto.png")}
        passive.plot_pareto(result, out / "pareto.png")
    progress(f"change of the global maximum torque: {result['reduction_percent']:+.2f} %")
    return emit(result, args.json)


def cmd_bench(args) -> int:
    check_outputs(json_path=args.json)
    result = run_bench(progress=lambda line: print(line, file=sys.stderr, flush=True))
    return emit(result, args.json)


def cmd_evaluate(args) -> int:
    get_device(args.device).load_parameters(args.params)  # refuse a bad file before any work
    out = args.out or "out/evaluate"
    check_outputs(out_dir=out, json_path=args.json)
    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    if args.scenario:
        load_scenario(args.scenario)  # refuse an unknown name or a bad file before any work
        settings.clamped_scenario = args.scenario
    result = evaluate_five_link(args.params, settings, out_dir=out, progress=Progress())
    return emit(result, args.json)


def cmd_experiment(args) -> int:
    if args.name == "z-width":
        return _z_width(args)
    if args.name == "teleoperation":
        return _teleoperation(args)
    if args.device is not None:
        raise ValueError(f"experiment {args.name} takes no device (it is the paper's); only z-width and "
                         "teleoperation do")
    if args.name != "parasitic-force":
        refuse_given(args, ["scenario"], "parasitic-force")
    if args.name in ("gravity-compensation", "force-display"):
        return _delta_experiment(args)
    if args.name == "identified-compensation":
        return _identified_compensation(args)
    refuse_given(args, ["grid", "dask"], "the delta experiments")
    refuse_given(args, ["workers"], "the delta experiments, identified-compensation and z-width")
    get_device("five-link").load_parameters(args.params)  # refuse a bad file before any work
    scenario = args.scenario or SCENARIO
    load_scenario(scenario)  # refuse an unknown name or a bad file before any work
    out = args.out or "out/parasitic-force"
    check_outputs(out_dir=out, json_path=args.json)
    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    result = run_parasitic_force(**settings.parasitic_kwargs(), out_dir=out,
                                 progress=Progress(), parameters=args.params or "", scenario=scenario)
    return emit(result, args.json)


def _z_width(args) -> int:
    if args.device is None:
        raise ValueError("experiment z-width needs a device: hapticsim experiment z-width five-link|delta")
    refuse_given(args, ["grid", "dask"], "the delta experiments")
    refuse_given(args, ["params"], "parasitic-force, gravity-compensation and force-display")
    refuse_given(args, ["scenario"], "parasitic-force")
    check_workers(args)
    settings = ZWidthSettings.quick() if args.quick else ZWidthSettings()
    if args.workers is not None:
        settings.workers = args.workers
    out = args.out or f"out/z-width-{args.device}"
    check_outputs(out_dir=out, json_path=args.json)
    result = run_z_width(args.device, settings, out_dir=out, progress=Progress())
    return emit(result, args.json)


# the teleoperation experiment's default simulation processes: its runs are independent, and two fill the
# two cores it is sized for (the quick experiment in under 3 minutes)
TELEOPERATION_WORKERS = min(2, os.cpu_count() or 1)


def _teleoperation(args) -> int:
    if args.device is None:
        raise ValueError("experiment teleoperation needs a device: hapticsim experiment teleoperation five-link|delta")
    refuse_given(args, ["grid", "dask", "params", "scenario"], "other experiments")
    check_workers(args)
    settings = TeleoperationSettings.quick_settings() if args.quick else TeleoperationSettings()
    settings.workers = args.workers or TELEOPERATION_WORKERS
    out = args.out or f"out/teleoperation-{args.device}"
    check_outputs(out_dir=out, json_path=args.json)
    return emit(run_teleoperation(args.device, settings, out_dir=out, progress=Progress()), args.json)


def cmd_datasheet(args) -> int:
    check_workers(args)
    check_outputs(json_path=args.json)
    settings = ZWidthSettings.quick() if args.quick else ZWidthSettings()
    if args.workers is not None:
        settings.workers = args.workers
    sheet = datasheet(args.device, settings, progress=Progress())
    print(format_datasheet(sheet), file=sys.stderr)
    return emit(sheet, args.json)


def _delta_experiment(args) -> int:
    settings = experiments.ExperimentSettings.quick() if args.quick else experiments.ExperimentSettings()
    check_workers(args)
    if args.workers is not None:
        settings.workers = args.workers
    if args.params:
        get_device("delta").load_parameters(args.params)  # refuse a bad file before any work
        settings.parameters = args.params
    if args.grid:
        load_grid_warning(args.grid, device="delta")  # a clear error now rather than after the calibrations
    out = args.out or f"out/{args.name}"
    check_outputs(out_dir=out, json_path=args.json)
    run = (experiments.gravity_compensation_experiment if args.name == "gravity-compensation"
           else experiments.force_display_experiment)
    with executor_for(args) as executor:
        result = run(out, settings, grid=args.grid, progress=Progress(), executor=executor)
    return emit(result, args.json)


def _identified_compensation(args) -> int:
    refuse_given(args, ["grid"], "the gravity-compensation and force-display experiments (this one calibrates its own)")
    refuse_given(args, ["params"], "parasitic-force, gravity-compensation and force-display")
    settings = comparison.ComparisonSettings.quick() if args.quick else comparison.ComparisonSettings()
    check_workers(args)
    if args.workers is not None:
        settings.workers = args.workers
    out = args.out or f"out/{args.name}"
    check_outputs(out_dir=out, json_path=args.json)
    with executor_for(args) as executor:
        result = comparison.compensation_comparison(out, settings, progress=Progress(), executor=executor)
    return emit(result, args.json)


def cmd_report(args) -> int:
    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    delta_settings = experiments.ExperimentSettings.quick() if args.quick else experiments.ExperimentSettings()
    check_workers(args, workers_beside_dask=True)
    check_outputs(out_dir=args.out)
    page = build_report(args.out, settings, experiment_settings=delta_settings, quick=args.quick, workers=args.workers,
                        dask=args.dask)
    print(f"report: {page}")
    return 0
