"""The delta device bound to its parameters: its configuration is the platform position P_e (m), which is
also its handle position; its four motors drive alpha1, beta1, alpha2, beta2."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from hapticsim.diagrams.control.controller_model import ControllerModel
from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.calibration import calibrate_delta_by_model, delta_true_force_batch
from hapticsim.diagrams.devices.delta.controller import delta_controller_model
from hapticsim.diagrams.devices.delta.gravity_parameters import (
    delta_gravity_parameters,
    delta_gravity_torques,
    delta_with_gravity_parameters,
)
from hapticsim.diagrams.devices.delta.inspection import format_delta_inspection, home_position, inspect_delta
from hapticsim.diagrams.devices.delta.model import DeltaModel
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.plant import (
    ACTUATED_JOINTS,
    DeltaElements,
    actuated_angles,
    add_delta,
    consistent_positions,
    platform_position,
)
from hapticsim.diagrams.devices.delta.viewer import view_delta
from hapticsim.diagrams.devices.mechanism import DeviceMechanism
from hapticsim.diagrams.devices.setup import DeviceSetup
from hapticsim.hardware.station_backend import MountedMechanism


class DeltaMechanism(DeviceMechanism):
    """The delta device in a plant, loops closed, with the counterweight mechanism if passive."""

    def __init__(self, params: DeltaParameters, passive: bool = False):
        self.params, self.passive = params, passive
        self.elements: DeltaElements | None = None

    def add_to(self, plant: MultibodyPlant) -> MountedMechanism:
        params = self.params
        self.elements = elements = add_delta(plant, params, passive=self.passive)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -params.g])
        K, G = params.motor_constants()
        # A test bed holds the platform frame at P_e.
        return MountedMechanism(handle=elements.platform,
                                actuated_joints=[elements.joints[name] for name in ACTUATED_JOINTS],
                                torque_constant=K, gear_ratio=G)

    def positions_at(self, plant: MultibodyPlant, configuration) -> np.ndarray:
        return consistent_positions(plant, self.elements, configuration)

    def motor_angles(self, plant: MultibodyPlant, q) -> np.ndarray:
        return actuated_angles(self.elements, q)

    def handle_position(self, plant: MultibodyPlant, q) -> np.ndarray:
        return platform_position(self.elements, q)


class DeltaSetup(DeviceSetup):
    """The delta device with one parameter set (DeltaParameters); T = (J_a^T)^+, with its counterweight
    mechanism if passive."""

    def _make_model(self, params: DeltaParameters) -> DeltaModel:
        # The counterweights push the platform up with f_n = m_cw g / leverage (Section 3).
        f_n = params.counterweight_mass * params.g / params.leverage if self.passive else 0.0
        return DeltaModel(params, passive_force_N=f_n)

    def _start_configuration(self, initial_q, initial_position) -> np.ndarray:
        if len(initial_q):
            raise ValueError("the delta device starts at initial_position (m), not initial_q")
        if len(initial_position) not in (0, 3):
            raise ValueError(f"initial_position must be a point x, y, z in m (got {len(initial_position)} values)")
        p = np.asarray(initial_position, dtype=float) if len(initial_position) else self.home_configuration()
        if kinematics.inverse_kinematics(self.params, p) is None:
            raise ValueError(f"initial_position {p.tolist()} m is out of the delta device's reach")
        return p

    def _new_mechanism(self) -> DeltaMechanism:
        return DeltaMechanism(self.params, passive=self.passive)

    def _handle_position_at(self, configuration) -> np.ndarray:
        return np.asarray(configuration, dtype=float)

    def controller_model(self) -> ControllerModel:
        return delta_controller_model(self.model)

    def handle_position(self, motor_angles) -> np.ndarray:
        # The closure's Gauss-Newton solve, warm-started and remembered per reading: the controller's force
        # map at the same reading then costs nothing more.
        return self.model.platform_position(motor_angles)

    def force_map(self, motor_angles) -> np.ndarray:
        return self.model.force_to_torque(motor_angles)

    def motor_constants(self) -> tuple[np.ndarray, np.ndarray]:
        return self.params.motor_constants()

    def home_configuration(self) -> np.ndarray:
        return home_position(self.params)

    def configuration_at(self, handle_position) -> np.ndarray | None:
        if kinematics.inverse_kinematics(self.params, handle_position) is None:
            return None
        return np.asarray(handle_position, dtype=float)

    def reaches(self, handle_positions) -> np.ndarray:
        return kinematics.inverse_kinematics_batch(self.params, handle_positions)[1]

    def motor_angles_at(self, configuration) -> np.ndarray:
        return kinematics.inverse_kinematics(self.params, configuration)[:, :2].ravel()

    def model_calibration(self, spacing: float):
        return calibrate_delta_by_model(self.params, spacing)

    def holding_forces(self, points) -> tuple[np.ndarray, np.ndarray]:
        return delta_true_force_batch(self.params, points)

    def gravity_parameters(self):
        return delta_gravity_parameters(self.params, passive=self.passive)

    def gravity_torques(self, values, handle_positions):
        return delta_gravity_torques(self.params, values, handle_positions, passive=self.passive)

    def with_gravity_parameters(self, values) -> DeltaParameters:
        return delta_with_gravity_parameters(self.params, values, passive=self.passive)

    def inspect(self, configuration=None, *, allow_unreachable: bool = False) -> dict:
        return inspect_delta(self.params, configuration, allow_unreachable=allow_unreachable, passive=self.passive)

    def format_inspection(self, report: dict) -> str:
        return format_delta_inspection(report)

    def view(self, duration: float | None = None) -> None:
        view_delta(self.params, duration=duration)
