"""The force-control diagram of any device (the five-link paper's Fig. 3), built from hapticsim.systems.

    encoder_angle --+--> FilteredDerivative --> theta_dot, theta_ddot --+
                    +--> ForceRendering (tau = T(theta) F) <-- desired_force
                    +--> DynamicsCompensator (N, M theta_ddot, friction) <+
                         ForceRendering + DynamicsCompensator --> MotorCurrentStage --> motor_current, fault

The device enters as its controller-side model's callables (built from the device's parameters,
never from the simulated plant), so the same diagram serves the five-link device (T = J^T) and the
delta device with its redundant motors (T = (J_a^T)^+).
"""

from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder

from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.hardware.station_contract import ENCODER_ANGLE, MOTOR_CURRENT
from hapticsim.systems.compensation.dynamics_compensator import DynamicsCompensator
from hapticsim.systems.compensation.grid_compensator import GridCompensator
from hapticsim.systems.control.filtered_derivative import FilteredDerivative
from hapticsim.systems.control.force_rendering import ForceRendering
from hapticsim.systems.control.motor_current_stage import MotorCurrentStage, dac_resolution_for_bits

DESIRED_FORCE = "desired_force"
FAULT = "fault"


def make_force_controller(
    name: str,
    config: ControllerConfig,
    *,
    num_motors: int,
    force_to_torque: Callable,
    gravity_torque: Callable | None,
    mass_matrix: Callable | None,
    coriolis: Callable | None,
    reflected_inertia,
    torque_constant,
    gear_ratio,
    grid_gravity: GridCompensator | None = None,
) -> Diagram:
    """Inputs encoder_angle (n, rad), desired_force (3, N, base frame); outputs motor_current (n, A), fault.

    A model callable may be None when its term is off; asking for a term the model cannot give is a
    ValueError naming it. grid_gravity, if given, compensates gravity in place of gravity_torque (the
    calibration-based compensation); it needs config.gravity on.
    """
    config.validate()
    for term, on, function in (("gravity", config.gravity, gravity_torque), ("inertia", config.inertia, mass_matrix),
                               ("coriolis", config.coriolis, coriolis)):
        if on and function is None:
            raise ValueError(f"controller.{term} compensation is not available for {name}")
    n = num_motors
    builder = DiagramBuilder()
    derivative = builder.AddNamedSystem("filtered_derivative", FilteredDerivative(n, config.period,
                                                                                  config.derivative_cutoff_hz))
    rendering = builder.AddNamedSystem("force_rendering", ForceRendering(force_to_torque, n))
    compensator = builder.AddNamedSystem(
        "dynamics_compensator",
        DynamicsCompensator(
            gravity_torque, mass_matrix, coriolis, n,
            gravity=config.gravity and grid_gravity is None, inertia=config.inertia, coriolis_term=config.coriolis,
            friction=config.friction_estimate if config.friction else None,
            reflected_inertia=np.asarray(reflected_inertia, dtype=float),
        ),
    )
    if grid_gravity is not None and not config.gravity:
        raise ValueError("a gravity grid needs controller.gravity on")
    total = builder.AddNamedSystem("torque_sum", Adder(2 if grid_gravity is None else 3, n))
    stage = builder.AddNamedSystem(
        "motor_current_stage",
        MotorCurrentStage(
            torque_constant=np.asarray(torque_constant, dtype=float),
            gear_ratio=np.asarray(gear_ratio, dtype=float),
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
    builder.Connect(derivative.GetOutputPort("joint_acceleration"), compensator.GetInputPort("joint_acceleration"))
    builder.Connect(rendering.GetOutputPort("joint_torque"), total.get_input_port(0))
    builder.Connect(compensator.GetOutputPort("compensation_torque"), total.get_input_port(1))
    if grid_gravity is not None:
        builder.AddNamedSystem("grid_gravity_compensator", grid_gravity)
        builder.ConnectInput(ENCODER_ANGLE, grid_gravity.get_input_port())
        builder.Connect(grid_gravity.get_output_port(), total.get_input_port(2))
    builder.Connect(total.get_output_port(), stage.GetInputPort("joint_torque"))
    builder.ExportOutput(stage.GetOutputPort("motor_current"), MOTOR_CURRENT)
    builder.ExportOutput(stage.GetOutputPort("fault"), FAULT)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram
