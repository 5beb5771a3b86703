"""The `hapticsim` command line: a thin layer over the library.

Each subcommand parses its flags, calls library functions and prints. A bad flag, and the ValueError with
which the library refuses input (InputFileError for a file), becomes one line on stderr and exit status
2; nothing else is caught.
"""

import argparse
import importlib
import os
import re
import sys

from hapticsim.diagrams.app.cli_support import seconds
from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.devices import DEVICES
from hapticsim.diagrams.scenarios.builtin import check_scenario_argument

RECORD_HELP = ("record the run as MCAP: ROS 2 messages on CRTK topics, one per control period, for Foxglove "
               "or ros2 bag play (docs/recording.md)")
PARAMS_HELP = "YAML parameter file overriding the defaults, or a built-in set: paper-fit (docs/paper_fit.md)"

# A value that starts like a negative number: -0.2,0.6,-0.1 (a vector flag), -5, -.5, -1e6, -inf.
_NEGATIVE_VALUE = re.compile(r"-(\.?\d|inf|nan)", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line, like every other user error, and a flag's value may be negative.

    argparse takes `--q -0.2,0.6,-0.1` for two options (it knows only plain numbers such as -0.2 as values), so
    an option that takes one value and is followed by what starts like a negative number is given it as
    `--q=-0.2,0.6,-0.1`, the spelling argparse always reads as one value. No option of ours looks like a number.
    """

    def __init__(self, *args, **kwargs):
        self._one_value_options, self._long_options = set(), set()  # before --help is added
        super().__init__(*args, **kwargs)

    def add_argument(self, *args, **kwargs):
        action = super().add_argument(*args, **kwargs)
        self._long_options.update(o for o in action.option_strings if o.startswith("--"))
        if action.option_strings and action.nargs is None:
            self._one_value_options.update(action.option_strings)
        return action

    def parse_known_args(self, args=None, namespace=None):
        args = list(sys.argv[1:] if args is None else args)
        joined = []
        for i, arg in enumerate(args):
            if arg == "--":
                return super().parse_known_args(joined + args[i:], namespace)
            if joined and joined[-1] is not None and self._takes_one_value(joined[-1]) and _NEGATIVE_VALUE.match(arg):
                joined[-1] = f"{joined[-1]}={arg}"
                joined.append(None)  # this value is taken: the next one is not joined to it
                continue
            joined.append(arg)
        return super().parse_known_args([a for a in joined if a is not None], namespace)

    def _takes_one_value(self, arg: str) -> bool:
        """arg names an option of this parser that takes one value (a unique prefix of a long one counts)."""
        if arg in self._one_value_options:
            return True
        prefixed = [o for o in self._long_options if o.startswith(arg)] if self.allow_abbrev and arg.startswith("--") else []
        return len(prefixed) == 1 and prefixed[0] in self._one_value_options

    def error(self, message):
        raise ValueError(message)


class _Version(argparse.Action):
    """--version: the installed metadata is read only when asked for (it costs a tenth of a second)."""

    def __call__(self, parser, namespace, values, option_string=None):
        import importlib.metadata

        print(f"hapticsim {importlib.metadata.version('hapticsim')}")
        parser.exit()


def scenario_argument(text: str) -> str:
    """argparse type of a scenario argument: a built-in name or a .yaml file, checked before any model loads."""
    try:
        check_scenario_argument(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return text


def _command(where: str):
    """The function "module:function" names in diagrams/app: a command's module is imported only to run it,
    so that --help and a mistaken flag cost no pydrake, scipy or model (each loads in about a second)."""
    module, function = where.split(":")
    return getattr(importlib.import_module(f"hapticsim.diagrams.app.{module}"), function)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hapticsim", description="Models and evaluations of 3-DOF haptic devices.")
    parser.add_argument("--version", action=_Version, nargs=0, help="show the installed version and exit")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    inspect = commands.add_parser("inspect", help="kinematics and dynamics of a device at a configuration")
    inspect.add_argument("device", choices=DEVICES)
    inspect.add_argument("--q", help="five-link: joint angles theta1,theta2,theta3 in rad (default: mid-range)")
    inspect.add_argument("--p", help="delta: platform position X,Y,Z in m (default: home)")
    inspect.add_argument("--passive", choices=("on", "off"),
                         help="delta: with the counterweight mechanism's constant upward force (default off)")
    inspect.add_argument("--params", help=PARAMS_HELP)
    inspect.add_argument("--json", action="store_true", help="print one JSON object")
    inspect.set_defaults(run="device_commands:cmd_inspect")

    params = commands.add_parser("params", help="print a device's default parameter file")
    params.add_argument("device", choices=DEVICES)
    params.set_defaults(run="device_commands:cmd_params")

    scenarios = commands.add_parser("scenarios", help="list the built-in scenarios, or print one as a file to copy")
    scenarios.add_argument("name", nargs="?", help="print this built-in scenario's YAML (a scenario file)")
    scenarios.set_defaults(run="device_commands:cmd_scenarios")

    view = commands.add_parser("view", help="show the mechanism in Meshcat, with angle sliders")
    view.add_argument("device", choices=DEVICES)
    view.add_argument("--params", help=PARAMS_HELP)
    view.add_argument("--duration", type=seconds, help="close after this many seconds (default: Ctrl-C)")
    view.set_defaults(run="device_commands:cmd_view")

    simulate = commands.add_parser("simulate", help="run a scenario; write its log, figure and summary")
    simulate.add_argument("scenario", type=scenario_argument, help="a built-in scenario name or a scenario YAML file")
    simulate.add_argument("--set", action="append", metavar="KEY=VALUE",
                          help="override a scenario field, e.g. controller.inertia=true (repeatable)")
    simulate.add_argument("--backend", choices=("sim", "stub"), help="station back-end (default: the scenario's)")
    simulate.add_argument("--duration", type=seconds, help="simulated seconds (default: the scenario's); Ctrl-C "
                          "stops the run and still writes the log and summary up to then, marked interrupted")
    simulate.add_argument("--json", help="write the summary JSON here (default: OUT/NAME.json)")
    simulate.add_argument("--out", help="directory for the log and figure (default: out/NAME)")
    simulate.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat (its URL on stderr)")
    simulate.add_argument("--replay", metavar="FILE.html", help="record the run (the mechanism, the handle and "
                          "the wall or sphere; a teleoperation's remote robot beside them) as a Meshcat animation "
                          "in one HTML page, playable offline")
    simulate.add_argument("--record", metavar="FILE.mcap", help=RECORD_HELP)
    simulate.set_defaults(run="device_commands:cmd_simulate")

    convert = commands.add_parser("convert", help="a log written by simulate or run (DIR/NAME.npz) as an MCAP "
                                  "recording of ROS 2 messages on CRTK topics (docs/recording.md)")
    convert.add_argument("log", help="the log file, DIR/NAME.npz")
    convert.add_argument("--to", required=True, metavar="FILE.mcap", help="the recording to write")
    convert.set_defaults(run="device_commands:cmd_convert")

    evaluate = commands.add_parser("evaluate", help="workspace, maximum force, bandwidth and resolution of a device")
    evaluate.add_argument("device", choices=("five-link",))
    evaluate.add_argument("--params", help=PARAMS_HELP)
    evaluate.add_argument("--json", help="also write the results here")
    evaluate.add_argument("--out", help="directory for the figures (default: out/evaluate)")
    evaluate.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    evaluate.add_argument("--scenario", type=scenario_argument, help="the clamped-handle scenario of the bandwidth, resolution and force "
                          "sweep (default five-link-force-display; five-link-force-display-paper-fit: the paper-fit "
                          "device's clamp)")
    evaluate.set_defaults(run="study_commands:cmd_evaluate")

    experiment = commands.add_parser("experiment", help="run one of the papers' experiments")
    experiment.add_argument("name", choices=("parasitic-force", "gravity-compensation", "force-display",
                                             "identified-compensation", "z-width", "teleoperation"),
                            help="parasitic-force: five-link, Fig. 10 of its paper; gravity-compensation: delta, "
                            "calibrated torques and an operator's manipulation (Figs. 10, 11); force-display: "
                            "delta, 6 N with combined compensation (Fig. 12); identified-compensation: delta, the "
                            "drawing's model, the identified model and the grid under the operator's hand, "
                            "inside and outside the grid, and the vertex-count curve; z-width DEVICE: the walls "
                            "a device displays stably; teleoperation DEVICE: the device as the master of a remote "
                            "robot over a delayed channel, each architecture's stability and transparency")
    experiment.add_argument("device", nargs="?", choices=DEVICES, help="z-width, teleoperation: the device")
    experiment.add_argument("--json", help="also write the results here")
    experiment.add_argument("--out", help="directory for the figures (default: out/NAME)")
    experiment.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    experiment.add_argument("--params", help="parasitic-force, gravity-compensation, force-display: the device's "
                            "parameter file, or a built-in set (paper-fit)")
    experiment.add_argument("--scenario", type=scenario_argument, help="parasitic-force: the scenario to run, a built-in name or a YAML "
                            "file with a LinearStage test bed (default five-link-parasitic-force; "
                            "five-link-parasitic-force-paper-fit: the paper-fit device and settings)")
    experiment.add_argument("--grid", help="delta experiments: the passive-fitted calibration grid for the combined "
                            "compensation (default: calibrate the region the experiment uses)")
    experiment.add_argument("--workers", type=int, help="delta experiments: calibration worker processes (default 2); "
                            "z-width: simulation processes (default 1); teleoperation: (default 2, or 1 on one core)")
    experiment.add_argument("--dask", metavar="ADDRESS|local:N", help="delta experiments: run the calibrations on "
                            "the Dask scheduler at ADDRESS, or on a local cluster of N processes (needs "
                            "hapticsim[cluster]); instead of --workers")
    experiment.set_defaults(run="study_commands:cmd_experiment")

    sheet = commands.add_parser("datasheet", help="a device's force, stable stiffness and damping, and workspace, "
                                "beside CHAI3D's commercial devices")
    sheet.add_argument("device", choices=DEVICES)
    sheet.add_argument("--json", help="also write the results here")
    sheet.add_argument("--quick", action="store_true", help="a coarse stiffness sweep, for a fast look")
    sheet.add_argument("--workers", type=int, help="simulation processes (default 1)")
    sheet.set_defaults(run="study_commands:cmd_datasheet")

    report = commands.add_parser("report", help="evaluate the built-in devices and write DIR/index.html")
    report.add_argument("--out", default="out/report", help="report directory (default: out/report)")
    report.add_argument("--quick", action="store_true", help="coarse settings, for a fast look")
    report.add_argument("--workers", type=int, help="sections run at once, each in its own process (default: the "
                        "machine's cores; 1: one after another)")
    report.add_argument("--dask", metavar="ADDRESS|local:N", help="run the sections' calibrations on the Dask "
                        "scheduler at ADDRESS, or on a local cluster of N processes (needs hapticsim[cluster]); the "
                        "sections still run here, --workers at once")
    report.set_defaults(run="study_commands:cmd_report")

    optimize = commands.add_parser("optimize-passive",
                                   help="multi-objective GA for passive gravity compensation (counterweights)")
    optimize.add_argument("device", choices=DEVICES)
    optimize.add_argument("--params", help=PARAMS_HELP)
    optimize.add_argument("--json", help="also write the results here")
    optimize.add_argument("--out", help="directory for the figures (default: out/optimize-passive-DEVICE)")
    optimize.add_argument("--seed", type=int, default=0, help="the GA's random seed")
    optimize.add_argument("--vary-lever", action="store_true",
                          help="delta: also vary the leverage ratio and the counterweight mass")
    optimize.set_defaults(run="study_commands:cmd_optimize_passive")

    calibrate = commands.add_parser("calibrate", help="calibrate the holding forces on a grid of the workspace")
    calibrate.add_argument("device", choices=DEVICES)
    spacing = DELTA["grid_spacing_m"].value  # the delta paper's grid
    calibrate.add_argument("--spacing", type=float, default=spacing, help=f"grid spacing in m (default {spacing:g})")
    calibrate.add_argument("--method", choices=("model", "procedure"), default="model",
                           help="model: a static solve per vertex; procedure: drive the simulated device to "
                           "each vertex, hold it and record the motor torques (default: model)")
    calibrate.add_argument("--params", help=PARAMS_HELP)
    calibrate.add_argument("--device-params", metavar="FILE",
                           help="procedure: simulate the device of this parameter file (other masses, the same "
                           "kinematics) while the calibrator knows only --params, as a real device differs from "
                           "its drawing; the grid is --params's (default: the device is --params)")
    calibrate.add_argument("--out", help="grid file to write (default: out/DEVICE-grid-Dmm.npz); a model grid "
                           "there is replaced, a procedure calibration (an hour's work) only with --overwrite")
    calibrate.add_argument("--passive", choices=("on", "off"),
                           help="procedure, delta: with the counterweight mechanism fitted (default off)")
    calibrate.add_argument("--resume", action="store_true",
                           help="procedure: continue the interrupted calibration in --out")
    calibrate.add_argument("--overwrite", action="store_true",
                           help="replace the procedure calibration, or the file that is not a grid, in --out")
    # The procedure's options default to None, so that one given with --method model is refused.
    calibrate.add_argument("--workers", type=int, help="procedure: worker processes (default 1)")
    calibrate.add_argument("--dask", metavar="ADDRESS|local:N", help="procedure: run on the Dask scheduler at "
                           "ADDRESS, or on a local cluster of N processes (needs hapticsim[cluster]); instead of "
                           "--workers")
    calibrate.add_argument("--move-s", type=seconds, help="procedure: move to a vertex, s (default 2)")
    calibrate.add_argument("--hold-s", type=seconds, help="procedure: hold at a vertex, s (default 1)")
    calibrate.add_argument("--average-s", type=seconds,
                           help="procedure: average the end of the hold over this long, s (default 0.5)")
    calibrate.set_defaults(run="calibration_commands:cmd_calibrate")

    grid = commands.add_parser("grid", help="read a calibration grid file")
    grid.add_argument("action", choices=("info", "query"))
    grid.add_argument("file", help="a grid file written by hapticsim calibrate")
    grid.add_argument("--p", help="query: handle position X,Y,Z in m")
    grid.add_argument("--json", action="store_true", help="print one JSON object")
    grid.set_defaults(run="calibration_commands:cmd_grid")

    study = commands.add_parser("grid-study", help="largest interpolation error against grid spacing (Fig. 8)")
    study.add_argument("device", choices=DEVICES)
    study.add_argument("--params", help=PARAMS_HELP)
    study.add_argument("--spacings", help="comma-separated spacings in m (default 0.005 to 0.04 for the delta, "
                       "0.01 to 0.06 for the five-link device)")
    study.add_argument("--json", help="also write the results here")
    study.add_argument("--out", help="directory for the figure (default: out/grid-study)")
    study.set_defaults(run="calibration_commands:cmd_grid_study")

    identify = commands.add_parser("identify", help="identify a device's gravity parameters from a calibration grid")
    identify.add_argument("device", choices=DEVICES)
    identify.add_argument("grid", help="a grid file written by hapticsim calibrate (model or procedure)")
    identify.add_argument("--params", help="the parameter file the grid was calibrated with (default: built-in)")
    identify.add_argument("--out", help="write the identified parameter set here (YAML, loads with --params)")
    identify.add_argument("--json", help="also write the results here")
    identify.add_argument("--folds", type=int, default=5, help="folds of the cross-validation (default 5)")
    identify.set_defaults(run="identification_commands:cmd_identify")

    safety = commands.add_parser("safety-check", help="inject faults into the simulated device: each detected, "
                                 "with its cause and latency; then a fuzz (exit 1 if a case fails)")
    safety.add_argument("device", choices=DEVICES)
    safety.add_argument("--json", help="also write the results here")
    safety.add_argument("--fuzz-ticks", type=int, default=100_000, help="control periods of the fuzz (default 100000)")
    safety.add_argument("--seed", type=int, default=0, help="the fuzz's random seed")
    safety.set_defaults(run="safety_commands:cmd_safety_check")

    _add_realtime_commands(commands)
    soak = commands.add_parser("soak", help="runs of `hapticsim emulate` + `hapticsim run` on this machine, "
                                 "each checked: how many last, why the others stop (docs/realtime.md)")
    soak.add_argument("device", choices=DEVICES)
    soak.add_argument("--runs", type=int, default=30, help="runs (default 30)")
    soak.add_argument("--duration", type=seconds, default=10.0, help="seconds per run (default 10)")
    soak.add_argument("--faults", metavar="SPEC", help="the emulator's --faults, e.g. drop=0.02")
    soak.add_argument("--load", action="store_true", help="a CPU-bound process on the runner's core throughout")
    soak.add_argument("--stall-ms", metavar="MS@EVERY", help="stop both processes for MS ms every EVERY s "
                        "(SIGSTOP / SIGCONT), e.g. 25@2")
    soak.add_argument("--probe", type=float, default=10.0, help="seconds of the stall probe before the runs "
                        "(default 10; 0: none)")
    soak.add_argument("--no-pin", action="store_true", help="leave the emulator and the runner where the "
                        "scheduler puts them (default: each on a core of its own)")
    soak.add_argument("--json", help="also write the summary here (after every run: an interrupted soak keeps "
                        "the runs it finished)")
    soak.set_defaults(run="soak_commands:cmd_soak")

    bench = commands.add_parser("bench", help="benchmark the control loop and the closed-loop simulation")
    bench.add_argument("--json", help="also write the results here")
    bench.set_defaults(run="study_commands:cmd_bench")
    return parser


def _add_realtime_commands(commands) -> None:
    emulate = commands.add_parser("emulate", help="the simulated device on the wall clock at 1 kHz, answering the "
                                  "link protocol (docs/protocol.md) until --duration or Ctrl-C")
    emulate.add_argument("device", choices=DEVICES)
    emulate.add_argument("--bind", default="127.0.0.1", metavar="ADDRESS",
                         help="address to listen on (default 127.0.0.1; any other is warned about)")
    emulate.add_argument("--port", type=int, default=0, help="UDP port (default 0: a free one; see --port-file)")
    emulate.add_argument("--port-file", help="write the port listened on to this file")
    emulate.add_argument("--faults", metavar="SPEC", help="faults on the link, e.g. drop=0.02,burst=25@2.0,delay=3ms,"
                         "duplicate=0.01,reorder=0.01,corrupt=0.01,freeze=1.0@3.0,crash@4.0 (docs/realtime.md)")
    emulate.add_argument("--duration", type=seconds, help="serve this many seconds (default: until Ctrl-C)")
    emulate.add_argument("--scenario", type=scenario_argument, help="start from this scenario's configuration, test bed and simulated "
                         "back-end (friction) (default: the device's hold scenario, five-link-hold or delta-hold)")
    emulate.add_argument("--seed", type=int, default=0, help="the faults' random seed")
    emulate.add_argument("--watchdog-ms", type=float, default=30.0,
                         help="no valid command for this long: currents zero, FAULT WATCHDOG (default 30; at "
                         "least one period, 1 ms, and counted in whole periods)")
    emulate.add_argument("--json", help="also write the emulator's summary here")
    emulate.add_argument("--normal-priority", action="store_true", help="do not ask for SCHED_FIFO scheduling")
    emulate.add_argument("--record", metavar="FILE.mcap", help="record the device's side (its readings, torques, "
                         "status) as MCAP on CRTK topics, each tick on the wall clock (docs/recording.md)")
    emulate.set_defaults(run="realtime_commands:cmd_emulate")

    run = commands.add_parser("run", help="run a scenario's controller in real time against a device over the link")
    run.add_argument("scenario", type=scenario_argument, help="a built-in scenario name or a scenario YAML file")
    run.add_argument("--device", metavar="udp://HOST:PORT", help="the device (or hapticsim emulate); default: the "
                     "url of the scenario's !Driver back-end")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scenario field (repeatable)")
    run.add_argument("--duration", type=seconds, help="seconds (default: the scenario's); Ctrl-C stops the run, "
                     "zeroes the currents and still writes the log and summary")
    run.add_argument("--pacing", choices=("deadline", "drake"), default="deadline",
                     help="deadline: a perf_counter deadline per period (default); drake: the Simulator's "
                     "target real-time rate (keeps worse time, docs/realtime.md)")
    run.add_argument("--json", help="write the summary JSON here (default: OUT/NAME.json)")
    run.add_argument("--out", help="directory for the log and figure (default: out/NAME-run)")
    run.add_argument("--normal-priority", action="store_true", help="do not ask for SCHED_FIFO scheduling")
    run.add_argument("--record", metavar="FILE.mcap", help=RECORD_HELP + "; stamped in wall time")
    run.set_defaults(run="realtime_commands:cmd_run")

    serve = commands.add_parser("serve", help="the device's closed loop at 1 kHz behind the Haply Inverse Service's "
                                "WebSocket protocol, for existing haptic applications (docs/haply.md)")
    serve.add_argument("device", choices=DEVICES)
    serve.add_argument("--scenario", type=scenario_argument, help="the scenario whose controller and simulated device "
                       "are served (default: the device's hold scenario, five-link-hold or delta-hold)")
    serve.add_argument("--protocol", choices=("haply",), default="haply",
                       help="haply: the Inverse Service's simulation channel, JSON over a WebSocket (default)")
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1, and ::1 beside "
                       "it; any other is warned about)")
    serve.add_argument("--port", type=int, default=10001, help="TCP port (default 10001, the Inverse Service's; "
                       "0: a free one, see --port-file)")
    serve.add_argument("--port-file", help="write the port listened on to this file")
    serve.add_argument("--duration", type=seconds, help="serve this many seconds (default: until Ctrl-C)")
    serve.add_argument("--json", help="write the summary JSON here (default: OUT/NAME.json)")
    serve.add_argument("--out", help="directory for the log and figure (default: out/NAME-serve)")
    serve.add_argument("--normal-priority", action="store_true", help="do not ask for SCHED_FIFO scheduling")
    serve.set_defaults(run="serve_commands:cmd_serve")

    probe = commands.add_parser("stall-probe", help="how long this machine stalls an empty 1 kHz loop at the "
                                "runner's priority: the noise under real-time figures (docs/realtime.md)")
    probe.add_argument("--duration", type=seconds, default=10.0, help="seconds (default 10)")
    probe.add_argument("--json", help="also write the result here")
    probe.add_argument("--normal-priority", action="store_true", help="do not ask for SCHED_FIFO scheduling")
    probe.set_defaults(run="realtime_commands:cmd_stall_probe")


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return _command(args.run)(args)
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
