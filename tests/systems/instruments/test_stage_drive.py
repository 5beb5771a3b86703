"""The stage profile in closed form (rest, jerk ramps, constant acceleration, cruise) and StageDrive's force."""

import math

import numpy as np
import pytest
from pydrake.multibody.tree import BodyIndex

from hapticsim.systems.instruments.stage_drive import StageDrive, acceleration_end, stage_profile

PROFILE = dict(acceleration=5.0, cruise_speed=0.5, start_time=0.1, jerk_time=0.02, direction=1)


def test_the_profile_rests_ramps_accelerates_and_cruises():
    A, T, t0 = 5.0, 0.02, 0.1
    t1 = acceleration_end(**{k: PROFILE[k] for k in ("acceleration", "cruise_speed", "start_time", "jerk_time")})
    assert t1 == pytest.approx(t0 + 0.5 / A + T)
    x, v, a = stage_profile([0.0, t0], **PROFILE)
    assert np.all(x == 0) and np.all(v == 0) and np.all(a == 0)
    # Jerk ramp: a = A tau / T, v = A tau^2 / (2 T), x = A tau^3 / (6 T).
    tau = 0.013
    x, v, a = stage_profile(t0 + tau, **PROFILE)
    assert (x, v, a) == pytest.approx((A * tau**3 / (6 * T), A * tau**2 / (2 * T), A * tau / T), rel=1e-12)
    # Constant acceleration, from the ramp's end state (x = A T^2 / 6, v = A T / 2).
    tau = 0.05
    x, v, a = stage_profile(t0 + T + tau, **PROFILE)
    expected = (A * T**2 / 6 + A * T / 2 * tau + A * tau**2 / 2, A * T / 2 + A * tau, A)
    assert (x, v, a) == pytest.approx(expected, rel=1e-12)
    # Cruise: the speed reached, and the phase covered cruise_speed times half its length.
    x, v, a = stage_profile([t1, t1 + 0.3], **PROFILE)
    assert v == pytest.approx([0.5, 0.5], rel=1e-12) and np.all(a == 0)
    assert x[0] == pytest.approx(0.5 * (t1 - t0) / 2, rel=1e-12)
    assert x[1] - x[0] == pytest.approx(0.5 * 0.3, rel=1e-12)


def test_the_profile_is_its_own_derivative_and_mirrors_with_direction():
    t = np.linspace(0.0, 0.5, 2001)
    x, v, a = stage_profile(t, **PROFILE)
    h = 1e-7
    x_plus, v_plus, _ = stage_profile(t + h, **PROFILE)
    x_minus, v_minus, _ = stage_profile(t - h, **PROFILE)
    np.testing.assert_allclose((x_plus - x_minus) / (2 * h), v, atol=1e-6)
    np.testing.assert_allclose((v_plus - v_minus) / (2 * h), a, atol=1e-4)  # a is continuous: no steps
    back = stage_profile(t, **(PROFILE | dict(direction=-1)))
    for forward, mirrored in zip((x, v, a), back):
        np.testing.assert_array_equal(mirrored, -forward)
    # jerk_time 0: the printed step profile, a = A for the whole phase.
    _, _, a_step = stage_profile([0.1001, 0.1999], **(PROFILE | dict(jerk_time=0.0)))
    np.testing.assert_array_equal(a_step, [5.0, 5.0])


def drive_force(drive, t, x, v):
    context = drive.CreateDefaultContext()
    context.SetTime(t)
    drive.GetInputPort("stage_state").FixValue(context, [x, v])
    (applied,) = drive.GetOutputPort("spatial_forces").Eval(context)
    return applied


@pytest.mark.parametrize("t, dx, dv", [(0.05, 0.0, 0.0), (0.111, 1e-4, -2e-3), (0.16, -3e-5, 0.01), (0.4, 2e-4, 0.0)])
def test_the_drive_force_is_feedforward_plus_a_critically_damped_position_loop(t, dx, dv):
    m, h, bandwidth = 10.0, 1e-3, 50.0
    drive = StageDrive(BodyIndex(3), m, h, **PROFILE, bandwidth_hz=bandwidth)
    (x_ref, _), (v_ref, v_next), _ = stage_profile([t, t + h], **PROFILE)
    applied = drive_force(drive, t, x_ref + dx, v_ref + dv)
    w = 2 * math.pi * bandwidth
    expected = m * (v_next - v_ref) / h - m * w**2 * dx - 2 * m * w * dv
    assert int(applied.body_index) == 3
    np.testing.assert_array_equal(applied.p_BoBq_B, np.zeros(3))
    np.testing.assert_allclose(applied.F_Bq_W.rotational(), np.zeros(3), atol=0)
    np.testing.assert_allclose(applied.F_Bq_W.translational(), [expected, 0.0, 0.0], rtol=1e-12, atol=1e-9)


def test_a_free_carriage_driven_by_the_feedforward_lands_on_the_profile():
    """Semi-implicit Euler, as the discrete plant steps a free body: v_next = v + h F / m lands on the profile."""
    m, h = 10.0, 1e-3
    drive = StageDrive(BodyIndex(1), m, h, **PROFILE)
    x, v = 0.0, 0.0
    for k in range(400):
        force = drive_force(drive, k * h, x, v).F_Bq_W.translational()[0]
        v += h * force / m
        x += h * v
    x_ref, v_ref, _ = stage_profile(400 * h, **PROFILE)
    assert abs(v - v_ref) < 1e-9 and abs(x - x_ref) < 1e-6


@pytest.mark.parametrize("bad", [dict(mass=0.0), dict(time_step=-1e-3), dict(acceleration=0.0),
                                 dict(cruise_speed=float("nan")), dict(direction=0), dict(bandwidth_hz=0.0)])
def test_bad_arguments_are_refused(bad):
    kwargs = dict(body_index=BodyIndex(1), mass=10.0, time_step=1e-3) | PROFILE | bad
    with pytest.raises(ValueError):
        StageDrive(**kwargs)
