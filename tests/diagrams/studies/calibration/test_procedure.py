"""The procedure calibration: the simulated device driven to each vertex, held, and its torques recorded."""

import dataclasses
import pickle
from concurrent.futures import Executor, Future

import numpy as np
import pytest

from hapticsim.diagrams.common.grid_file import load_grid, parameter_fingerprint
from hapticsim.diagrams.devices.delta.inspection import home_position
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.delta.statics import gravity_balance_batch
from hapticsim.diagrams.devices.five_link import analytic
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.diagrams.studies.calibration.procedure import (
    ProcedureSettings,
    VertexCalibrator,
    approach_start,
    calibrate_by_procedure,
    holds_calibration,
    model_layout,
)
from hapticsim.systems.control.handle_position_controller import minimum_jerk

# Short runs for the grid-level tests: their point is bookkeeping (resume, workers), not accuracy.
QUICK = ProcedureSettings(move_s=0.5, hold_s=0.3, average_s=0.1)
COARSE_M = 0.12  # 14 candidate vertices of the delta device


def test_minimum_jerk_starts_and_ends_at_rest():
    start, target = np.array([0.0, 0.1, 0.2]), np.array([0.3, -0.1, 0.0])
    p0, v0 = minimum_jerk(start, target, 2.0, 0.0)
    p1, v1 = minimum_jerk(start, target, 2.0, 2.0)
    pm, vm = minimum_jerk(start, target, 2.0, 1.0)
    np.testing.assert_allclose(p0, start)
    np.testing.assert_allclose(p1, target)
    np.testing.assert_allclose(v0, 0, atol=1e-15)
    np.testing.assert_allclose(v1, 0, atol=1e-15)
    np.testing.assert_allclose(pm, 0.5 * (start + target))
    np.testing.assert_allclose(vm, 1.875 * (target - start) / 2.0)  # the peak speed of a minimum-jerk move


@pytest.mark.slow
def test_delta_holding_torques_match_the_statics_within_friction():
    """Driven 20 mm down to a vertex and held, the device needs the torques of eq. (11), up to what its
    joint friction (0.01 N*m Coulomb per motor in delta-hold) and the DAC step leave."""
    params = load_delta_parameters()
    calibrator = VertexCalibrator("delta", params, ProcedureSettings(move_s=1.0, hold_s=1.0))
    home = home_position(params)
    for target in (home, home + [0.04, -0.04, 0.02]):
        result = calibrator.calibrate(target + [0, 0, 0.02], target)
        F_e, M_a, ok = gravity_balance_batch(params, target[None])
        assert ok[0] and not result["saturated"]
        assert result["error_m"] < 2e-4
        np.testing.assert_allclose(result["torques_Nm"], M_a[0], atol=0.012)
        np.testing.assert_allclose(result["force_N"], F_e[0], atol=0.05)


def test_five_link_holding_torques_match_the_gravity_torque():
    params = load_five_link_parameters()
    calibrator = VertexCalibrator("five-link", params, ProcedureSettings(move_s=1.0, hold_s=1.0))
    q = np.array([0.0, 0.6, -0.2])
    target = FiveLinkModel(params).handle_position(q)
    result = calibrator.calibrate(target + [0, 0, 0.02], target)
    N = analytic.gravity_torque(params, q)
    assert result["error_m"] < 2e-4 and not result["saturated"]
    # five-link-hold's friction: 0.02 to 0.03 N*m Coulomb per joint.
    np.testing.assert_allclose(result["torques_Nm"], N, atol=0.03)
    np.testing.assert_allclose(result["force_N"], np.linalg.solve(analytic.jacobian(params, q).T, N), atol=0.1)


def test_every_vertex_is_approached_from_a_candidate_neighbour():
    layout = model_layout("delta", load_delta_parameters(), COARSE_M)
    for index in np.argwhere(layout.valid):
        start = approach_start(layout.valid, index)
        assert layout.valid[tuple(start)]
        assert np.abs(start - index).sum() == (0 if np.array_equal(start, index) else 1)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("grid") / "whole.npz"
    return calibrate_by_procedure("delta", load_delta_parameters(), COARSE_M, out, settings=QUICK)


@pytest.mark.slow
def test_the_procedure_calibrates_every_candidate(uninterrupted):
    layout = model_layout("delta", load_delta_parameters(), COARSE_M)
    assert uninterrupted.done.all()
    assert np.array_equal(uninterrupted.valid, layout.valid)  # all held, none saturated
    v = uninterrupted.valid
    # Even these 0.2 s holds land within a few tenths of a newton of the statics.
    assert np.abs(uninterrupted.forces_N[v] - layout.forces_N[v]).max() < 0.5


@pytest.mark.slow
def test_a_resumed_calibration_ends_identical_to_an_uninterrupted_one(tmp_path, uninterrupted):
    out = tmp_path / "resumed.npz"
    params = load_delta_parameters()
    partial = calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, max_vertices=5)
    assert 0 < (partial.done & partial.valid).sum() < uninterrupted.valid.sum()
    on_disk = load_grid(out)
    assert np.array_equal(on_disk.done, partial.done)  # the checkpoint holds what was finished
    # The rest in two worker processes: the order and the process do not change any vertex.
    resumed = calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, resume=True, workers=2)
    for name in ("valid", "done", "forces_N", "torques_Nm"):
        assert np.array_equal(getattr(resumed, name), getattr(uninterrupted, name)), name
    assert np.array_equal(load_grid(out).torques_Nm, uninterrupted.torques_Nm)


def test_resume_refuses_other_settings_and_other_devices(tmp_path):
    out = tmp_path / "grid.npz"
    params = load_delta_parameters()
    calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, max_vertices=1)
    with pytest.raises(ValueError, match="other settings"):
        calibrate_by_procedure("delta", params, COARSE_M, out, settings=ProcedureSettings(move_s=0.4, hold_s=0.3,
                                                                                          average_s=0.1), resume=True)
    with pytest.raises(ValueError, match="other parameters"):
        calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, resume=True, passive=True)
    with pytest.raises(ValueError, match="delta device"):
        calibrate_by_procedure("five-link", load_five_link_parameters(), COARSE_M, out, settings=QUICK, resume=True)


@pytest.mark.slow
def test_a_calibration_of_another_simulated_device_resumes_only_on_that_device(tmp_path):
    """The grid is the calibrator's parameter set's (its fingerprint); the simulated device's fingerprint is
    in its settings, so that a resume on another simulated device, or on the calibrator's own, is refused."""
    out = tmp_path / "grid.npz"
    params = load_delta_parameters()
    heavier = dataclasses.replace(params, m_e=0.39, m_1=0.26).validate()
    partial = calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, max_vertices=4,
                                     device_params=heavier)
    assert partial.fingerprint == parameter_fingerprint(params)
    assert partial.settings["simulated_device"] == parameter_fingerprint(heavier)
    assert holds_calibration(out, "delta", params, COARSE_M, settings=QUICK, device_params=heavier)
    assert not holds_calibration(out, "delta", params, COARSE_M, settings=QUICK)
    for other in (None, dataclasses.replace(heavier, m_e=0.40).validate()):
        with pytest.raises(ValueError, match="simulated device of fingerprint"):
            calibrate_by_procedure("delta", params, COARSE_M, out, settings=QUICK, resume=True, device_params=other)
    # The calibrator's own parameters given as the simulated device are no other device.
    own = tmp_path / "own.npz"
    grid = calibrate_by_procedure("delta", params, COARSE_M, own, settings=QUICK, max_vertices=1, device_params=params)
    assert "simulated_device" not in grid.settings
    assert holds_calibration(own, "delta", params, COARSE_M, settings=QUICK)
    # The heavier device needs more current at the same vertex: the plant is the one simulated.
    plain = calibrate_by_procedure("delta", params, COARSE_M, tmp_path / "plain.npz", settings=QUICK,
                                   max_vertices=4)
    done = partial.done & partial.valid & plain.valid
    assert done.any()
    assert np.all(np.abs(partial.torques_Nm[done]).sum(axis=-1) > np.abs(plain.torques_Nm[done]).sum(axis=-1))


def test_a_device_that_cannot_hold_a_vertex_leaves_it_invalid(tmp_path):
    """With the current limit at 0.1 A no motor can carry the device's weight: saturated, k_i = 0."""
    scenario = tmp_path / "weak.yaml"
    scenario.write_text("device: delta\ncontroller: {gravity: true, max_current: 0.1}\n"
                        "backend: !SimulatedDevice {}\ntest_bed: !Free {}\n")
    settings = ProcedureSettings(move_s=0.2, hold_s=0.2, average_s=0.1, scenario=str(scenario))
    grid = calibrate_by_procedure("delta", load_delta_parameters(), COARSE_M, tmp_path / "g.npz", settings=settings,
                                  max_vertices=2)
    candidates = model_layout("delta", load_delta_parameters(), COARSE_M).valid
    assert (grid.done & candidates).sum() == 2 and not grid.valid.any()


@pytest.mark.parametrize("field, value", [("move_s", 0.0), ("kd", -1.0), ("average_s", 5.0)])
def test_bad_settings_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        ProcedureSettings(**{field: value}).validate()


@pytest.mark.slow
def test_the_five_link_device_calibrates_by_procedure_too(tmp_path):
    params = load_five_link_parameters()
    grid = calibrate_by_procedure("five-link", params, 0.2, tmp_path / "five.npz", settings=QUICK)
    layout = model_layout("five-link", params, 0.2)
    assert grid.done.all() and grid.valid.sum() >= 0.75 * layout.valid.sum()
    v = grid.valid
    # The torques are the force mapped through J^T (up to the DAC step), and both are near the model's.
    from hapticsim.diagrams.devices.five_link.kinematics import five_link_inverse_kinematics_batch

    theta, ok = five_link_inverse_kinematics_batch(params, grid.vertex_positions()[v])
    assert ok.all()
    mapped = np.array([analytic.jacobian(params, q).T @ f for q, f in zip(theta, grid.forces_N[v])])
    assert np.abs(mapped - grid.torques_Nm[v]).max() < 5e-3
    assert np.abs(grid.forces_N[v] - layout.forces_N[v]).max() < 0.5
    assert np.abs(grid.torques_Nm[v] - layout.torques_Nm[v]).max() < 0.1


class PicklingExecutor(Executor):
    """A stand-in for a cluster engine's executor: every task and result crosses a pickle boundary."""

    def __init__(self):
        self.tasks = 0

    def submit(self, fn, /, *args, **kwargs):
        self.tasks += 1
        fn, args = pickle.loads(pickle.dumps((fn, args)))
        future = Future()
        future.set_result(pickle.loads(pickle.dumps(fn(*args, **kwargs))))
        return future


@pytest.mark.slow
def test_any_executor_can_run_the_calibration(tmp_path, uninterrupted):
    executor = PicklingExecutor()
    grid = calibrate_by_procedure("delta", load_delta_parameters(), COARSE_M, tmp_path / "g.npz", settings=QUICK,
                                  executor=executor)
    assert executor.tasks > 1
    assert np.array_equal(grid.torques_Nm, uninterrupted.torques_Nm)
