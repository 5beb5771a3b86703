"""The five-link device bound to its parameters: its configuration is the joint angles theta (rad), which
are also its motor angles (the motors drive theta1, theta2, theta3 through cables)."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from hapticsim.diagrams.control.controller_model import ControllerModel
from hapticsim.diagrams.devices.five_link.calibration import calibrate_five_link_by_model, five_link_true_force_batch
from hapticsim.diagrams.devices.five_link.controller import five_link_controller_model
from hapticsim.diagrams.devices.five_link.gravity_parameters import (
    five_link_gravity_parameters,
    five_link_gravity_torques,
    five_link_with_gravity_parameters,
)
from hapticsim.diagrams.devices.five_link.inspection import format_inspection, inspect_five_link
from hapticsim.diagrams.devices.five_link.kinematics import five_link_inverse_kinematics_batch
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.diagrams.devices.five_link.plant import (
    ACTUATED_JOINTS,
    FiveLinkElements,
    actuated_angles,
    add_five_link,
    consistent_positions,
)
from hapticsim.diagrams.devices.five_link.viewer import view_five_link
from hapticsim.diagrams.devices.mechanism import DeviceMechanism
from hapticsim.diagrams.devices.setup import DeviceSetup
from hapticsim.hardware.station_backend import MountedMechanism


class FiveLinkMechanism(DeviceMechanism):
    """The five-link device in a plant, its parallelogram closed by a ball constraint; elements once added."""

    def __init__(self, params: FiveLinkParameters):
        self.params = params
        self.elements: FiveLinkElements | None = None
        self._kinematics: FiveLinkModel | None = None

    def add_to(self, plant: MultibodyPlant) -> MountedMechanism:
        params = self.params
        self.elements = elements = add_five_link(plant, params, joint_limits=True)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -params.g])
        return MountedMechanism(handle=elements.handle,
                                actuated_joints=[elements.joints[name] for name in ACTUATED_JOINTS],
                                torque_constant=np.asarray(params.K, dtype=float),
                                gear_ratio=np.asarray(params.G, dtype=float))

    def positions_at(self, plant: MultibodyPlant, configuration) -> np.ndarray:
        return consistent_positions(plant, self.elements, configuration)

    def motor_angles(self, plant: MultibodyPlant, q) -> np.ndarray:
        return actuated_angles(plant, self.elements, q)

    def handle_position(self, plant: MultibodyPlant, q) -> np.ndarray:
        # The loop is closed: the handle is where the true joint angles alone put it (the closed-chain
        # kinematics of this mechanism's own parameters, built when first asked).
        if self._kinematics is None:
            self._kinematics = FiveLinkModel(self.params)
        return self._kinematics.handle_position(self.motor_angles(plant, q))


class FiveLinkSetup(DeviceSetup):
    """The five-link device with one parameter set (FiveLinkParameters); T = J(theta)^T."""

    def _make_model(self, params: FiveLinkParameters) -> FiveLinkModel:
        if self.passive:
            raise ValueError("passive_compensation is the delta device's counterweight mechanism; the "
                             "five-link device's counterbalances are in its parameters (M_BC, M_BD)")
        return FiveLinkModel(params)

    def _start_configuration(self, initial_q, initial_position) -> np.ndarray:
        if len(initial_position):
            raise ValueError("initial_position is for the delta device; the five-link device starts at initial_q")
        if len(initial_q) not in (0, 3):
            raise ValueError(f"initial_q must have the five-link device's 3 joint angles (got {len(initial_q)})")
        q = np.asarray(initial_q, dtype=float) if len(initial_q) else self.home_configuration()
        violations = self.params.limit_violations(q)
        if violations:
            raise ValueError(f"initial_q outside the joint limits: {'; '.join(violations)}")
        return q

    def _new_mechanism(self) -> FiveLinkMechanism:
        return FiveLinkMechanism(self.params)

    def _handle_position_at(self, configuration) -> np.ndarray:
        return self.model.handle_position(configuration)

    def controller_model(self) -> ControllerModel:
        return five_link_controller_model(self.controller_params, self.model)

    def handle_position(self, motor_angles) -> np.ndarray:
        return self.model.handle_position(motor_angles)

    def force_map(self, motor_angles) -> np.ndarray:
        return self.model.jacobian(motor_angles).T

    def motor_constants(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.params.K, dtype=float), np.asarray(self.params.G, dtype=float)

    def home_configuration(self) -> np.ndarray:
        return self.params.home_configuration()

    def configuration_at(self, handle_position) -> np.ndarray | None:
        theta, ok = five_link_inverse_kinematics_batch(self.params, np.asarray(handle_position, dtype=float)[None])
        return theta[0] if ok[0] else None

    def reaches(self, handle_positions) -> np.ndarray:
        return five_link_inverse_kinematics_batch(self.params, np.asarray(handle_positions, dtype=float))[1]

    def motor_angles_at(self, configuration) -> np.ndarray:
        return configuration

    def model_calibration(self, spacing: float):
        return calibrate_five_link_by_model(self.params, spacing)

    def holding_forces(self, points) -> tuple[np.ndarray, np.ndarray]:
        return five_link_true_force_batch(self.params, points)

    def gravity_parameters(self):
        return five_link_gravity_parameters(self.params, passive=self.passive)

    def gravity_torques(self, values, handle_positions):
        return five_link_gravity_torques(self.params, values, handle_positions, passive=self.passive)

    def with_gravity_parameters(self, values) -> FiveLinkParameters:
        return five_link_with_gravity_parameters(self.params, values, passive=self.passive)

    def inspect(self, configuration=None, *, allow_unreachable: bool = False) -> dict:
        # Joint angles are always "reachable".
        return inspect_five_link(self.params, configuration)

    def format_inspection(self, report: dict) -> str:
        return format_inspection(report)

    def view(self, duration: float | None = None) -> None:
        view_five_link(self.params, duration=duration)
