"""What a scenario needs to know of each device, so that one builder serves them all.

A DeviceBinding turns a scenario's device name into its parameters, its controller-side model, the
plant its simulated station wraps, its controller, and the way its configuration is set and read.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DeviceBinding:
    name: str
    num_motors: int
    load_parameters: Callable  # path | None -> parameters
    make_model: Callable  # (parameters, scenario) -> controller-side model
    # (parameters, model, scenario) -> the initial configuration in the device's own terms (five-link:
    # joint angles, delta: platform position), validated
    initial_configuration: Callable
    initial_motor_angles: Callable  # (parameters, configuration) -> motor angles (rad)
    handle_start: Callable  # (model, configuration) -> handle position (m), where a test bed anchors
    mechanism: Callable  # (parameters, scenario, time step, handle start) -> add_mechanism for the station
    controller: Callable  # (parameters, controller config, model) -> controller Diagram
    consistent_positions: Callable  # (plant, elements, configuration) -> plant positions, loops closed
    true_motor_angles: Callable  # (plant, elements, q) -> motor angles
    true_handle_position: Callable  # (elements, model, q, motor angles) -> handle position (m)
    measured_handle_position: Callable  # (model, encoder angles) -> handle position (m)
    force_map: Callable  # (model, encoder angles) -> (n, 3): the motor torques that make the handle push with F
    motor_constants: Callable  # parameters -> (K (n,) N*m/A, G (n,)): torque constants and gear ratios
    # (parameters, handle position (m)) -> the configuration in the device's own terms, or None out of reach
    configuration_at: Callable


def _five_link() -> DeviceBinding:
    from hapticsim.diagrams.devices.five_link.controller import make_five_link_controller
    from hapticsim.diagrams.devices.five_link.kinematics import five_link_inverse_kinematics_batch
    from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
    from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
    from hapticsim.diagrams.devices.five_link.plant import actuated_angles, consistent_positions
    from hapticsim.diagrams.devices.five_link.station_plant import five_link_mechanism

    def model(params, scenario):
        if scenario.passive_compensation:
            raise ValueError("passive_compensation is the delta device's counterweight mechanism; the "
                                 "five-link device's counterbalances are in its parameters (M_BC, M_BD)")
        return FiveLinkModel(params)

    def five_link_configuration_at(params, p):
        theta, ok = five_link_inverse_kinematics_batch(params, np.asarray(p, dtype=float)[None])
        return theta[0] if ok[0] else None

    def initial(params, model, scenario):
        if scenario.initial_position:
            raise ValueError("initial_position is for the delta device; the five-link device starts at initial_q")
        q = np.asarray(scenario.initial_q, dtype=float) if scenario.initial_q else params.home_configuration()
        violations = params.limit_violations(q)
        if violations:
            raise ValueError(f"initial_q outside the joint limits: {'; '.join(violations)}")
        return q

    return DeviceBinding(
        name="five-link", num_motors=3, load_parameters=load_five_link_parameters, make_model=model,
        initial_configuration=initial,
        initial_motor_angles=lambda params, q: q,
        handle_start=lambda model, q: model.handle_position(q),
        mechanism=lambda params, scenario, time_step, start: five_link_mechanism(params, scenario.test_bed,
                                                                                 time_step, start),
        controller=make_five_link_controller,
        consistent_positions=consistent_positions,
        true_motor_angles=actuated_angles,
        true_handle_position=lambda elements, model, q, motors: model.handle_position(motors),
        measured_handle_position=lambda model, motors: model.handle_position(motors),
        force_map=lambda model, motors: model.jacobian(motors).T,
        motor_constants=lambda params: (np.asarray(params.K, dtype=float), np.asarray(params.G, dtype=float)),
        configuration_at=five_link_configuration_at,
    )


def _delta() -> DeviceBinding:
    from hapticsim.diagrams.devices.delta import kinematics
    from hapticsim.diagrams.devices.delta.controller import make_delta_controller
    from hapticsim.diagrams.devices.delta.inspection import home_position
    from hapticsim.diagrams.devices.delta.model import DeltaModel
    from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
    from hapticsim.diagrams.devices.delta.plant import actuated_angles, consistent_positions, platform_position
    from hapticsim.diagrams.devices.delta.station_plant import delta_mechanism

    def model(params, scenario):
        f_n = params.counterweight_mass * params.g / params.leverage if scenario.passive_compensation else 0.0
        return DeltaModel(params, passive_force_N=f_n)

    def initial(params, model, scenario):
        if scenario.initial_q:
            raise ValueError("the delta device starts at initial_position (m), not initial_q")
        p = np.asarray(scenario.initial_position, dtype=float) if scenario.initial_position else home_position(params)
        if kinematics.inverse_kinematics(params, p) is None:
            raise ValueError(f"initial_position {p.tolist()} m is out of the delta device's reach")
        return p

    return DeviceBinding(
        name="delta", num_motors=4, load_parameters=load_delta_parameters, make_model=model,
        initial_configuration=initial,
        initial_motor_angles=lambda params, p: kinematics.inverse_kinematics(params, p)[:, :2].ravel(),
        handle_start=lambda model, p: np.asarray(p, dtype=float),
        mechanism=lambda params, scenario, time_step, start: delta_mechanism(
            params, scenario.test_bed, time_step, start, passive=scenario.passive_compensation),
        controller=make_delta_controller,
        consistent_positions=consistent_positions,
        true_motor_angles=lambda plant, elements, q: actuated_angles(elements, q),
        true_handle_position=lambda elements, model, q, motors: platform_position(elements, q),
        measured_handle_position=lambda model, motors: model.platform_position(motors),
        force_map=lambda model, motors: model.force_to_torque(motors),
        motor_constants=lambda params: params.motor_constants(),
        configuration_at=lambda params, p: (np.asarray(p, dtype=float)
                                            if kinematics.inverse_kinematics(params, p) is not None else None),
    )


_BINDINGS = {"five-link": _five_link, "delta": _delta}
DEVICES = tuple(_BINDINGS)


def device_binding(name: str) -> DeviceBinding:
    if name not in _BINDINGS:
        raise ValueError(f"unknown device {name!r}; choose from {', '.join(DEVICES)}")
    return _BINDINGS[name]()
