"""Identification from a procedure-calibrated delta grid: friction and quantized encoders in the loop.

delta-hold's joints have 0.01 N*m of Coulomb friction each, so a held vertex's torques lie anywhere within
0.01 N*m of the statics' (eq. (11)), plus half a DAC step (2.44 mA * 0.0603 N*m/A * 10 / 2 = 0.7 mN*m):
0.012 N*m, the band tests/diagrams/studies/calibration/test_procedure.py holds a vertex to. A model of
three base parameters fitted over the vertices cannot follow that scatter: its held-out error stays in
the band, and its torques stay within it of the true gravity's.

The full 20 mm grid (3046 vertices, about an hour) is measured in docs/identification.md; this is the
12 cm grid (14 vertices) with short holds.
"""

import numpy as np
import pytest

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.devices.delta.statics import gravity_balance_batch
from hapticsim.diagrams.studies.calibration.procedure import ProcedureSettings, calibrate_by_procedure
from hapticsim.diagrams.studies.delta_paper.identified_compensation import vertex_count_curve
from hapticsim.diagrams.studies.identification.fit import grid_passive, identify
from hapticsim.diagrams.studies.identification.parameter_file import identified_parameters

FRICTION_BAND_NM = 0.012
QUICK = ProcedureSettings(move_s=0.5, hold_s=0.3, average_s=0.1)
COARSE_M = 0.12  # 14 candidate vertices


@pytest.fixture(scope="module")
def procedure_grid(tmp_path_factory):
    params = get_device("delta").load_parameters()
    out = tmp_path_factory.mktemp("procedure") / "grid.npz"
    return params, calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK)


@pytest.mark.slow
def test_a_procedure_grid_is_identified_within_its_friction(procedure_grid):
    params, grid = procedure_grid
    device = get_device("delta")
    assert grid_passive(device, params, grid) is False
    result = identify(device, params, grid, passive=False)
    assert result.base.rank == 3
    assert result.vertices_used == grid.valid_count >= 10
    assert 0 < result.cv_rms_torque_Nm < FRICTION_BAND_NM
    assert result.max_residual_Nm < 2 * FRICTION_BAND_NM
    identified = identified_parameters(device, params, result)
    points = grid.vertex_positions()[grid.valid]
    _, true_torques, ok = gravity_balance_batch(params, points)
    _, model_torques, ok_identified = gravity_balance_batch(identified, points)
    assert ok.all() and ok_identified.all()
    assert np.abs(model_torques - true_torques).max() < FRICTION_BAND_NM


def test_no_subset_of_the_vertices_predicts_the_grid_better_than_all_of_them(procedure_grid):
    """Least squares over every vertex minimizes the RMS error over every vertex: a model identified from
    n of them can only do as well (n = all) or worse."""
    params, grid = procedure_grid
    curve = vertex_count_curve(get_device("delta"), params, grid, counts=(2, 4, 8, grid.valid_count), draws=3)
    assert curve["full_vertices"] == grid.valid_count
    rows = {row["vertices"]: row for row in curve["curve"]}
    for row in rows.values():
        if row["median_rms_torque_Nm"] is not None:
            assert row["median_rms_torque_Nm"] >= curve["full_rms_torque_Nm"] * (1 - 1e-9)
    assert rows[grid.valid_count]["worst_rms_torque_Nm"] == pytest.approx(curve["full_rms_torque_Nm"], rel=1e-9)
    assert curve["vertices_needed"] is not None and curve["vertices_needed"] <= grid.valid_count
