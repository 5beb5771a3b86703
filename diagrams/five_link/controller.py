"""The five-link device's force-control diagram (the paper's Fig. 3), built from hapticsim.systems.

    encoder_angle --+--> FilteredDerivative --> theta_dot, theta_ddot --+
                    +--> ForceRendering (J^T F) <-- desired_force        |
                    +--> DynamicsCompensator (N, M theta_ddot, friction) <+
                         ForceRendering + DynamicsCompensator --> MotorCurrentStage --> motor_current, fault

The controller owns a model of the device built from the same parameters as the plant, and never
reaches into the simulated device.
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder

from hapticsim.diagrams.controller_config import ControllerConfig
from hapticsim.diagrams.five_link.model import FiveLinkModel
from hapticsim.diagrams.five_link.parameters import FiveLinkParameters
from hapticsim.hardware.station_contract import ENCODER_ANGLE, MOTOR_CURRENT
from hapticsim.systems.dynamics_compensator import DynamicsCompensator
from hapticsim.systems.filtered_derivative import FilteredDerivative
from hapticsim.systems.force_rendering import ForceRendering
from hapticsim.systems.motor_current_stage import MotorCurrentStage, dac_resolution_for_bits

DESIRED_FORCE = "desired_force"
FAULT = "fault"


def make_five_link_controller(
    params: FiveLinkParameters, config: ControllerConfig, model: FiveLinkModel | None = None
) -> Diagram:
    """Inputs encoder_angle (3, rad), desired_force (3, N, base frame); outputs motor_current (3, A), fault."""
    config.validate()
    model = model or FiveLinkModel(params)
    n = 3
    builder = DiagramBuilder()
    derivative = builder.AddNamedSystem(
        "filtered_derivative", FilteredDerivative(n, config.period, config.derivative_cutoff_hz)
    )
    rendering = builder.AddNamedSystem(
        "force_rendering", ForceRendering(lambda theta: model.jacobian(theta).T, n)
    )
    compensator = builder.AddNamedSystem(
        "dynamics_compensator",
        DynamicsCompensator(
            model.gravity_torque,
            model.mass_matrix,
            model.coriolis,
            n,
            gravity=config.gravity,
            inertia=config.inertia,
            coriolis_term=config.coriolis,
            friction=config.friction_estimate if config.friction else None,
            reflected_inertia=model.rotor_inertia_reflected(),
        ),
    )
    total = builder.AddNamedSystem("torque_sum", Adder(2, n))
    stage = builder.AddNamedSystem(
        "motor_current_stage",
        MotorCurrentStage(
            torque_constant=np.asarray(params.K),
            gear_ratio=np.asarray(params.G),
            max_current=config.max_current,
            dac_resolution=dac_resolution_for_bits(config.dac_bits, config.max_current),
            period=config.period,
        ),
    )

    builder.ExportInput(derivative.GetInputPort("joint_angle"), ENCODER_ANGLE)
    builder.ConnectInput(ENCODER_ANGLE, rendering.GetInputPort("joint_angle"))
    builder.ConnectInput(ENCODER_ANGLE, compensator.GetInputPort("joint_angle"))
    builder.ExportInput(rendering.GetInputPort("desired_force"), DESIRED_FORCE)
    builder.Connect(derivative.GetOutputPort("joint_velocity"), compensator.GetInputPort("joint_velocity"))
    builder.Connect(
        derivative.GetOutputPort("joint_acceleration"), compensator.GetInputPort("joint_acceleration")
    )
    builder.Connect(rendering.GetOutputPort("joint_torque"), total.get_input_port(0))
    builder.Connect(compensator.GetOutputPort("compensation_torque"), total.get_input_port(1))
    builder.Connect(total.get_output_port(), stage.GetInputPort("joint_torque"))
    builder.ExportOutput(stage.GetOutputPort("motor_current"), MOTOR_CURRENT)
    builder.ExportOutput(stage.GetOutputPort("fault"), FAULT)
    diagram = builder.Build()
    diagram.set_name("five_link_controller")
    return diagram
