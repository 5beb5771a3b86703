"""Scenarios: a typed dataclass per run, loaded from YAML; the built-in ones live in builtin_scenarios.yaml.

Swappable parts are tagged unions: the station back-end (`!SimulatedDevice {...}`, `!DriverStub
{...}` or `!Driver {url: udp://HOST:PORT}`, docs/protocol.md), the test bed (`!Free {}`,
`!ForceClamp {...}`, `!LinearStage {...}` or `!OperatorHand {...}`, fields and units in
diagrams/test_beds/) and the virtual environment (`!Wall`, `!Spring`, `!Sphere`, `!Field`, in
diagrams/rendering/environment.py). Unknown keys are refused.
"""

import copy
import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.common.parameter_files import first_line
from hapticsim.diagrams.common.yaml_files import check_against_schema, read_yaml_mapping
from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.devices import device_names, get_device
from hapticsim.diagrams.rendering.environment import Environment, Field, Sphere, Spring, Wall
from hapticsim.diagrams.scenarios.builtin import (
    builtin_scenario_names,
    builtin_scenarios_text,
    check_scenario_argument,
)
from hapticsim.diagrams.test_beds import ForceClamp, Free, LinearStage, OperatorHand, TestBed
from hapticsim.hardware.simulated_device import SimulatedDevice
from hapticsim.hardware.station import Backend


@dataclass
class Scenario:
    """One run of a device with its controller, station back-end and test bed."""

    device: str = "five-link"  # which device: a name in the device registry (diagrams/devices)
    parameters: str = ""  # device parameter file (YAML), "" for the built-in defaults
    # The controller's parameter file (YAML): the device as its controller's model knows it (the drawing's
    # masses, or an identified set; the same kinematics), when that is not the device itself; "" for parameters
    controller_parameters: str = ""
    initial_q: list[float] = field(default_factory=list)  # rad, the device's start angles (five-link: 3); [] for home
    initial_position: list[float] = field(default_factory=list)  # m, delta platform position at t = 0; [] for home
    duration: float = 5.0  # s, simulated time
    passive_compensation: bool = False  # delta: the counterweight mechanism (Section 3) in the plant and the model
    random_seed: int = 0  # seeds every random element of the run
    desired_force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # N, base frame
    desired_force_start: float = 0.0  # s, when desired_force is switched on (zero before)
    # Hz; 0: desired_force is held from desired_force_start; > 0: the command is the sine
    # desired_force * sin(2 pi f (t - desired_force_start)) from then on (below the controller's Nyquist)
    desired_force_frequency_hz: float = 0.0
    # A virtual environment (`!Wall {...}`, `!Spring {...}`, `!Sphere {...}`, `!Field {...}`;
    # diagrams/rendering/environment.py) rendered from the measured handle position: when given it replaces
    # desired_force (which must then stay zero, with no start time or frequency).
    environment: Environment | None = None
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    backend: Backend = field(default_factory=SimulatedDevice)
    test_bed: TestBed = field(default_factory=Free)

    def validate(self, name="scenario") -> "Scenario":
        try:
            if self.device not in device_names():
                raise ValueError(f"device must be one of {', '.join(device_names())} (got {self.device!r})")
            angles = get_device(self.device).initial_q_size
            if self.initial_q and angles and len(self.initial_q) != angles:
                raise ValueError(f"initial_q needs the {self.device} device's {angles} angles (got {len(self.initial_q)})")
            if self.initial_position and len(self.initial_position) != 3:
                raise ValueError(f"initial_position needs 3 coordinates in m (got {len(self.initial_position)})")
            if self.random_seed < 0:
                raise ValueError(f"random_seed must be a non-negative integer (got {self.random_seed})")
            if not (self.duration > 0 and math.isfinite(self.duration)):
                raise ValueError(f"duration must be positive (got {self.duration} s)")
            if len(self.desired_force) != 3 or not all(math.isfinite(f) for f in self.desired_force):
                raise ValueError(f"desired_force needs 3 finite values in N (got {self.desired_force})")
            self.controller.validate("controller")
            if self.environment is not None:
                self.environment.validate()
                if any(self.desired_force) or self.desired_force_start or self.desired_force_frequency_hz:
                    raise ValueError("an environment gives the desired force: leave desired_force, "
                                     "desired_force_start and desired_force_frequency_hz unset")
            nyquist = 0.5 / self.controller.period
            if not (math.isfinite(self.desired_force_frequency_hz) and 0 <= self.desired_force_frequency_hz < nyquist):
                raise ValueError(
                    f"desired_force_frequency_hz must lie in [0, {nyquist:g}) Hz, below the controller's "
                    f"Nyquist frequency (got {self.desired_force_frequency_hz})"
                )
            self.backend.validate()
            self.backend.check_control_period(self.controller.period)
            self.test_bed.validate()
            if self.test_bed.needs_plant and not self.backend.has_plant:
                raise ValueError(
                    f"a {type(self.test_bed).__name__} test bed needs the SimulatedDevice backend"
                )
        except ValueError as error:
            raise ValueError(f"{name}: {error}") from None
        return self


def load_scenario(name_or_path: str) -> tuple[str, Scenario]:
    """(name, scenario) for a built-in name or a YAML file; validated."""
    if check_scenario_argument(name_or_path):
        # A copy of the one loaded for this text: the caller may change what it is given.
        return name_or_path, copy.deepcopy(_builtin_scenario(builtin_scenarios_text(), name_or_path))
    path = Path(name_or_path)
    text, node = read_yaml_mapping(path, "scenario file")
    check_against_schema(node, Scenario, path)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as error:  # the loader raises several types; all mean a malformed file
        raise InputFileError(f"{path}: {first_line(error)}") from None
    return path.stem, scenario.validate(str(path))


@functools.lru_cache(maxsize=64)
def _builtin_scenario(text: str, name: str) -> Scenario:
    """The built-in scenario name of builtin_scenarios.yaml's text, validated; cached by the text, since the
    whole file is parsed for each scenario (some 25 ms) and a study loads its scenarios dozens of times."""
    return yaml_load_typed(schema=Scenario, data=text, child_name=name).validate(name)


__all__ = ["Scenario", "load_scenario", "builtin_scenario_names", "builtin_scenarios_text",
           "ForceClamp", "Free", "LinearStage", "OperatorHand", "Wall", "Spring", "Sphere", "Field"]
