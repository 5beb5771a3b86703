"""Faults injected between the station and the controller, for the safety battery (`hapticsim safety-check`).

Non-finite readings are injected here, after the plant, because MultibodyPlant.SetPositions aborts on NaN.
"""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import positive_int

NEVER = (math.inf, math.inf)


def _window(name, value):
    start, end = (float(v) for v in value)
    if not (start <= end and not math.isnan(start)):
        raise ValueError(f"{name} must be (start, end) s with start <= end, got {value}")
    return start, end


class FaultInjector(LeafSystem):
    """Passes the station's readings and the desired force to the controller, altered in time windows.

    .. pydrake_system::

        name: FaultInjector
        input_ports:
        - encoder_angle
        - encoder_sample
        - desired_force
        output_ports:
        - encoder_angle
        - encoder_sample
        - desired_force
        - safety_enable
        - safety_stop

    encoder_angle: (n,) rad; encoder_sample: (1,) count; desired_force: (3,) N; safety_enable and
    safety_stop: (1,) 0 or 1. Each window is (start, end) s, active for start <= t < end (NEVER: never).

    Args:
        num_motors: n (>= 1).
        period: s, > 0: the hold of the readings samples them at this period.
        force: (3,) N (NaN, inf or huge allowed): replaces desired_force in force_window.
        encoder: rad (NaN or inf allowed): replaces the first encoder angle in encoder_window.
        freeze_window: the readings (angles and sample count) stay as they were at its start.
        stop_window: where safety_stop is 1; enable_windows: a list of windows where safety_enable is 1.
    """

    def __init__(self, num_motors, period, *, force=None, force_window=NEVER, encoder=None, encoder_window=NEVER,
                 freeze_window=NEVER, stop_window=NEVER, enable_windows=()):
        super().__init__()
        n = positive_int("num_motors", num_motors)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        if force is not None and np.shape(force) != (3,):
            raise ValueError(f"force must be 3 values in N, got {force}")
        self._force = None if force is None else np.asarray(force, dtype=float)
        self._encoder = None if encoder is None else float(encoder)
        self._windows = {name: _window(name, value) for name, value in (
            ("force_window", force_window), ("encoder_window", encoder_window), ("freeze_window", freeze_window),
            ("stop_window", stop_window))}
        self._enable_windows = [_window("enable_windows", value) for value in enable_windows]
        self._angle = self.DeclareVectorInputPort("encoder_angle", n)
        self._sample = self.DeclareVectorInputPort("encoder_sample", 1)
        self._desired = self.DeclareVectorInputPort("desired_force", 3)
        # The last readings before a freeze: sampled every period until the freeze starts.
        self._held = self.DeclareDiscreteState(n + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._hold)
        self.DeclareInitializationDiscreteUpdateEvent(self._hold)
        self.DeclareVectorOutputPort("encoder_angle", n, self._calc_angle)
        self.DeclareVectorOutputPort("encoder_sample", 1, self._calc_sample)
        self.DeclareVectorOutputPort("desired_force", 3, self._calc_force)
        self.DeclareVectorOutputPort("safety_enable", 1, self._calc_enable)
        self.DeclareVectorOutputPort("safety_stop", 1, lambda c, o: o.SetAtIndex(0, self._in(c, "stop_window")))
        self._n = n

    def _in(self, context, window) -> float:
        start, end = self._windows[window]
        return 1.0 if start <= context.get_time() < end else 0.0

    def _calc_enable(self, context, output):
        t = context.get_time()
        output.SetAtIndex(0, 1.0 if any(start <= t < end for start, end in self._enable_windows) else 0.0)

    def _hold(self, context, discrete_state):
        if not self._in(context, "freeze_window"):
            discrete_state.get_mutable_vector(self._held).SetFromVector(
                np.concatenate([self._angle.Eval(context), self._sample.Eval(context)]))

    def _calc_angle(self, context, output):
        if self._in(context, "freeze_window"):
            angles = context.get_discrete_state(self._held).value()[: self._n].copy()
        else:
            angles = self._angle.Eval(context).copy()
        if self._encoder is not None and self._in(context, "encoder_window"):
            angles[0] = self._encoder
        output.SetFromVector(angles)

    def _calc_sample(self, context, output):
        frozen = self._in(context, "freeze_window")
        output.SetAtIndex(0, context.get_discrete_state(self._held).value()[self._n] if frozen
                          else self._sample.Eval(context)[0])

    def _calc_force(self, context, output):
        use = self._force is not None and self._in(context, "force_window")
        output.SetFromVector(self._force if use else self._desired.Eval(context))
