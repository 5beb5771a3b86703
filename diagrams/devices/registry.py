"""The one registry of devices: a device's name (as scenarios and the command line give it) -> its Device.

Adding a device is a package with a Device subclass and one register_device line below.
"""

from hapticsim.diagrams.common.parameter_files import register_parameter_schema, unregister_parameter_schema
from hapticsim.diagrams.devices.delta.device import DeltaDevice
from hapticsim.diagrams.devices.device import Device
from hapticsim.diagrams.devices.five_link.device import FiveLinkDevice

_DEVICES: dict[str, Device] = {}


def register_device(device: Device | type[Device]) -> Device:
    """Adds a device (a Device, or a Device subclass to instantiate) under its name; returns the Device.

    Raises ValueError for a name already taken or an object that is not a Device.
    """
    if isinstance(device, type):
        device = device()
    if not isinstance(device, Device):
        raise ValueError(f"a device must be a Device or a Device subclass (got {type(device).__name__})")
    if device.name in _DEVICES:
        raise ValueError(f"a device named {device.name!r} is already registered")
    _DEVICES[device.name] = device
    if device.parameters_schema is not None:
        register_parameter_schema(device.name, device.parameters_schema)
    return device


def unregister_device(name: str) -> None:
    """Removes a registered device (for a device a test registers for its own use)."""
    get_device(name)
    del _DEVICES[name]
    unregister_parameter_schema(name)


def device_names() -> tuple[str, ...]:
    """The registered devices' names, in registration order."""
    return tuple(_DEVICES)


def get_device(name: str) -> Device:
    """The Device registered as name; ValueError naming the choices for any other name."""
    if name not in _DEVICES:
        raise ValueError(f"unknown device {name!r}; choose from {', '.join(_DEVICES)}")
    return _DEVICES[name]


register_device(FiveLinkDevice)
register_device(DeltaDevice)
