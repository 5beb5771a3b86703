"""The `hapticsim` command line: a thin layer over the library.

Each subcommand parses its flags, calls library functions and prints. A UserInputError (or a bad flag)
becomes one line on stderr and exit status 2; nothing else is caught.
"""

import argparse
import json
import sys

import numpy as np

from hapticsim.diagrams.errors import UserInputError

DEVICES = ("five-link",)


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line, like every other user error."""

    def error(self, message):
        raise UserInputError(message)


def _floats(text: str, count: int, name: str) -> np.ndarray:
    parts = text.split(",")
    try:
        values = np.array([float(x) for x in parts])
    except ValueError:
        raise UserInputError(f"{name} must be {count} comma-separated numbers (got {text!r})") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise UserInputError(f"{name} must be {count} comma-separated finite numbers (got {text!r})")
    return values


def _device_parameters(device: str, path):
    from hapticsim.diagrams.five_link.parameters import load_five_link_parameters

    if device == "five-link":
        return load_five_link_parameters(path)
    raise UserInputError(f"unknown device {device!r}; choose from {', '.join(DEVICES)}")


def cmd_inspect(args) -> int:
    from hapticsim.diagrams.five_link.inspection import inspect_five_link, format_inspection

    params = _device_parameters(args.device, args.params)
    q = _floats(args.q, 3, "--q") if args.q is not None else None
    report = inspect_five_link(params, q)
    print(json.dumps(report, indent=2) if args.json else format_inspection(report))
    return 0


def cmd_params(args) -> int:
    from hapticsim.diagrams.five_link.parameters import default_parameters_text

    _device_parameters(args.device, None)
    sys.stdout.write(default_parameters_text())
    return 0


def cmd_view(args) -> int:
    from hapticsim.diagrams.five_link.viewer import view_five_link

    params = _device_parameters(args.device, args.params)
    view_five_link(params, duration=args.duration)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hapticsim", description="Models and evaluations of 3-DOF haptic devices.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    inspect = commands.add_parser("inspect", help="kinematics and dynamics of a device at a configuration")
    inspect.add_argument("device", choices=DEVICES)
    inspect.add_argument("--q", help="joint angles theta1,theta2,theta3 in rad (default: mid-range)")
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
    return parser


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.run(args)
    except UserInputError as error:
        print(f"hapticsim: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
