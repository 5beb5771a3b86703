"""The devices' parameter schemas by device name, so that a file written for one device and given to another is
named as what it is rather than refused key by key.

Kept by the device registry, which sits above this package: it registers each device's schema as it loads the
device, and gives here the function that loads the devices not loaded yet. That function is called only when a
file is about to be refused: the refusal must know every device, the load of a right file need load no other.
Plain Python, so that the registry can hold it without loading pydrake.
"""

from collections.abc import Callable

_SCHEMAS: dict[str, type] = {}
_load_every_device: Callable[[], None] | None = None


def register_parameter_schema(device: str, schema: type) -> None:
    _SCHEMAS[device] = schema


def unregister_parameter_schema(device: str) -> None:
    _SCHEMAS.pop(device, None)


def set_device_loader(load_every_device: Callable[[], None]) -> None:
    """load_every_device() registers the schema of each device not loaded yet (the registry's loader)."""
    global _load_every_device
    _load_every_device = load_every_device


def every_parameter_schema() -> dict[str, type]:
    """device name -> parameter schema, for every device the registry knows."""
    if _load_every_device is not None:
        _load_every_device()
    return dict(_SCHEMAS)
