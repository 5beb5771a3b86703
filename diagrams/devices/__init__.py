"""The devices: one package each (five_link, delta), the Device type they implement, and their registry.

    get_device(name) -> Device      DEVICES, the registered names      register_device(Device)
"""

from hapticsim.diagrams.devices.device import Device, DeviceMechanism
from hapticsim.diagrams.devices.registry import device_names, get_device, register_device, unregister_device

__all__ = ["DEVICES", "Device", "DeviceMechanism", "device_names", "get_device", "register_device",
           "unregister_device"]


def __getattr__(name: str):
    # DEVICES is read at each access, so that it names a device registered after this module loaded.
    if name == "DEVICES":
        return device_names()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
