"""The public API: `import hapticsim` names the library's entry points, resolved on first use."""

import re
import subprocess
import sys
import textwrap
from importlib.metadata import version

import pytest

import hapticsim
from hapticsim.diagrams import devices
from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.scenarios import scenario
from hapticsim.diagrams.simulation import run


def test_version_is_the_distributions():
    assert hapticsim.__version__ == version("hapticsim")


def test_names_are_the_library_objects():
    assert hapticsim.devices is devices
    assert hapticsim.build_diagram is run.build_scenario
    assert hapticsim.simulate is run.simulate
    assert hapticsim.summarize is run.summarize
    assert hapticsim.SimulationLog is run.SimulationLog
    assert hapticsim.SimulationInterrupted is run.SimulationInterrupted
    assert hapticsim.load_scenario is scenario.load_scenario
    assert hapticsim.builtin_scenario_names is scenario.builtin_scenario_names
    assert hapticsim.Scenario is scenario.Scenario
    assert hapticsim.ControllerConfig is ControllerConfig


def test_every_listed_name_resolves_and_is_listed_by_dir():
    for name in hapticsim.__all__:
        assert getattr(hapticsim, name) is not None
        assert name in dir(hapticsim)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'simulation_log'"):
        hapticsim.simulation_log  # noqa: B018


def test_import_is_light():
    # The command line and worker processes import hapticsim.<subpackage>, which runs the package's
    # __init__ first: it must not load the simulation stack.
    code = "import sys, hapticsim; print('pydrake' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_docstring_example_runs():
    # The indented block of the module docstring, as written there.
    example = textwrap.dedent(re.search(r"\n((?:    .+\n)(?:    .*\n|\n)*)", hapticsim.__doc__).group(1))
    namespace = {}
    exec(example, namespace)
    assert namespace["log"].time[-1] == pytest.approx(0.5)
    assert "digraph" in namespace["built"].diagram.GetGraphvizString()
