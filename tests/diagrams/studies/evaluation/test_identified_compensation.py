"""The compensation comparison's set-up: refused before any calibration when its paths are not what they
claim to be (the measured figures are in docs/identification.md: the full run takes minutes)."""

import pytest

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.studies.evaluation.identified_compensation import (
    DRAWING_ERRORS,
    ComparisonSettings,
    _drawing,
    compensation_comparison,
)


def test_an_outside_path_that_enters_the_grid_is_refused(tmp_path):
    settings = ComparisonSettings.quick()
    settings.outside_offset_m = [0.0, 0.0, 0.0]  # the same path as inside
    with pytest.raises(ValueError, match="enters the grid's region"):
        compensation_comparison(tmp_path, settings)
    assert not list(tmp_path.glob("*.npz"))  # refused before the calibration


def test_an_outside_path_out_of_reach_is_refused(tmp_path):
    settings = ComparisonSettings.quick()
    settings.outside_offset_m = [0.0, 0.0, -1.0]
    with pytest.raises(ValueError, match="leaves the workspace"):
        compensation_comparison(tmp_path, settings)


def test_the_drawing_differs_from_the_device_by_its_errors_alone():
    device = get_device("delta").load_parameters()
    drawing = _drawing(device)
    for name, error in DRAWING_ERRORS.items():
        assert getattr(drawing, name) == pytest.approx(getattr(device, name) + error, abs=1e-15)
    assert {f for f in vars(device) if getattr(device, f) != getattr(drawing, f)} == set(DRAWING_ERRORS)
