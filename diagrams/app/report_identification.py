"""The report's gravity identification: the delta device's base gravity parameters identified from a procedure
calibration whose calibrator knows only the drawing, beside the device's true values."""

from pathlib import Path

from hapticsim.diagrams.common.files import write_json
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.studies.calibration.procedure import calibrate_by_procedure, holds_calibration
from hapticsim.diagrams.studies.delta_paper.identified_compensation import DRAWING_ERRORS, delta_drawing
from hapticsim.diagrams.studies.identification.fit import identify

# The identification's grid: three base parameters need few vertices (the workspace's 14 at 120 mm, four
# motor torques each), and its calibration is the report's one grid of its own, so it stays coarse: about
# 16 s on one worker, against 81 s at the torque grids' 80 mm (50 vertices).
IDENTIFICATION_SPACING_M = 0.12


def identification_table(out: Path, experiments, progress=None, executor=None) -> tuple[list, list]:
    """The delta device's gravity identified from a procedure grid whose calibrator knows only the drawing
    (delta_drawing: the built-in parameters with DRAWING_ERRORS) while the simulated device is the built-in
    one, the device every other section measures: (rows, notes) of the report's table; the numbers also in
    out/identification.json.

    The whole workspace at IDENTIFICATION_SPACING_M, no counterweights, the experiments' procedure settings;
    the grid is the drawing's, as a real device's calibration is recorded against its drawing. executor: a
    concurrent.futures.Executor (a Dask cluster's) to calibrate on instead of experiments.workers."""
    device, truth = get_device("delta"), load_delta_parameters()
    drawing = delta_drawing(truth)
    spacing = IDENTIFICATION_SPACING_M
    mm = round(1000 * spacing)
    path = out / "calibration" / f"identification-drawing-{mm}mm.npz"
    kwargs = dict(settings=experiments.procedure, device_params=truth)
    if progress:
        progress(f"procedure calibration of the built-in delta device by its drawing's calibrator, {mm} mm ...")
    resume = holds_calibration(path, "delta", drawing, spacing, **kwargs)
    grid = calibrate_by_procedure("delta", drawing, spacing, path, workers=experiments.workers, executor=executor,
                                  resume=resume, **kwargs)
    result = identify(device, drawing, grid, passive=False)
    true = result.base.values(device.setup(truth).gravity_parameters().values)
    answer = result.to_json() | {"grid": str(path), "drawing_errors": dict(DRAWING_ERRORS)}
    for entry, value in zip(answer["base_parameters"], true):
        entry |= {"true": float(value), "error_percent": 100.0 * (entry["value"] / value - 1.0)}
    label = f"whole workspace, {mm} mm, no counterweights, calibrated by the drawing"
    write_json(out / "identification.json", {label: answer})
    rows = [(f"{label}: held-out RMS torque", "-", f"{result.cv_rms_torque_Nm:.4f} N*m",
             f"{result.folds}-fold cross-validation over {result.vertices_used} procedure vertices")]
    rows += [(f"  {entry['name']}", "-", f"{entry['value']:.5f} {entry['unit']}",
              f"the device: {entry['true']:.5f} ({entry['error_percent']:+.1f} %); its drawing, which the "
              f"calibrator and the identification were given: {entry['nominal']:.5f}")
             for entry in answer["base_parameters"]]
    errors = ", ".join(f"{key} {value:+g}" for key, value in DRAWING_ERRORS.items())
    notes = ["The papers identify nothing. The simulated device is the built-in one; the calibration's position "
             f"control and the identification know only its drawing (the built-in parameters with {errors}; "
             "`hapticsim calibrate delta --method procedure --params DRAWING --device-params DEVICE`, then "
             "`hapticsim identify delta GRID --params DRAWING`): what is identified is the device, not the "
             "file again (docs/identification.md)."]
    return rows, notes
