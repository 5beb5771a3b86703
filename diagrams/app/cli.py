"""The `hapticsim` command line: a thin layer over the library.

Each subcommand parses its flags, calls library functions and prints. A bad flag, and the ValueError with
which the library refuses input (InputFileError for a file), becomes one line on stderr and exit status
2; nothing else is caught.
"""

import argparse
import importlib.metadata
import json
import os
import sys

import numpy as np

from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.devices import DEVICES, get_device


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line, like every other user error."""

    def error(self, message):
        raise ValueError(message)


def _floats(text: str, count: int, name: str) -> np.ndarray:
    parts = text.split(",")
    try:
        values = np.array([float(x) for x in parts])
    except ValueError:
        raise ValueError(f"{name} must be {count} comma-separated numbers (got {text!r})") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be {count} comma-separated finite numbers (got {text!r})")
    return values


def _device_parameters(device: str, path):
    return get_device(device).load_parameters(path)


def _emit(result: dict, json_path) -> int:
    """Prints a command's result as JSON and, if asked, writes it (atomically) to json_path."""
    from hapticsim.diagrams.common.files import write_json

    if json_path:
        write_json(json_path, result)
    print(json.dumps(result, indent=2))
    return 0


def cmd_inspect(args) -> int:
    device = get_device(args.device)
    params = device.load_parameters(args.params)
    given = {"q": args.q, "p": args.p}
    option = device.inspection_option
    if any(value is not None for name, value in given.items() if name != option):
        raise ValueError(f"the {device.name} device is inspected at {device.inspection_usage}")
    at = _floats(given[option], 3, f"--{option}") if given[option] is not None else None
    report = device.inspect(params, at, passive=args.passive == "on", allow_unreachable=args.json)
    print(json.dumps(report, indent=2) if args.json else device.format_inspection(report))
    return 0


def cmd_params(args) -> int:
    sys.stdout.write(get_device(args.device).default_parameters_text())
    return 0


def cmd_view(args) -> int:
    device = get_device(args.device)
    device.view(device.load_parameters(args.params), duration=args.duration)
    return 0


def cmd_simulate(args) -> int:
    from hapticsim.diagrams.scenarios.overrides import apply_overrides, with_backend
    from hapticsim.diagrams.scenarios.scenario import load_scenario
    from hapticsim.diagrams.simulation.outputs import save_run
    from hapticsim.diagrams.simulation.run import simulate

    name, scenario = load_scenario(args.scenario)
    scenario = with_backend(apply_overrides(scenario, args.set or []), args.backend)
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"--duration must be positive (got {args.duration})")
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import Meshcat

        meshcat = Meshcat()
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
    duration = args.duration or scenario.duration
    print(f"simulating {name} for {duration:g} s ...", file=sys.stderr, flush=True)
    log = simulate(name, scenario, duration=duration, meshcat=meshcat)
    out = args.out or f"out/{name}"
    summary = save_run(log, out, args.json)
    print(json.dumps(summary, indent=2))
    return 0


def cmd_optimize_passive(args) -> int:
    from pathlib import Path

    from hapticsim.diagrams.app.report import Progress
    from hapticsim.diagrams.studies.evaluation import passive_optimization as passive

    progress = Progress()
    device = get_device(args.device)
    params = device.load_parameters(args.params)
    out = Path(args.out or f"out/optimize-passive-{args.device}")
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
    progress(f"reduction of the global maximum torque: {result['reduction_percent']:.2f} %")
    return _emit(result, args.json)


def cmd_calibrate(args) -> int:
    from hapticsim.diagrams.app.report import Progress

    if not args.spacing > 0:
        raise ValueError(f"--spacing must be positive (got {args.spacing} m)")
    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1 (got {args.workers})")
    device = get_device(args.device)
    if args.passive == "on" and not device.has_passive_compensation:
        raise ValueError(f"--passive on is a counterweight mechanism, and the {device.name} device has none")
    params = device.load_parameters(args.params)
    out = args.out or f"out/{args.device}-grid-{round(1000 * args.spacing)}mm.npz"
    progress = Progress()
    if args.method == "model":
        if args.resume or args.workers != 1 or args.passive == "on":
            raise ValueError("--resume, --workers and --passive are options of --method procedure")
        progress(f"model calibration of the {args.device} device at {1000 * args.spacing:g} mm ...")
        grid = device.model_calibration(params, args.spacing)
        grid.save(out)
    else:
        grid = _calibrate_by_procedure(args, params, out, progress)
    progress(f"{grid.valid_count} valid vertices of {int(np.prod(grid.shape))}; wrote {out}")
    return _emit(_grid_info(grid) | {"file": str(out)}, None)


def _calibrate_by_procedure(args, params, out, progress):
    from tqdm import tqdm

    from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings, calibrate_by_procedure

    settings = ProcedureSettings(move_s=args.move_s, hold_s=args.hold_s, average_s=args.average_s)
    progress(f"procedure calibration of the {args.device} device at {1000 * args.spacing:g} mm "
             f"(move {settings.move_s:g} s, hold {settings.hold_s:g} s, {args.workers} worker(s)) ...")
    bar = None

    def advance(done, total):
        nonlocal bar
        if bar is None:  # opened at the first report, so that a resumed run's rate counts this run only
            bar = tqdm(total=total, initial=done, unit="vertex", desc="calibrate", file=sys.stderr, smoothing=0.05,
                       dynamic_ncols=True)
        bar.update(done - bar.n)

    try:
        return calibrate_by_procedure(args.device, params, args.spacing, out, settings=settings,
                                      passive=args.passive == "on", resume=args.resume, workers=args.workers,
                                      progress=advance)
    except KeyboardInterrupt:
        print(f"\nhapticsim: interrupted; the finished vertices are saved in {out}: rerun with --resume to "
              "continue", file=sys.stderr)
        raise
    finally:
        if bar is not None:
            bar.close()


def _grid_info(grid) -> dict:
    return {"device": grid.device, "origin_m": grid.origin_m.tolist(), "spacing_m": grid.spacing_m,
            "shape": list(grid.shape), "valid_count": grid.valid_count, "method": grid.method,
            "fingerprint": grid.fingerprint, "complete": bool(grid.done.all()), "settings": grid.settings}


def cmd_grid(args) -> int:
    from hapticsim.diagrams.common.grid_file import load_grid
    from hapticsim.systems.compensation.grid_interpolation import GridInterpolator

    grid = load_grid(args.file)
    if args.action == "info":
        info = _grid_info(grid)
        if args.json:
            return _emit(info, None)
        print("\n".join(f"{key:12s} {value}" for key, value in info.items()))
        return 0
    if args.p is None:
        raise ValueError("grid query needs --p X,Y,Z")
    p = _floats(args.p, 3, "--p")
    result = GridInterpolator(grid.origin_m, grid.spacing_m, grid.forces_N, grid.valid, policy="none").lookup(p)
    if result.value is None:
        raise ValueError(f"p = {p.tolist()} m is outside the grid or in a cell without a valid vertex")
    answer = {"force_N": result.value.tolist(), "weights": result.weights.tolist(),
              "valid_vertices": [v.tolist() for v, ok in zip(result.vertices, result.valid) if ok]}
    if args.json:
        return _emit(answer, None)
    print(f"force (N)        {answer['force_N']}")
    print(f"valid corners    {len(answer['valid_vertices'])} of 8")
    return 0


def cmd_grid_study(args) -> int:
    from pathlib import Path

    from hapticsim.diagrams.app.report import Progress
    from hapticsim.diagrams.studies.evaluation.grid_study import default_spacings, grid_study, plot_grid_study

    params = _device_parameters(args.device, args.params)
    spacings = default_spacings(args.device) if args.spacings is None else tuple(
        _floats(args.spacings, len(args.spacings.split(",")), "--spacings"))
    if min(spacings) <= 0:
        raise ValueError(f"--spacings must be positive (got {list(spacings)})")
    result = grid_study(params, spacings, progress=Progress(), device=args.device)
    figure = Path(args.out or "out/grid-study") / "grid_study.png"
    plot_grid_study(result, figure)
    result["figure"] = str(figure)
    return _emit(result, args.json)


def cmd_bench(args) -> int:
    from hapticsim.diagrams.app.bench import run_bench

    result = run_bench(progress=lambda line: print(line, file=sys.stderr, flush=True))
    return _emit(result, args.json)


def cmd_evaluate(args) -> int:
    from hapticsim.diagrams.app.report import Progress
    from hapticsim.diagrams.studies.evaluation.five_link import EvaluationSettings, evaluate_five_link

    _device_parameters(args.device, args.params)  # refuse a bad file before any work
    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    result = evaluate_five_link(args.params, settings, out_dir=args.out or "out/evaluate", progress=Progress())
    return _emit(result, args.json)


def cmd_experiment(args) -> int:
    from hapticsim.diagrams.app.report import Progress
    from hapticsim.diagrams.studies.evaluation.five_link import EvaluationSettings
    from hapticsim.diagrams.studies.evaluation.parasitic_force import run_parasitic_force

    if args.name in ("gravity-compensation", "force-display"):
        return _delta_experiment(args)
    if args.grid or args.workers is not None:
        raise ValueError("--grid and --workers are options of the delta experiments")
    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    result = run_parasitic_force(**settings.parasitic_kwargs(), out_dir=args.out or "out/parasitic-force",
                                 progress=Progress())
    return _emit(result, args.json)


def _delta_experiment(args) -> int:
    from hapticsim.diagrams.app.report import Progress
    from hapticsim.diagrams.studies.evaluation import gravity_compensation as experiments

    settings = experiments.ExperimentSettings.quick() if args.quick else experiments.ExperimentSettings()
    if args.workers is not None:
        if args.workers < 1:
            raise ValueError(f"--workers must be at least 1 (got {args.workers})")
        settings.workers = args.workers
    if args.grid:
        from hapticsim.diagrams.common.grid_file import load_grid

        load_grid(args.grid, device="delta")  # a clear error now rather than after the calibrations
    run = (experiments.gravity_compensation_experiment if args.name == "gravity-compensation"
           else experiments.force_display_experiment)
    result = run(args.out or f"out/{args.name}", settings, grid=args.grid, progress=Progress())
    return _emit(result, args.json)


def cmd_report(args) -> int:
    from hapticsim.diagrams.app.report import build_report
    from hapticsim.diagrams.studies.evaluation.five_link import EvaluationSettings
    from hapticsim.diagrams.studies.evaluation.gravity_compensation import ExperimentSettings

    settings = EvaluationSettings.quick() if args.quick else EvaluationSettings()
    experiments = ExperimentSettings.quick() if args.quick else ExperimentSettings()
    page = build_report(args.out, settings, experiment_settings=experiments)
    print(f"report: {page}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hapticsim", description="Models and evaluations of 3-DOF haptic devices.")
    parser.add_argument("--version", action="version", version=f"hapticsim {importlib.metadata.version('hapticsim')}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    inspect = commands.add_parser("inspect", help="kinematics and dynamics of a device at a configuration")
    inspect.add_argument("device", choices=DEVICES)
    inspect.add_argument("--q", help="five-link: joint angles theta1,theta2,theta3 in rad (default: mid-range)")
    inspect.add_argument("--p", help="delta: platform position X,Y,Z in m (default: home)")
    inspect.add_argument("--passive", choices=("on", "off"), default="off",
                         help="delta: with the counterweight mechanism's constant upward force (default off)")
    inspect.add_argument("--params", help="YAML parameter file overriding the defaults")
    inspect.add_argument("--json", action="store_true", help="print one JSON object")
    inspect.set_defaults(run=cmd_inspect)

    params = commands.add_parser("params", help="print a device's default parameter file")
    params.add_argument("device", choices=DEVICES)
    params.set_defaults(run=cmd_params)

    view = commands.add_parser("view", help="show the mechanism in Meshcat, with angle sliders")
    view.add_argument("device", choices=DEVICES)
    view.add_argument("--params", help="YAML parameter file overriding the defaults")
    view.add_argument("--duration", type=float, help="close after this many seconds (default: Ctrl-C)")
    view.set_defaults(run=cmd_view)

    simulate = commands.add_parser("simulate", help="run a scenario; write its log, figure and summary")
    simulate.add_argument("scenario", help="a built-in scenario name or a scenario YAML file")
    simulate.add_argument("--set", action="append", metavar="KEY=VALUE",
                          help="override a scenario field, e.g. controller.inertia=true (repeatable)")
    simulate.add_argument("--backend", choices=("sim", "stub"), help="station back-end (default: the scenario's)")
    simulate.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    simulate.add_argument("--json", help="write the summary JSON here (default: OUT/NAME.json)")
    simulate.add_argument("--out", help="directory for the log and figure (default: out/NAME)")
    simulate.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    simulate.set_defaults(run=cmd_simulate)

    evaluate = commands.add_parser("evaluate", help="workspace, maximum force, bandwidth and resolution of a device")
    evaluate.add_argument("device", choices=("five-link",))
    evaluate.add_argument("--params", help="YAML parameter file overriding the defaults")
    evaluate.add_argument("--json", help="also write the results here")
    evaluate.add_argument("--out", help="directory for the figures (default: out/evaluate)")
    evaluate.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    evaluate.set_defaults(run=cmd_evaluate)

    experiment = commands.add_parser("experiment", help="run one of the papers' experiments")
    experiment.add_argument("name", choices=("parasitic-force", "gravity-compensation", "force-display"),
                            help="parasitic-force: five-link, Fig. 10 of its paper; gravity-compensation: delta, "
                            "calibrated torques and an operator's manipulation (Figs. 10, 11); force-display: "
                            "delta, 6 N with combined compensation (Fig. 12)")
    experiment.add_argument("--json", help="also write the results here")
    experiment.add_argument("--out", help="directory for the figures (default: out/NAME)")
    experiment.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    experiment.add_argument("--grid", help="delta experiments: the passive-fitted calibration grid for the combined "
                            "compensation (default: calibrate the region the experiment uses)")
    experiment.add_argument("--workers", type=int, help="delta experiments: calibration worker processes (default 2)")
    experiment.set_defaults(run=cmd_experiment)

    report = commands.add_parser("report", help="evaluate the built-in devices and write DIR/index.html")
    report.add_argument("--out", default="out/report", help="report directory (default: out/report)")
    report.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    report.set_defaults(run=cmd_report)

    optimize = commands.add_parser("optimize-passive",
                                   help="multi-objective GA for passive gravity compensation (counterweights)")
    optimize.add_argument("device", choices=DEVICES)
    optimize.add_argument("--params", help="YAML parameter file overriding the defaults")
    optimize.add_argument("--json", help="also write the results here")
    optimize.add_argument("--out", help="directory for the figures (default: out/optimize-passive-DEVICE)")
    optimize.add_argument("--seed", type=int, default=0, help="the GA's random seed")
    optimize.add_argument("--vary-lever", action="store_true",
                          help="delta: also vary the leverage ratio and the counterweight mass")
    optimize.set_defaults(run=cmd_optimize_passive)

    calibrate = commands.add_parser("calibrate", help="calibrate the holding forces on a grid of the workspace")
    calibrate.add_argument("device", choices=DEVICES)
    spacing = DELTA["grid_spacing_m"].value  # the delta paper's grid
    calibrate.add_argument("--spacing", type=float, default=spacing, help=f"grid spacing in m (default {spacing:g})")
    calibrate.add_argument("--method", choices=("model", "procedure"), default="model",
                           help="model: a static solve per vertex; procedure: drive the simulated device to "
                           "each vertex, hold it and record the motor torques (default: model)")
    calibrate.add_argument("--params", help="YAML parameter file overriding the defaults")
    calibrate.add_argument("--out", help="grid file to write (default: out/DEVICE-grid-Dmm.npz)")
    calibrate.add_argument("--passive", choices=("on", "off"), default="off",
                           help="procedure, delta: with the counterweight mechanism fitted (default off)")
    calibrate.add_argument("--resume", action="store_true",
                           help="procedure: continue the interrupted calibration in --out")
    calibrate.add_argument("--workers", type=int, default=1, help="procedure: worker processes (default 1)")
    calibrate.add_argument("--move-s", type=float, default=2.0, help="procedure: move to a vertex, s (default 2)")
    calibrate.add_argument("--hold-s", type=float, default=1.0, help="procedure: hold at a vertex, s (default 1)")
    calibrate.add_argument("--average-s", type=float, default=0.5,
                           help="procedure: average the end of the hold over this long, s (default 0.5)")
    calibrate.set_defaults(run=cmd_calibrate)

    grid = commands.add_parser("grid", help="read a calibration grid file")
    grid.add_argument("action", choices=("info", "query"))
    grid.add_argument("file", help="a grid file written by hapticsim calibrate")
    grid.add_argument("--p", help="query: handle position X,Y,Z in m")
    grid.add_argument("--json", action="store_true", help="print one JSON object")
    grid.set_defaults(run=cmd_grid)

    study = commands.add_parser("grid-study", help="largest interpolation error against grid spacing (Fig. 8)")
    study.add_argument("device", choices=DEVICES)
    study.add_argument("--params", help="YAML parameter file overriding the defaults")
    study.add_argument("--spacings", help="comma-separated spacings in m (default 0.005 to 0.04 for the delta, "
                       "0.01 to 0.06 for the five-link device)")
    study.add_argument("--json", help="also write the results here")
    study.add_argument("--out", help="directory for the figure (default: out/grid-study)")
    study.set_defaults(run=cmd_grid_study)

    bench = commands.add_parser("bench", help="benchmark the control loop and the closed-loop simulation")
    bench.add_argument("--json", help="also write the results here")
    bench.set_defaults(run=cmd_bench)
    return parser


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.run(args)
    except ValueError as error:
        print(f"hapticsim: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # the reader went away (`hapticsim ... | head`): not an error of ours
        sys.stderr = open(os.devnull, "w")
        return 0


if __name__ == "__main__":
    sys.exit(main())
