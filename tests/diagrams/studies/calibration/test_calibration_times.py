"""The check of a procedure calibration's times against the defaults."""

import dataclasses

import numpy as np

from hapticsim.diagrams.common.grid_file import CalibrationGrid
from hapticsim.diagrams.studies.calibration.calibration_times import FAR_BELOW, grid_time_warning, short_times
from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings

DEFAULTS = dataclasses.asdict(ProcedureSettings())


def test_the_default_times_and_times_just_above_the_bound_pass():
    assert short_times(DEFAULTS) is None
    assert short_times({name: 1.01 * FAR_BELOW * DEFAULTS[name] for name in ("move_s", "hold_s", "average_s")}) is None


def test_each_time_far_below_its_default_is_named_with_its_default():
    message = short_times({**DEFAULTS, "move_s": 0.5, "hold_s": 0.3})
    assert "move_s 0.5 s (default 2 s)" in message and "hold_s 0.3 s (default 1 s)" in message
    assert "average_s" not in message and "\n" not in message


def _grid(method, settings):
    shape = (2, 2, 2)
    return CalibrationGrid("delta", "f", method, settings, np.zeros(3), 0.02, np.ones(shape, bool),
                           np.zeros(shape + (3,)), np.zeros(shape + (4,)), np.ones(shape, bool))


def test_only_a_procedure_grid_with_short_times_is_warned_about():
    short = {**DEFAULTS, "hold_s": 0.2}
    assert grid_time_warning(_grid("procedure", short), "g.npz").startswith("g.npz was calibrated with times far")
    assert grid_time_warning(_grid("procedure", DEFAULTS), "g.npz") is None
    assert grid_time_warning(_grid("model", {"spacing_m": 0.02}), "g.npz") is None
