"""What the force evaluations share: the axis names, and the clamped-handle scenario they all run."""

import dataclasses

import numpy as np

AXES = {"x": 0, "y": 1, "z": 2}
CLAMPED_SCENARIO = "five-link-force-display"


def parse_axis(axis) -> tuple[str, int]:
    """("x"|"y"|"z", 0|1|2) from either form."""
    if isinstance(axis, str) and axis in AXES:
        return axis, AXES[axis]
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool) and 0 <= axis <= 2:
        return "xyz"[axis], int(axis)
    raise ValueError(f"axis must be 'x', 'y', 'z' or 0, 1, 2, got {axis!r}")


def clamped_scenario(initial_q, force, *, scenario: str = CLAMPED_SCENARIO, parameters: str = "", extra=()):
    """(name, Scenario): the handle clamped at initial_q (rad), `force` (N) commanded from t = 0.

    parameters: a device parameter file ("" for the built-in defaults), so that every simulated
    measurement of an evaluation runs the same device as its static part.
    """
    from hapticsim.diagrams.scenarios.scenario import apply_overrides, load_scenario

    name, sc = load_scenario(scenario)
    sc = apply_overrides(sc, [f"desired_force={np.asarray(force, dtype=float).tolist()}", "desired_force_start=0.0",
                              f"initial_q={np.asarray(initial_q, dtype=float).tolist()}", *extra])
    if parameters:
        sc = dataclasses.replace(sc, parameters=str(parameters)).validate(name)
    return name, sc
