"""The grid-spacing study (the delta paper's Section 4.2, Fig. 8): how coarse may a calibration grid be?

For each spacing, the model calibration gives the grid; in every cube whose eight corners are valid,
the interpolated force is compared with the true required force (from the statics) at the cube's
centre, the centres of its six faces and `random_per_cube` random points; the largest deviation (N,
Euclidean) over all of them is the spacing's figure. The chosen spacing is the largest one whose
deviation stays under the threshold (the paper: 20 mm, 0.097 N < 0.1 N, 3023 vertices).

The study runs on any device; a device enters only through its Device: its model calibration
(DeviceSetup.model_calibration) and its true required force at arbitrary points (DeviceSetup.holding_forces),
and its default spacings (Device.grid_study_spacings_m).
"""

import math

import numpy as np

from hapticsim.diagrams.common.figures import pyplot, save_png
from hapticsim.diagrams.devices import Device, get_device
from hapticsim.systems.compensation.grid_interpolation import GridInterpolator

# Offsets inside a cube (fractions of the spacing): the centre and the six face centres.
_OFFSETS = np.array([[0.5, 0.5, 0.5], [0.0, 0.5, 0.5], [1.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 1.0, 0.5],
                     [0.5, 0.5, 0.0], [0.5, 0.5, 1.0]])


def _device(device: str | Device) -> Device:
    return get_device(device) if isinstance(device, str) else device


def default_spacings(device: str | Device) -> tuple:
    """The spacings (m) of `hapticsim grid-study DEVICE` without --spacings."""
    return _device(device).grid_study_spacings_m


def full_cubes(valid: np.ndarray) -> np.ndarray:
    """(n, 3) int, the lower corners of the cubes whose eight corners are all valid."""
    v = valid
    full = v[:-1, :-1, :-1] & v[1:, :-1, :-1] & v[:-1, 1:, :-1] & v[:-1, :-1, 1:] & v[1:, 1:, :-1] & \
        v[1:, :-1, 1:] & v[:-1, 1:, 1:] & v[1:, 1:, 1:]
    return np.argwhere(full)


def max_interpolation_deviation(params, spacing: float, *, device: str | Device = "delta", random_per_cube: int = 2,
                                seed: int = 0) -> dict:
    """The largest |interpolated - true| force (N) over the sample points of one spacing's grid.

    device: a registered device's name or a Device.
    """
    setup = _device(device).setup(params)
    grid = setup.model_calibration(spacing)
    cubes = full_cubes(grid.valid)
    rng = np.random.default_rng(seed)
    offsets = np.vstack([np.tile(_OFFSETS, (len(cubes), 1)),
                         rng.uniform(0, 1, (len(cubes) * random_per_cube, 3))])
    corners = np.vstack([np.repeat(cubes, len(_OFFSETS), axis=0), np.repeat(cubes, random_per_cube, axis=0)])
    points = grid.origin_m + spacing * (corners + offsets)
    true_force, ok = setup.holding_forces(points)
    interpolator = GridInterpolator(grid.origin_m, spacing, grid.forces_N, grid.valid)
    interpolated = np.array(interpolator.values_at(points[ok])).reshape(true_force[ok].shape)
    # |value - f| as np.linalg.norm computes it for a vector (the square root of its dot with itself).
    deviations = np.array([math.sqrt(d.dot(d)) for d in interpolated - true_force[ok]])
    return {"spacing_m": spacing, "max_deviation_N": float(deviations.max()) if deviations.size else None,
            "vertices": grid.valid_count, "samples": int(ok.sum()), "cubes": int(len(cubes))}


def grid_study(params, spacings=None, threshold_N: float = 0.1, progress=None, *,
               device: str | Device = "delta") -> dict:
    """The JSON of `hapticsim grid-study DEVICE`: lists per spacing and the chosen spacing.

    device: a registered device's name or a Device; spacings None takes the device's defaults.
    """
    study_device = _device(device)
    if spacings is None:
        spacings = study_device.grid_study_spacings_m
    rows = []
    for spacing in spacings:
        rows.append(max_interpolation_deviation(params, spacing, device=study_device))
        if progress:
            deviation = rows[-1]["max_deviation_N"]
            progress(f"{1000 * spacing:.0f} mm: {rows[-1]['vertices']} vertices, max deviation "
                     + ("none (no cube with 8 valid corners)" if deviation is None else f"{deviation:.4f} N"))
    # The coarsest spacing that passes with every finer one passing too: a lucky coarse grid (few full
    # cubes, few samples) beyond a failing finer one is not chosen.
    chosen = None
    for row in sorted(rows, key=lambda r: r["spacing_m"]):
        if row["max_deviation_N"] is None or not row["max_deviation_N"] < threshold_N:
            break
        chosen = row
    result = {"device": study_device.name}
    result.update({
        "spacing_m": [r["spacing_m"] for r in rows],
        "max_deviation_N": [r["max_deviation_N"] for r in rows],
        "vertices": [r["vertices"] for r in rows],
        "threshold_N": threshold_N,
        "chosen_spacing_m": chosen["spacing_m"] if chosen else None,
        "chosen_vertices": chosen["vertices"] if chosen else None,
        "chosen_max_deviation_N": chosen["max_deviation_N"] if chosen else None,
    })
    return result


def plot_grid_study(result: dict, path) -> None:
    """Fig. 8 style: the largest deviation and the vertex count against the spacing."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4.5))
    mm = 1000 * np.asarray(result["spacing_m"])
    deviation = [np.nan if d is None else d for d in result["max_deviation_N"]]
    ax.plot(mm, deviation, "o-", label="largest deviation")
    ax.axhline(result["threshold_N"], color="k", ls="--", lw=0.8, label=f"{result['threshold_N']} N threshold")
    ax.set_xlabel("grid spacing (mm)")
    ax.set_ylabel("interpolated - true required force (N)")
    ax2 = ax.twinx()
    ax2.plot(mm, result["vertices"], "s:", color="tab:orange", label="vertices")
    ax2.set_yscale("log")
    ax2.set_ylabel("valid vertices")
    chosen = "none" if result["chosen_spacing_m"] is None else f"{1000 * result['chosen_spacing_m']:.0f} mm"
    device = f" ({result['device']})" if result.get("device") else ""
    ax.set_title(f"Grid spacing study{device}: chosen {chosen}")
    ax.grid(True, alpha=0.3)
    fig.legend(loc="lower center", ncol=3, fontsize=8)  # below the axes, clear of the title and the curves
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    save_png(fig, path)
