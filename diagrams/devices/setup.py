"""A device bound to its parameters once: DeviceSetup, what every run, study and tool starts a device from.

`Device.setup(params, ...)` (device.py) returns one. It holds the parameter set of the simulated device,
that of the controller's model (the same unless a scenario names another), whether the counterweight
mechanism is fitted, the controller-side model, the configuration the device starts from and, once its
station is built, the mechanism in that station's plant. Its methods need no parameters or model again.

A DeviceSetup builds one station: its mechanism goes into that station's plant, which is the plant its
set_initial_state and true_* readings refer to. Start the device again for a second station.
"""

from abc import ABC, abstractmethod
from functools import cached_property

import numpy as np
from pydrake.systems.framework import Diagram

from hapticsim.diagrams.common.grid_file import CalibrationGrid
from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.control.controller_model import ControllerModel
from hapticsim.diagrams.control.force_controller import make_force_controller
from hapticsim.diagrams.control.grid_gravity import grid_gravity_compensator
from hapticsim.diagrams.devices.gravity_parameters import GravityParameters
from hapticsim.diagrams.devices.mechanism import DeviceMechanism
from hapticsim.hardware.station import Station, make_station


class DeviceSetup(ABC):
    """One device with one parameter set, one model and one start; a subclass per device.

    Args:
        device: the Device (its name, motors, registry entries).
        params: the simulated device's parameter set (what the plant is built from).
        controller_params: the controller model's parameter set; None: params.
        passive: the delta device's counterweight mechanism fitted (ValueError for a device without one).
        initial_q: the configuration's angles (rad), for a device that starts from angles; () for home.
        initial_position: the handle position (m) to start at, for a device that starts from one; () for home.
    """

    def __init__(self, device, params, *, controller_params=None, passive: bool = False, initial_q=(),
                 initial_position=()):
        self.device, self.params, self.passive = device, params, bool(passive)
        self.controller_params = params if controller_params is None else controller_params
        self.model = self._make_model(self.controller_params)  # the controller-side model
        self._start = (initial_q, initial_position)
        self.mechanism: DeviceMechanism | None = None  # the device in its station's plant, once built
        self.built_station: Station | None = None

    def __repr__(self) -> str:
        return f"<{type(self).__name__} of {self.device.name!r}>"

    @property
    def num_motors(self) -> int:
        return self.device.num_motors

    # What each device gives

    @abstractmethod
    def _make_model(self, params):
        """The controller-side model of params (with the counterweights if self.passive)."""

    @abstractmethod
    def _start_configuration(self, initial_q, initial_position) -> np.ndarray:
        """The configuration to start from; empty values mean home. ValueError for a value the device does not
        take, or one out of its reach or joint limits."""

    @abstractmethod
    def _new_mechanism(self) -> DeviceMechanism:
        """A new mechanism of the simulated device's parameters (and counterweights), for one plant."""

    @abstractmethod
    def _handle_position_at(self, configuration) -> np.ndarray:
        """The handle position (m) at a configuration."""

    @abstractmethod
    def controller_model(self) -> ControllerModel:
        """The chain's model of the device (new systems at every call: one chain each)."""

    @abstractmethod
    def handle_position(self, motor_angles) -> np.ndarray:
        """Forward kinematics of the controller's model: the handle position (3, m) at these motor angles
        (rad). A bound method fit for the 1 kHz path; it may raise ValueError for angles with no configuration."""

    @abstractmethod
    def force_map(self, motor_angles) -> np.ndarray:
        """(num_motors, 3): the motor torques (N*m per N) that make the handle push with a force F."""

    @abstractmethod
    def motor_constants(self) -> tuple[np.ndarray, np.ndarray]:
        """(K (num_motors,) N*m/A, G (num_motors,)): the simulated device's torque constants and gear ratios."""

    @abstractmethod
    def home_configuration(self) -> np.ndarray:
        """Where the device starts when nothing names a start."""

    @abstractmethod
    def configuration_at(self, handle_position) -> np.ndarray | None:
        """Inverse kinematics: the configuration with the handle at handle_position (m); None out of reach."""

    def reaches(self, handle_positions) -> np.ndarray:
        """bool (N,): which of the handle positions (N, 3) m configuration_at reaches. A device with a batch
        inverse kinematics answers for all of them at once (a workspace search asks for thousands)."""
        return np.array([self.configuration_at(p) is not None for p in np.asarray(handle_positions, dtype=float)],
                        dtype=bool)

    @abstractmethod
    def motor_angles_at(self, configuration) -> np.ndarray:
        """The motor angles (rad) at a configuration."""

    # The start

    @cached_property
    def configuration(self) -> np.ndarray:
        """The configuration a run starts from, in the device's own terms (device.py); ValueError if the start
        asked for is out of reach. Found when first asked (a delta's home is a search of its workspace)."""
        return self._start_configuration(*self._start)

    @property
    def initial_motor_angles(self) -> np.ndarray:
        return self.motor_angles_at(self.configuration)

    @property
    def initial_handle_position(self) -> np.ndarray:
        """The handle position (m) at the start."""
        return self._handle_position_at(self.configuration)

    # The controller and the station

    def controller(self, config: ControllerConfig, *, supervised: bool = True) -> Diagram:
        """The force-control Diagram (force_controller.py) on this device's model, with the gravity grid
        config.gravity_grid names (checked to be of this device, parameter set and counterweight choice).

        supervised=False: no safety layer, for `hapticsim bench` alone."""
        model = self.controller_model()
        grid = grid_gravity_compensator(
            config, self.device.name, self.controller_params, passive=self.passive, num_motors=self.num_motors,
            position_of=model.handle_position, force_to_torque=model.force_to_torque,
            model_gravity=model.gravity_torque, has_passive_compensation=self.device.has_passive_compensation)
        name = self.device.name.replace("-", "_") + "_controller"
        return make_force_controller(name, config, model, grid_gravity=grid, supervised=supervised)

    def station(self, backend, test_bed, control_period: float, *, anchor_position=None,
                geometry: bool = False) -> Station:
        """The device's station on this back-end, with the test bed anchored at anchor_position (m; default
        the handle at the start); geometry: a SceneGraph in the simulated plant, for a visualizer."""
        if self.built_station is not None:
            raise ValueError(f"this setup of the {self.device.name} device has its station already; "
                             "start the device again for another")
        self.mechanism = self._new_mechanism()
        anchor = self.initial_handle_position if anchor_position is None else anchor_position
        self.built_station = make_station(
            backend, num_motors=self.num_motors, control_period=control_period, mechanism=self.mechanism,
            attachment=test_bed, anchor_position=anchor, initial_angles=self.initial_motor_angles,
            device_name=self.device.name, geometry=geometry)
        return self.built_station

    def set_initial_state(self, root_context, configuration=None) -> None:
        """The station's plant at rest at configuration (default the start), loops closed; nothing for a
        station without a plant. root_context: a context of any diagram that holds the station."""
        plant_holder = self.built_station.mechanism if self.built_station is not None else None
        if plant_holder is None:
            return
        plant = plant_holder.plant
        plant_context = plant.GetMyMutableContextFromRoot(root_context)
        at = self.configuration if configuration is None else configuration
        plant.SetPositions(plant_context, self.mechanism.positions_at(plant, at))
        plant.SetVelocities(plant_context, np.zeros(plant.num_velocities()))

    def true_motor_angles(self, q) -> np.ndarray:
        """The motor angles (rad) in the station's plant position vector q."""
        return self.mechanism.motor_angles(self.built_station.mechanism.plant, q)

    def true_handle_position(self, q) -> np.ndarray:
        """The handle position (m) of the station's plant at position vector q."""
        return self.mechanism.handle_position(self.built_station.mechanism.plant, q)

    # Studies of the parameter set as a whole (the simulated device's parameters and counterweight choice)

    @abstractmethod
    def model_calibration(self, spacing: float) -> CalibrationGrid:
        """The `model` calibration grid: the holding forces and torques at every vertex it can reach
        (away from singularities), from the model alone."""

    @abstractmethod
    def holding_forces(self, points) -> tuple[np.ndarray, np.ndarray]:
        """The handle forces that hold the device still at many handle positions (N, 3) m, from its statics.

        (forces (N, 3) N, ok (N,) bool); rows not ok (out of reach, singular) are NaN.
        """

    def gravity_parameters(self) -> GravityParameters:
        """The standard gravity parameters (mass moments) of the parameter set, with the counterweight
        mechanism's if passive (`hapticsim identify`; devices/gravity_parameters.py)."""
        raise ValueError(f"the {self.device.name} device has no gravity identification")

    def gravity_torques(self, values, handle_positions) -> tuple[np.ndarray, np.ndarray]:
        """The motor torques that hold the device still at many handle positions (N, 3) m, its gravity
        parameters set to values (the kinematics from the parameter set); linear in values.

        (torques (N, num_motors) N*m, ok (N,) bool); rows not ok (out of reach) are NaN. The torques are
        those a calibration records (for a redundant device, the minimum-norm ones).
        """
        raise ValueError(f"the {self.device.name} device has no gravity identification")

    def with_gravity_parameters(self, values):
        """A parameter set like this one whose gravity parameters are values (only free ones may differ).

        Raises ValueError if values asks for what no physical parameter set has (a negative mass or
        centre-of-mass distance where the device requires one that is not).
        """
        raise ValueError(f"the {self.device.name} device has no gravity identification")

    def inspect(self, configuration=None, *, allow_unreachable: bool = False) -> dict:
        """Kinematics, statics and dynamics at a configuration (None: home), as JSON-ready values
        (`hapticsim inspect`)."""
        raise ValueError(f"the {self.device.name} device has no inspection")

    def format_inspection(self, report: dict) -> str:
        """inspect()'s report as text for a terminal."""
        raise ValueError(f"the {self.device.name} device has no inspection")

    def view(self, duration: float | None = None) -> None:
        """Serves the mechanism in Meshcat with sliders, until Ctrl-C or duration (s) (`hapticsim view`)."""
        raise ValueError(f"the {self.device.name} device has no viewer")
