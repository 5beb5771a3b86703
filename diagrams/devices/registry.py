"""The one registry of devices: a device's name (as scenarios and the command line give it) -> its Device.

Adding a device is a package with a Device subclass and one line in _BUILT_IN below (or, from outside the
package, one register_device call).

The built-in devices are imported on first use, all together: their names are known without loading
their packages (pydrake and the models, about a second), so that the command line can list them, refuse
a wrong one and print its help at once.
"""

import importlib

from hapticsim.diagrams.common.parameter_schemas import (
    register_parameter_schema,
    set_device_loader,
    unregister_parameter_schema,
)

# name -> "module:Device subclass" of each built-in device, in the order the names are listed.
_BUILT_IN = {
    "five-link": "hapticsim.diagrams.devices.five_link.device:FiveLinkDevice",
    "delta": "hapticsim.diagrams.devices.delta.device:DeltaDevice",
}

_DEVICES: dict = dict.fromkeys(_BUILT_IN)  # name -> Device; None for a built-in not loaded yet


def register_device(device):
    """Adds a device (a Device, or a Device subclass to instantiate) under its name; returns the Device.

    Raises ValueError for a name already taken or an object that is not a Device.
    """
    _load_built_in()
    return _add(device)


def unregister_device(name: str) -> None:
    """Removes a registered device (for a device a test registers for its own use)."""
    get_device(name)
    del _DEVICES[name]
    unregister_parameter_schema(name)


def device_names() -> tuple[str, ...]:
    """The registered devices' names, in registration order (no device is loaded to list them)."""
    return tuple(_DEVICES)


def get_device(name: str):
    """The Device registered as name; ValueError naming the choices for any other name."""
    if name not in _DEVICES:
        raise ValueError(f"unknown device {name!r}; choose from {', '.join(_DEVICES)}")
    _load_built_in()
    return _DEVICES[name]


def _add(device):
    from hapticsim.diagrams.devices.device import Device

    if isinstance(device, type):
        device = device()
    if not isinstance(device, Device):
        raise ValueError(f"a device must be a Device or a Device subclass (got {type(device).__name__})")
    if _DEVICES.get(device.name) is not None:
        raise ValueError(f"a device named {device.name!r} is already registered")
    _DEVICES[device.name] = device
    if device.parameters_schema is not None:
        register_parameter_schema(device.name, device.parameters_schema)
    return device


def _load_built_in() -> None:
    """Loads every built-in device not loaded yet: each device's parameter file check knows the others'."""
    for name, where in _BUILT_IN.items():
        if name in _DEVICES and _DEVICES[name] is None:
            module, class_name = where.split(":")
            device = _add(getattr(importlib.import_module(module), class_name))
            if device.name != name:
                raise RuntimeError(f"{where} is named {device.name!r}, registered as {name!r}")


set_device_loader(_load_built_in)  # a parameter file about to be refused is checked against every device's schema
