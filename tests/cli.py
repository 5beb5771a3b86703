"""Running the `hapticsim` command line from tests.

`run_cli` calls the CLI's main(argv) in this process, as the console script would, and captures what it
prints: fast, and a failure shows the library's traceback. `run_installed` runs the installed
`hapticsim` command in a child process, for the few end-to-end tests of the command itself.
"""

import contextlib
import io
import subprocess
from dataclasses import dataclass

from hapticsim.diagrams.app.cli import main


@dataclass
class CliResult:
    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str) -> CliResult:
    """main([*args]) in-process; exit status, stdout and stderr as a child process would give them."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exit_:  # argparse's --help and --version
            code = exit_.code if isinstance(exit_.code, int) else 0
    return CliResult(code, out.getvalue(), err.getvalue())


def run_installed(*args: str, timeout: float = 600) -> CliResult:
    """The installed `hapticsim` command in a child process (bounded in time)."""
    result = subprocess.run(["hapticsim", *map(str, args)], capture_output=True, text=True, timeout=timeout)
    return CliResult(result.returncode, result.stdout, result.stderr)
