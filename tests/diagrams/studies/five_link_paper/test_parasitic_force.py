"""The parasitic-force experiment (Figs. 9, 10 of the five-link paper): a linear stage drags the handle
along x while the device commands zero force. Physical checks on short runs, and the metrics on
synthetic arrays."""

import math
from pathlib import Path

import numpy as np
import pytest

from hapticsim.diagrams.common.reference import FIVE_LINK
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.diagrams.scenarios.overrides import apply_overrides, with_backend
from hapticsim.diagrams.scenarios.scenario import Scenario, load_scenario
from hapticsim.diagrams.simulation.run import simulate, summarize
from hapticsim.diagrams.studies.five_link_paper import parasitic_force as pf
from hapticsim.diagrams.test_beds import LinearStage
from hapticsim.hardware.stub_driver import DriverStub
from hapticsim.systems.compensation.friction import friction_torque

NO_FRICTION = ["backend.friction.coulomb=[0.0, 0.0, 0.0]", "backend.friction.viscous=[0.0, 0.0, 0.0]"]
PEAK_RUN = 0.3  # s: past the peak window (acceleration ends at 0.22 s, the window at 0.27 s)


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(pf.SCENARIO)


def run(scenario, overrides, duration=None):
    name, base = scenario
    return simulate(name, apply_overrides(base, overrides), duration=duration)


@pytest.fixture(scope="module")
def none_frictionless(scenario):
    return run(scenario, pf.case_overrides("none") + NO_FRICTION, PEAK_RUN)


@pytest.fixture(scope="module")
def none_with_friction(scenario):
    return run(scenario, pf.case_overrides("none"))  # the whole run: the tail is symmetric about x = 0


def stage_window(log):
    return log.scenario.test_bed.start_time, log.scenario.test_bed.acceleration_end()


# --- the test bed ------------------------------------------------------------------------------------


def test_builtin_scenario_is_a_linear_stage_on_the_simulated_device(scenario):
    _, base = scenario
    assert isinstance(base.test_bed, LinearStage)
    assert not (base.controller.gravity or base.controller.inertia or base.controller.friction)
    assert base.controller.friction_estimate == base.backend.friction  # the estimate is the truth
    with pytest.raises(ValueError, match="LinearStage test bed needs the SimulatedDevice"):
        Scenario(backend=DriverStub(), test_bed=LinearStage()).validate()
    with pytest.raises(ValueError, match="LinearStage test bed needs the simulated plant"):
        with_backend(base, "stub")


def test_linear_stage_yaml_tag_and_validation(tmp_path):
    path = tmp_path / "drag.yaml"
    path.write_text("duration: 0.2\ntest_bed: !LinearStage {cruise_speed: 0.3, direction: -1}\n")
    _, loaded = load_scenario(str(path))
    assert loaded.test_bed == LinearStage(cruise_speed=0.3, direction=-1)
    for bad in ("{direction: 2}", "{jerk_time: 0.5}", "{acceleration: 0}", "{stiffness: -1.0}"):
        path.write_text(f"test_bed: !LinearStage {bad}\n")
        with pytest.raises(ValueError, match="LinearStage"):
            load_scenario(str(path))


@pytest.mark.parametrize("jerk_time", [0.0, 0.02])
def test_profile_accelerates_then_cruises(jerk_time):
    stage = LinearStage(acceleration=5.0, cruise_speed=0.5, start_time=0.1, jerk_time=jerk_time, direction=-1)
    t1 = stage.acceleration_end()
    assert t1 == pytest.approx(0.1 + 0.1 + jerk_time)
    t = np.linspace(0.0, 0.6, 6001)
    x, v, a = stage.profile(t)
    assert np.all(x[t <= 0.1] == 0) and np.all(v[t <= 0.1] == 0)
    # Distance of the phase: the mean speed is half the cruise speed.
    assert stage.profile([t1])[0][0] == pytest.approx(-0.5 * 0.5 * (0.1 + jerk_time), rel=1e-12)
    assert np.allclose(v[t >= t1], -0.5) and np.allclose(a[t > t1], 0.0)
    # The acceleration integrates to the speed, the speed to the travel (trapezoid rule, fine grid).
    assert np.allclose(np.concatenate([[0], np.cumsum((a[1:] + a[:-1]) / 2 * np.diff(t))]), v, atol=2e-3)
    assert np.allclose(np.concatenate([[0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))]), x, atol=1e-6)
    middle = (t > 0.1 + jerk_time + 1e-9) & (t < t1 - jerk_time - 1e-9)
    assert np.allclose(a[middle], -5.0)


def test_stage_follows_its_profile(none_frictionless):
    log = none_frictionless
    stage = log.scenario.test_bed
    x, v = log.signals["stage_state"].T
    x_ref, _, _ = stage.profile(log.time)
    assert np.abs(x - x_ref).max() < 5e-5  # m, against a travel of 6 cm by then
    # The discrete plant's velocity at a sample is the mean over the step that led to it (its position
    # moves by h v per step), so it is compared with the profile's mean speed over that step.
    h = log.scenario.controller.period
    x_before, _, _ = stage.profile(log.time - h)
    assert np.abs(v - (x_ref - x_before) / h)[1:].max() < 1e-3  # m/s, against 0.5 m/s
    assert x[-1] > 0.05  # it really moved


# --- physics ------------------------------------------------------------------------------------------


def test_uncompensated_frictionless_peak_is_the_handles_mass_times_the_acceleration(none_frictionless):
    """m_eff a. The stage's sensor holds the handle in y and z too, so the handle is accelerated along
    x with y, z fixed: F = Lambda a e_x, Lambda = J^-T M J^-1 (M with the reflected rotor inertia), and
    the x reading is Lambda_xx a. (1 / (e_x^T J M^-1 J^T e_x), the mass felt when y, z are free, is 5 %
    lower here.) With gravity uncompensated the handle rests on the sensor: the reading before the
    stage starts is that load, tared off as an experimenter would; it changes by under 0.1 N over the
    3 cm of the acceleration phase. 10 % covers that and the edge of the jerk ramp."""
    log = none_frictionless
    q0 = np.asarray(log.scenario.initial_q)
    model = FiveLinkModel(load_five_link_parameters())
    J = model.jacobian(q0)
    M = model.mass_matrix(q0) + np.diag(model.rotor_inertia_reflected())
    lambda_xx = (np.linalg.inv(J).T @ M @ np.linalg.inv(J))[0, 0]
    free_yz = 1.0 / (J @ np.linalg.solve(M, J.T))[0, 0]
    assert free_yz < lambda_xx < 1.1 * free_yz
    t0, t1 = stage_window(log)
    force_x = log.signals["sensor_force"][:, 0]
    tared = force_x - force_x[np.searchsorted(log.time, t0) - 1]
    expected = lambda_xx * log.scenario.test_bed.acceleration
    assert pf.peak_N(log.time, tared, t0, t1) == pytest.approx(expected, rel=0.10)
    # The handle lags the stage: it pulls back on the sensor (-x) while the stage accelerates (+x).
    assert tared[(log.time > t0 + 0.03) & (log.time < t1 - 0.03)].max() < -0.9 * expected


def test_dynamics_compensation_lowers_the_peak(scenario, none_frictionless):
    """Without friction, the peak of the tared uncompensated run against gravity + inertia compensation."""
    t0, t1 = stage_window(none_frictionless)
    force_x = none_frictionless.signals["sensor_force"][:, 0]
    uncompensated = pf.peak_N(none_frictionless.time, force_x - force_x[np.searchsorted(none_frictionless.time, t0) - 1],
                              t0, t1)
    compensated = run(scenario, pf.case_overrides("dynamics") + NO_FRICTION, PEAK_RUN)
    assert np.abs(compensated.signals["sensor_force"][compensated.time < t0, 0]).max() < 0.05  # no load at rest
    peak = summarize(compensated)["peak_N"]
    assert peak < 0.95 * uncompensated
    # Gravity alone compensated peaks like the uncompensated run: it is the inertia term that works.
    gravity_only = summarize(run(scenario, ["controller.gravity=true"] + NO_FRICTION, PEAK_RUN))["peak_N"]
    assert gravity_only == pytest.approx(uncompensated, rel=0.05) and peak < 0.95 * gravity_only


def test_uncompensated_tail_is_the_friction_torques_mapped_to_the_handle(none_with_friction):
    """tail_N against mean |(J^-T tau_f(theta_dot))_x| along the run's own joint motion. The tail is
    symmetric about x = 0, where the x parts of the handle's gravity load (up to 0.3 N at the tail's
    ends) and of the velocity-product dynamics are odd in x: they cancel in the mean while F_x keeps its
    sign, so the tail is the friction's to within a few percent: tolerance 5 %."""
    log = none_with_friction
    model = FiveLinkModel(load_five_link_parameters())
    theta = log.signals["joint_angle"]
    theta_dot = np.gradient(theta, log.time, axis=0)
    friction = log.scenario.backend.friction
    tail = log.time >= pf.stage_windows(log.scenario.test_bed)["tail_start_s"]
    mapped = np.array([np.linalg.solve(model.jacobian(q).T, friction_torque(friction, w))[0]
                       for q, w in zip(theta[tail], theta_dot[tail])])
    assert np.all(np.abs(mapped) > 0.3)  # friction is there all along the tail, one sign
    summary = summarize(log)
    assert summary["tail_N"] == pytest.approx(np.abs(mapped).mean(), rel=0.05)
    # The scenario's friction is set for the paper's 0.8 N.
    assert summary["tail_N"] == pytest.approx(FIVE_LINK["parasitic_tail_none_N"].value, abs=0.1)
    assert {"peak_N", "tail_N", "ringing_N"} <= set(summary) and "force_error_N" not in summary


def test_friction_compensation_lowers_the_tail(scenario, none_with_friction):
    compensated = summarize(run(scenario, pf.case_overrides("dynamics+coulomb")))
    assert compensated["tail_N"] < 0.5 * summarize(none_with_friction)["tail_N"]


@pytest.mark.slow
def test_run_parasitic_force_reduced_and_its_figures(tmp_path):
    lines, logs = [], {}
    result = pf.run_parasitic_force(cases=("none",), cutoffs_hz=(10.0,), duration=0.4, progress=lines.append,
                                    logs=logs)
    assert set(result["cases"]) == {"none"} and set(result["cases"]["none"]) == {"peak_N", "tail_N", "ringing_N", "rest_force_N"}
    assert all(isinstance(value, float) for value in result["cases"]["none"].values())
    assert result["cutoff_sweep"]["cutoff_Hz"] == [10.0] and len(result["cutoff_sweep"]["ringing_N"]) == 1
    assert result["settings"]["stage"]["cruise_speed_m_s"] == 0.5 and result["settings"]["duration_s"] == 0.4
    assert len(lines) == 2 and all(isinstance(line, str) and line for line in lines)
    figure = tmp_path / "fig10.png"
    pf.plot_parasitic_force(logs, figure)
    pf.plot_cutoff_sweep(result, tmp_path / "sweep.png")
    for path in (figure, tmp_path / "sweep.png"):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with_figures = pf.run_parasitic_force(cases=("dynamics",), cutoffs_hz=(), duration=0.3, out_dir=tmp_path / "out")
    assert with_figures["cutoff_sweep"] == {"cutoff_Hz": [], "ringing_N": []}
    assert [Path(path).name for path in with_figures["figures"].values()] == [pf.FIGURE_CASES]
    assert Path(next(iter(with_figures["figures"].values()))).is_file()
    with pytest.raises(ValueError, match="unknown case"):
        pf.run_parasitic_force(cases=("gravity",), cutoffs_hz=())


# --- the metrics on synthetic arrays -----------------------------------------------------------------


def test_peak_is_the_largest_magnitude_inside_its_window():
    t = np.arange(0, 1.0, 1e-3)
    f = np.zeros_like(t)
    f[np.searchsorted(t, 0.25)] = -2.0  # inside [0.1, 0.2 + grace 0.05]
    f[np.searchsorted(t, 0.3)] = 5.0  # after the window
    f[np.searchsorted(t, 0.05)] = 4.0  # before it
    assert pf.peak_N(t, f, 0.1, 0.2) == 2.0
    assert pf.peak_N(t, f, 0.1, 0.2, grace=0.0) == 0.0
    with pytest.raises(ValueError):
        pf.peak_N(t, f, 2.0, 3.0)


def test_tail_is_the_mean_magnitude_after_its_start():
    t = np.arange(0, 1.0, 1e-3)
    f = np.where(t < 0.5, 3.0, -0.8 + 0.1 * np.sin(2 * np.pi * 20 * t))  # whole periods after 0.5 s
    assert pf.tail_N(t, f, 0.5) == pytest.approx(0.8, rel=1e-6)
    assert pf.tail_N(t, f, 0.0, 0.4) == pytest.approx(3.0)


def test_ringing_is_the_rms_about_the_moving_mean():
    t = np.arange(0, 1.0, 1e-3)
    amplitude = 0.3
    # A slow drift (kept by the moving mean) plus a 40 Hz ringing (two periods per 50 ms window).
    f = -0.8 - 0.5 * t + amplitude * np.sin(2 * np.pi * 40 * t)
    assert pf.ringing_N(t, f, 0.3) == pytest.approx(amplitude / math.sqrt(2), rel=0.02)
    assert pf.ringing_N(t, -0.8 - 0.5 * t, 0.3) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError):
        pf.ringing_N(t, f, 0.98)  # a tail shorter than the window
    with pytest.raises(ValueError):
        pf.moving_mean(f, 4)
    assert np.allclose(pf.moving_mean([1.0, 2.0, 3.0, 4.0, 5.0], 3), [2.0, 3.0, 4.0])


def test_stage_metrics_use_the_stage_windows_and_are_none_when_the_run_is_short():
    stage = LinearStage()  # acceleration 0.1 .. 0.22 s, tail from 0.32 s
    windows = pf.stage_windows(stage)
    assert windows["acceleration_s"] == [0.1, pytest.approx(0.22)]
    assert windows["peak_window_s"][1] == pytest.approx(0.22 + pf.PEAK_GRACE_S)
    assert windows["tail_start_s"] == pytest.approx(0.22 + pf.TAIL_SETTLE_S)
    t = np.arange(0, 0.8, 1e-3)
    force = np.zeros((t.size, 3))
    force[:, 0] = np.where(t < 0.1, 0.0, np.where(t < 0.27, -1.5, -0.8))
    force[:, 1] = 9.0  # other components do not count
    metrics = pf.stage_metrics(t, force, stage)
    assert metrics == {"peak_N": 1.5, "tail_N": pytest.approx(0.8), "ringing_N": pytest.approx(0.0, abs=1e-12),
                       "rest_force_N": 0.0}
    short = pf.stage_metrics(t[t < 0.3], force[t < 0.3], stage)
    assert short["peak_N"] == 1.5 and short["tail_N"] is None and short["ringing_N"] is None
    # A static load on the sensor before the stage moves is tared off the peak (not off the tail).
    loaded = force.copy()
    loaded[:, 0] += 0.6
    tared = pf.stage_metrics(t, loaded, stage)
    assert tared["rest_force_N"] == pytest.approx(0.6) and tared["peak_N"] == pytest.approx(1.5)
    assert tared["tail_N"] == pytest.approx(0.2)
