"""Whether a procedure calibration's times are far below the defaults, which makes its grid a poor one.

A short move leaves the handle still moving, and a short hold leaves the integral term short of the static
torque, when the torques are averaged: a scenario compensating with such a grid lets its handle drift by
up to centimetres in a second, where a grid of the default times holds it within a few millimetres.
The check is a message, not a refusal: short times are what a quick look or a test wants.
"""

from hapticsim.diagrams.common.grid_file import CalibrationGrid
from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings

TIMES = ("move_s", "hold_s", "average_s")
FAR_BELOW = 0.5  # a time under this fraction of its default is far below it


def short_times(settings: dict) -> str | None:
    """What is far below the defaults among the times of procedure settings (a grid file's record), or None."""
    defaults = ProcedureSettings()
    short = [f"{name} {settings[name]:g} s (default {getattr(defaults, name):g} s)" for name in TIMES
             if isinstance(settings.get(name), (int, float)) and settings[name] < FAR_BELOW * getattr(defaults, name)]
    if not short:
        return None
    return (f"times far below the defaults, {', '.join(short)}: the grid's holding forces may let a held handle "
            "drift much further than with the defaults")


def grid_time_warning(grid: CalibrationGrid, path) -> str | None:
    """short_times of a procedure grid, naming its file; None for a model grid or one with the usual times."""
    if grid.method != "procedure":
        return None
    short = short_times(grid.settings)
    return None if short is None else f"{path} was calibrated with {short}"
