"""The compensation comparison's set-up: refused before any calibration when its paths are not what they
claim to be; its force display against the statics of the masses the drawing does not know (the measured
figures are in docs/identification.md: the full run takes minutes)."""

import numpy as np
import pytest

from hapticsim.diagrams.common.parameter_files import write_partial_parameter_file
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.studies.delta_paper.identified_compensation import (
    DRAWING_ERRORS,
    ComparisonSettings,
    compensation_comparison,
    delta_drawing,
    force_display,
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
    drawing = delta_drawing(device)
    for name, error in DRAWING_ERRORS.items():
        assert getattr(drawing, name) == pytest.approx(getattr(device, name) + error, abs=1e-15)
    assert {f for f in vars(device) if getattr(device, f) != getattr(drawing, f)} == set(DRAWING_ERRORS)


@pytest.mark.slow
def test_the_drawings_force_display_is_off_by_the_weight_it_does_not_know(tmp_path):
    """Clamped at home, 6 N along z, x and y: with the drawing's model the clamp's force deviates by the
    platform force of the masses the drawing does not know (the two models' holding forces, from their
    statics), within 5 %; with the device's own parameters as the identified set, by under a sixth of it
    (what friction, quantized encoders and the filters leave)."""
    device = get_device("delta")
    params = device.load_parameters()
    home = device.setup(params).initial_handle_position
    files = {"drawing": write_partial_parameter_file(tmp_path / "drawing.yaml", {k: getattr(delta_drawing(params), k) for k in DRAWING_ERRORS},
                                    "the drawing"),
             "identified": write_partial_parameter_file(tmp_path / "device.yaml", {"m_e": params.m_e}, "the device itself"),
             "grid": tmp_path / "none"}
    unknown = np.linalg.norm(device.setup(params).holding_forces(home[None])[0]
                             - device.setup(delta_drawing(params)).holding_forces(home[None])[0])
    assert 0.3 < unknown < 1.0  # DRAWING_ERRORS' comment: about 0.6 N
    result = force_display(ComparisonSettings.quick(), {"home": home}, files, cases=("nominal", "identified"))["home"]
    for axis in "zxy":
        assert result["nominal"][axis] == pytest.approx(unknown, rel=0.05)
        assert result["identified"][axis] < unknown / 6


def test_the_comparisons_settings_calibrate_the_built_in_device(tmp_path):
    """The comparison's settings go to the delta experiments' calibration as theirs do: a small procedure
    grid around home calibrates the built-in device (its fingerprint is the default parameters')."""
    from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings
    from hapticsim.diagrams.studies.delta_paper.gravity_compensation import _calibrated

    device = get_device("delta")
    params = device.load_parameters()
    home = device.setup(params).initial_handle_position
    settings = ComparisonSettings(procedure=ProcedureSettings(move_s=0.5, hold_s=0.3, average_s=0.1), workers=1)
    grid = _calibrated(tmp_path / "grid.npz", 0.04, settings, passive=False, region=(home - 0.03, home + 0.03))
    assert grid.valid_count >= 1
    assert grid.fingerprint == device.parameter_fingerprint(params)
