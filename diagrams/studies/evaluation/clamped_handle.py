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


def clamped_scenario(initial_q, force, *, scenario: str = CLAMPED_SCENARIO, parameters: str = "", **fields):
    """(name, Scenario): the handle clamped at initial_q (rad), `force` (N) commanded from t = 0.

    parameters: a device parameter file ("" for the built-in defaults), so that every simulated
    measurement of an evaluation runs the same device as its static part. fields: other Scenario
    fields to set (e.g. desired_force_frequency_hz).
    """
    from hapticsim.diagrams.scenarios.scenario import load_scenario

    name, sc = load_scenario(scenario)
    if parameters:
        fields["parameters"] = str(parameters)
    sc = dataclasses.replace(sc, desired_force=np.asarray(force, dtype=float).tolist(), desired_force_start=0.0,
                             initial_q=np.asarray(initial_q, dtype=float).tolist(), **fields)
    return name, sc.validate(name)
