"""A linear stage's motion profile and the drive that makes its carriage follow it."""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

STAGE_DRIVE_BANDWIDTH_HZ = 50.0  # Hz, the stage's position loop (critically damped), on top of feedforward


def acceleration_end(acceleration, cruise_speed, start_time, jerk_time) -> float:
    """When the acceleration phase ends and the cruise begins (s)."""
    return start_time + cruise_speed / acceleration + jerk_time


def stage_profile(t, acceleration, cruise_speed, start_time, jerk_time, direction):
    """(x, v, a) of the stage at time(s) t: m, m/s, m/s^2 along world x from its start position.

    At rest until start_time (s); then the acceleration ramps linearly from 0 to `acceleration`
    (m/s^2) over jerk_time (s), holds, and ramps back to 0 over jerk_time as the speed reaches
    cruise_speed (m/s), which it keeps. direction +1 or -1 gives the sign of the motion along x.
    """
    t = np.asarray(t, dtype=float)
    A, T = acceleration, jerk_time
    t0, t1 = start_time, acceleration_end(acceleration, cruise_speed, start_time, jerk_time)
    x, v, a = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    x0 = v0 = 0.0
    # Piecewise-linear acceleration, integrated exactly segment by segment.
    for begin, end, a_begin, a_end in ((t0, t0 + T, 0.0, A), (t0 + T, t1 - T, A, A), (t1 - T, t1, A, 0.0)):
        length = end - begin
        if length <= 0:
            continue
        slope = (a_end - a_begin) / length
        inside = (t > begin) & (t <= end)
        tau = t[inside] - begin
        a[inside] = a_begin + slope * tau
        v[inside] = v0 + a_begin * tau + slope * tau**2 / 2
        x[inside] = x0 + v0 * tau + a_begin * tau**2 / 2 + slope * tau**3 / 6
        x0, v0 = x0 + v0 * length + a_begin * length**2 / 2 + slope * length**3 / 6, v0 + (a_begin + a_end) / 2 * length
    after = t > t1
    v[after] = v0
    x[after] = x0 + v0 * (t[after] - t1)
    s = float(direction)
    return s * x, s * v, s * a


class StageDrive(LeafSystem):
    """The linear stage's drive: the force on its carriage that makes it follow its profile.

    .. pydrake_system::

        name: StageDrive
        input_ports:
        - stage_state
        output_ports:
        - spatial_forces

    stage_state: [x (m), v (m/s)] of the stage's prismatic joint. spatial_forces: one
    ExternallyAppliedSpatialForce on the carriage along world x,
    F = m a_ff + m w^2 (x_ref - x) + 2 m w (v_ref - v), with a_ff the mean profile acceleration over
    the coming plant step (so that a free carriage's velocity lands on the profile at the next sample)
    and w = 2 pi bandwidth_hz. The force is applied explicitly by the discrete plant: the loop is kept
    well inside what a step h integrates (w h ~ 0.3 at 50 Hz and 1 ms).

    Args:
        body_index: the carriage's body index.
        mass: the carriage's mass (kg, > 0).
        time_step: the plant's step (s, > 0).
        acceleration (m/s^2, > 0), cruise_speed (m/s, > 0), start_time (s), jerk_time (s),
            direction (+1 or -1): the profile (stage_profile).
        bandwidth_hz: the position loop's bandwidth (Hz, > 0).
    """

    def __init__(self, body_index, mass, time_step, *, acceleration, cruise_speed, start_time, jerk_time, direction,
                 bandwidth_hz=STAGE_DRIVE_BANDWIDTH_HZ):
        super().__init__()
        for name, value in (("mass", mass), ("time_step", time_step), ("acceleration", acceleration),
                            ("cruise_speed", cruise_speed), ("bandwidth_hz", bandwidth_hz)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"StageDrive.{name} must be positive and finite (got {value})")
        if direction not in (1, -1):
            raise ValueError(f"StageDrive.direction must be +1 or -1 (got {direction})")
        self._profile = dict(acceleration=acceleration, cruise_speed=cruise_speed, start_time=start_time,
                             jerk_time=jerk_time, direction=direction)
        self._body = body_index
        self._m, self._h = float(mass), float(time_step)
        w = 2 * math.pi * bandwidth_hz
        self._kp, self._kd = self._m * w**2, 2 * self._m * w
        self._state = self.DeclareVectorInputPort("stage_state", 2)
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: Value[list[ExternallyAppliedSpatialForce]]([]), self._calc
        )

    def _calc(self, context, output):
        t = context.get_time()
        x, v = self._state.Eval(context)
        (x_ref, x_next), (v_ref, v_next), _ = stage_profile([t, t + self._h], **self._profile)
        a_ff = (v_next - v_ref) / self._h
        force = self._m * a_ff + self._kp * (x_ref - x) + self._kd * (v_ref - v)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._body
        applied.p_BoBq_B = np.zeros(3)
        applied.F_Bq_W = SpatialForce(np.zeros(3), np.array([force, 0.0, 0.0]))
        output.set_value([applied])
