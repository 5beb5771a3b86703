"""One station factory, two back-ends, one port contract (station_contract.py).

The controller connects to `motor_current` and `encoder_angle` by name; the scenario's backend tag
(`!SimulatedDevice {}`, `!DriverStub {}` or `!Driver {url: udp://HOST:PORT}`, a device over the link of
docs/protocol.md) decides what is behind them.
"""

from dataclasses import dataclass
from typing import Union

from pydrake.systems.framework import Diagram, DiagramBuilder

from hapticsim.hardware import driver_stub, protocol
from hapticsim.hardware.driver_stub import DriverStation, DriverStub, StubDriver
from hapticsim.hardware.simulated_device import (
    Mechanism,
    MechanismPlant,
    PlantAttachment,
    SimulatedDevice,
    make_simulated_device,
)
from hapticsim.hardware.station_contract import ENCODER_ANGLE, ENCODER_SAMPLE, MOTOR_CURRENT, check_station
from hapticsim.hardware.udp_driver import Driver, UdpDriver

Backend = Union[SimulatedDevice, DriverStub, Driver]


@dataclass
class Station:
    """A built station: the Diagram, and what its back-end holds (the plant, or the driver)."""

    diagram: Diagram
    mechanism: MechanismPlant | None  # simulated back-end only
    driver: driver_stub.Driver | None  # the stub's StubDriver or the link's UdpDriver; None when simulated


def make_station(
    backend: Backend,
    *,
    num_motors: int,
    control_period: float,
    mechanism: Mechanism,
    attachment: PlantAttachment,
    anchor_position,
    initial_angles,
    device_name: str = "",
    geometry: bool = False,
) -> Station:
    """Builds the back-end the scenario chose; both export exactly the contract ports (+ sim_ ones).

    The simulated back-end builds its plant from the mechanism and the attachment (a test bed anchored
    at anchor_position, m); the driver stub starts its encoders at initial_angles (rad) and needs neither;
    the link's driver expects the device of that registry name (its id on the link). geometry: the
    simulated plant gets its SceneGraph and the mechanism's shapes, for a visualizer (sim_query_object).
    """
    if isinstance(backend, SimulatedDevice):
        diagram, plant = make_simulated_device(backend, mechanism, attachment, anchor_position, control_period,
                                              geometry=geometry)
        station = Station(diagram, plant, None)
    elif isinstance(backend, (DriverStub, Driver)):
        if isinstance(backend, DriverStub):
            driver = StubDriver(initial_angles, backend.encoder_script, backend.loopback_gain)
        else:
            driver = UdpDriver(backend.validate().url, device_id=protocol.device_id_for(device_name),
                               num_motors=num_motors, period=control_period,
                               connect_timeout_s=backend.connect_timeout_s,
                               lost_limit=backend.lost_limit)
        builder = DiagramBuilder()
        system = builder.AddNamedSystem("driver", DriverStation(driver, num_motors, control_period))
        builder.ExportInput(system.get_input_port(), MOTOR_CURRENT)
        builder.ExportOutput(system.GetOutputPort(ENCODER_ANGLE), ENCODER_ANGLE)
        builder.ExportOutput(system.GetOutputPort(ENCODER_SAMPLE), ENCODER_SAMPLE)
        diagram = builder.Build()
        diagram.set_name("driver_stub" if isinstance(backend, DriverStub) else "udp_driver")
        station = Station(diagram, None, driver)
    else:
        raise TypeError(f"unknown station backend {type(backend).__name__}")
    check_station(station.diagram, num_motors)
    station.diagram.set_name("station")
    return station
