"""The grid-spacing study (the delta paper's Section 4.2, Fig. 8): how coarse may a calibration grid be?

For each spacing, the model calibration gives the grid; in every cube whose eight corners are valid,
the interpolated force is compared with the true required force (from the statics) at the cube's
centre, the centres of its six faces and `random_per_cube` random points; the largest deviation (N,
Euclidean) over all of them is the spacing's figure. The chosen spacing is the largest one whose
deviation stays under the threshold (the paper: 20 mm, 0.097 N < 0.1 N, 3023 vertices).
"""

import numpy as np

from hapticsim.diagrams.calibration.model_method import calibrate_delta_by_model
from hapticsim.diagrams.delta.statics import gravity_balance_batch
from hapticsim.diagrams.figures import pyplot, save_png
from hapticsim.systems.grid_interpolation import GridInterpolator

DEFAULT_SPACINGS_M = (0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04)
# Offsets inside a cube (fractions of the spacing): the centre and the six face centres.
_OFFSETS = np.array([[0.5, 0.5, 0.5], [0.0, 0.5, 0.5], [1.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 1.0, 0.5],
                     [0.5, 0.5, 0.0], [0.5, 0.5, 1.0]])


def max_interpolation_deviation(params, spacing: float, *, random_per_cube: int = 2, seed: int = 0) -> dict:
    grid = calibrate_delta_by_model(params, spacing)
    v = grid.valid
    full = v[:-1, :-1, :-1] & v[1:, :-1, :-1] & v[:-1, 1:, :-1] & v[:-1, :-1, 1:] & v[1:, 1:, :-1] & \
        v[1:, :-1, 1:] & v[:-1, 1:, 1:] & v[1:, 1:, 1:]
    cubes = np.argwhere(full)
    rng = np.random.default_rng(seed)
    offsets = np.vstack([np.tile(_OFFSETS, (len(cubes), 1)),
                         rng.uniform(0, 1, (len(cubes) * random_per_cube, 3))])
    corners = np.vstack([np.repeat(cubes, len(_OFFSETS), axis=0), np.repeat(cubes, random_per_cube, axis=0)])
    points = grid.origin_m + spacing * (corners + offsets)
    true_force, _, ok = gravity_balance_batch(params, points)
    interpolator = GridInterpolator(grid.origin_m, spacing, grid.forces_N, grid.valid)
    deviations = np.array([np.linalg.norm(interpolator(p) - f) for p, f in zip(points[ok], true_force[ok])])
    return {"spacing_m": spacing, "max_deviation_N": float(deviations.max()) if deviations.size else None,
            "vertices": grid.valid_count, "samples": int(ok.sum()), "cubes": int(len(cubes))}


def grid_study(params, spacings=DEFAULT_SPACINGS_M, threshold_N: float = 0.1, progress=None) -> dict:
    """The JSON of `hapticsim grid-study delta`: lists per spacing and the chosen spacing."""
    rows = []
    for spacing in spacings:
        rows.append(max_interpolation_deviation(params, spacing))
        if progress:
            progress(f"{1000 * spacing:.0f} mm: {rows[-1]['vertices']} vertices, "
                     f"max deviation {rows[-1]['max_deviation_N']:.4f} N")
    passing = [r for r in rows if r["max_deviation_N"] is not None and r["max_deviation_N"] < threshold_N]
    chosen = max(passing, key=lambda r: r["spacing_m"]) if passing else None
    return {
        "spacing_m": [r["spacing_m"] for r in rows],
        "max_deviation_N": [r["max_deviation_N"] for r in rows],
        "vertices": [r["vertices"] for r in rows],
        "threshold_N": threshold_N,
        "chosen_spacing_m": chosen["spacing_m"] if chosen else None,
        "chosen_vertices": chosen["vertices"] if chosen else None,
        "chosen_max_deviation_N": chosen["max_deviation_N"] if chosen else None,
    }


def plot_grid_study(result: dict, path) -> None:
    """Fig. 8 style: the largest deviation and the vertex count against the spacing."""
    plt = pyplot()


    fig, ax = plt.subplots(figsize=(7, 4.5))
    mm = 1000 * np.asarray(result["spacing_m"])
    ax.plot(mm, result["max_deviation_N"], "o-", label="largest deviation")
    ax.axhline(result["threshold_N"], color="k", ls="--", lw=0.8, label=f"{result['threshold_N']} N threshold")
    ax.set_xlabel("grid spacing (mm)")
    ax.set_ylabel("interpolated - true required force (N)")
    ax2 = ax.twinx()
    ax2.plot(mm, result["vertices"], "s:", color="tab:orange", label="vertices")
    ax2.set_yscale("log")
    ax2.set_ylabel("valid vertices")
    ax.set_title(f"Grid spacing study: chosen {1000 * (result['chosen_spacing_m'] or 0):.0f} mm")
    ax.grid(True, alpha=0.3)
    fig.legend(loc="upper center", fontsize=8)
    fig.tight_layout()
    save_png(fig, path)
