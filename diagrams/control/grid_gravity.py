"""Gravity compensation from a calibration grid file, for a device's force-control diagram.

The grid is refused unless it is of this device and parameter set (the fingerprint, which for the
delta device includes whether its counterweight mechanism is fitted: a grid calibrated with it holds
the residual gravity only) and complete (an interrupted calibration must be resumed first).
"""

from collections.abc import Callable

from hapticsim.diagrams.common.grid_file import load_grid, parameter_fingerprint, require_fingerprint
from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.systems.compensation.grid_compensator import GridCompensator
from hapticsim.systems.compensation.grid_interpolation import GridInterpolator


def grid_gravity_compensator(config: ControllerConfig, device: str, params, *, passive: bool, num_motors: int,
                             position_of: Callable, force_to_torque: Callable, model_gravity: Callable,
                             has_passive_compensation: bool = False) -> GridCompensator | None:
    """The GridCompensator config.gravity_grid asks for (None if it names no grid).

    device names the device the grid must be of; has_passive_compensation says that it can be fitted
    with a counterweight mechanism (passive says whether it is), so that a grid of the other choice is
    refused with a message saying so.

    The grid's handle forces are interpolated at position_of(theta) and mapped to the motors by
    force_to_torque(theta); where the grid has no value, config.grid_outside decides: "clamp" to the
    nearest valid cell, or "model" (model_gravity(theta)).
    """
    if not (config.gravity and config.gravity_grid):
        return None
    path = config.gravity_grid
    grid = load_grid(path, device=device)
    if has_passive_compensation and grid.fingerprint == parameter_fingerprint(params, passive=not passive):
        raise ValueError(f"{path} was calibrated {'without' if passive else 'with'} the counterweight "
                             f"mechanism, and this device is {'with' if passive else 'without'} it "
                             "(passive_compensation)")
    require_fingerprint(grid, path, parameter_fingerprint(params, passive=passive))
    if not grid.done.all():
        raise ValueError(f"{path} is an unfinished calibration ({int(grid.done.sum())} of {grid.done.size} "
                             "vertices done): finish it with hapticsim calibrate --resume")
    clamp = config.grid_outside == "clamp"
    interpolator = GridInterpolator(grid.origin_m, grid.spacing_m, grid.forces_N, grid.valid,
                                    policy="clamp" if clamp else "none")
    return GridCompensator(interpolator, position_of, num_motors, fallback=None if clamp else model_gravity,
                           force_to_torque=force_to_torque)
