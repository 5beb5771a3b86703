"""The one place that can turn the force off: enabling ramp, force and speed limits, watchdog, latched faults.

A state machine with named states and causes (Force Dimension's force-off causes, dVRK's arm states):

    DISABLED --enable--> ENABLING --force calm, then ramp 0 -> 1--> ENABLED
    ENABLING / ENABLED --any cause--> FAULT (zero torque, the cause kept)
    DISABLED / FAULT --enable, once no cause is present--> ENABLING (never by itself)

Where it sits: between the compensators and the motor current stage, in place of the torque sum. It
takes the rendered torque T(theta) F and the compensation torque apart, with the desired force F
itself, because the force clamp acts on the handle force: T F is linear in F, so clamping |F| to the
limit is scaling the rendered torque alone, without a second evaluation of T and without touching
gravity compensation (which holds the device and is no force on the hand). The joint-torque limits
then act on the sum, scaled together so that the motors' command keeps its direction. Downstream,
the current stage's per-channel clip and its NaN latch stay as a second line that the supervisor
never lets act.
"""

import math
from enum import IntEnum

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem, ValueProducer

from hapticsim.systems.validation import positive_int


class SafetyState(IntEnum):
    DISABLED = 0  # no current; waits for an enable
    ENABLING = 1  # no current until the commanded force is calm, then the ramp
    ENABLED = 2  # the supervised command
    FAULT = 3  # no current; latched until a new enable with no cause present


class FaultCause(IntEnum):
    NONE = 0
    NAN = 1  # a non-finite value in any input
    FORCE = 2  # a commanded handle force beyond the fault limit
    VELOCITY = 3  # the handle speed beyond the threshold (brake)
    WATCHDOG = 4  # no new encoder sample for the watchdog time
    SOFTWARE = 5  # the stop input
    ENCODER = 6  # a finite reading the device's model cannot take (no configuration closes its loops)
    COMM_LOSS = 7  # the link to the device lost 20 states in a row (hardware/udp_driver.py)


# Discrete state layout.
_STATE, _CAUSE, _RAMP, _CALM, _LAST_SAMPLE, _STALE, _LAST_ENABLE = range(7)
_ACTIVE = (float(SafetyState.ENABLING), float(SafetyState.ENABLED))


def _nonnegative(name, value, unit, *, allow_inf=False):
    if not (np.ndim(value) == 0 and (math.isfinite(value) or (allow_inf and value == math.inf)) and value >= 0):
        raise ValueError(f"{name} must be a non-negative {'' if allow_inf else 'finite '}number, got {value}{unit}")
    return float(value)


class SafetySupervisor(LeafSystem):
    """Supervises the joint torque command: states, limits, watchdog and stop, with the cause of a force-off.

    .. pydrake_system::

        name: SafetySupervisor
        input_ports:
        - rendering_torque
        - compensation_torque
        - desired_force
        - joint_angle
        - joint_velocity
        - encoder_sample (optional)
        - enable (optional)
        - stop (optional)
        - reading_ok (optional)
        output_ports:
        - joint_torque
        - state
        - cause
        - force_scale
        - fault

    rendering_torque: (n,) N*m, T(theta) F. compensation_torque: (n,) N*m, the compensators' sum.
    desired_force: (3,) N, F. joint_angle: (n,) rad. joint_velocity: (n,) rad/s (filtered).
    encoder_sample: (1,) count, a number that changes with every new encoder reading. enable, stop:
    (1,) each, on above 0.5. reading_ok: (1,) below 0.5 for a reading the model cannot take
    (ReadingGuard's). An optional input left unconnected is off (no watchdog, no enable, no stop, every
    reading ok).

    joint_torque: (n,) N*m, r (c j rendering_torque + compensation_torque), where r is the ramp (1 when
    ENABLED) and c = min(1, force_limit / |F|) clamps the handle force keeping its direction; when a
    channel would exceed its torque_limit the rendered part is scaled by the largest j that keeps
    every channel within its limit, compensation kept whole, so the displayed force keeps its
    direction (when scale_saturated; else the current stage clips each channel). If the compensation
    alone exceeds a limit, the whole command is scaled instead. Zero in DISABLED and
    FAULT, during ENABLING until the force is calm, and at once (direct feedthrough) for a non-finite
    input, a stop or a force beyond force_fault_limit. state: (1,) a SafetyState. cause: (1,) the
    FaultCause of the last fault (NONE when not faulted). force_scale: (1,) r c j, the factor on the
    displayed handle force. fault: (1,) 1.0 while in FAULT or while a cause is present, else 0.0.

    A periodic discrete update latches the causes: those above, the handle speed beyond speed_limit
    (from handle_speed(theta, theta_dot)) and the watchdog (the same encoder_sample for watchdog_time).
    In ENABLING the force engages after |F| has stayed under engage_force for more than engage_ticks
    ticks, then rises linearly over ramp_time. A rising edge of enable starts ENABLING from DISABLED or
    FAULT when no cause is present; nothing else leaves FAULT.

    Args:
        num_motors: n (>= 1).
        period: s, > 0, the control period.
        torque_limit: N*m, (n,) or scalar, > 0: the joint torque at each channel's current limit (I_max K G).
        force_limit: N, > 0 (inf: no clamp), the handle force magnitude the command is clamped to.
        force_fault_limit: N, >= force_limit: a commanded |F| above it is a FORCE fault.
        speed_limit: m/s, > 0 (inf: no check), the handle speed threshold.
        handle_speed: (theta, theta_dot) -> m/s, or None (no speed check).
        watchdog_time: s, >= 0 (0: off).
        ramp_time: s, >= 0 (0: engage at once).
        initial_state: the SafetyState a new context starts in (DISABLED or ENABLED).
        scale_saturated: scale the channels together (True) or leave the clip to the current stage.
        engage_force: N, > 0; engage_ticks: ticks, >= 0.
    """

    def __init__(self, num_motors, period, torque_limit, *, force_limit, force_fault_limit, speed_limit,
                 handle_speed=None, watchdog_time=0.03, ramp_time=2.0, initial_state=SafetyState.ENABLED,
                 scale_saturated=True, engage_force=0.2, engage_ticks=3):
        super().__init__()
        n = positive_int("num_motors", num_motors)
        if not (np.ndim(period) == 0 and math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        limits = np.broadcast_to(np.asarray(torque_limit, dtype=float), (n,)) if np.ndim(torque_limit) == 0 \
            else np.asarray(torque_limit, dtype=float)
        if limits.shape != (n,) or not (np.all(np.isfinite(limits)) and np.all(limits > 0)):
            raise ValueError(f"torque_limit must be {n} positive finite values in N*m, got {torque_limit}")
        self._force_limit = _nonnegative("force_limit", force_limit, " N", allow_inf=True)
        self._force_fault = _nonnegative("force_fault_limit", force_fault_limit, " N", allow_inf=True)
        if self._force_limit == 0 or self._force_fault < self._force_limit:
            raise ValueError(f"need 0 < force_limit <= force_fault_limit, got {force_limit} N and {force_fault_limit} N")
        self._speed_limit = _nonnegative("speed_limit", speed_limit, " m/s", allow_inf=True)
        if self._speed_limit == 0:
            raise ValueError("speed_limit must be positive (inf: no check)")
        if handle_speed is not None and not callable(handle_speed):
            raise ValueError(f"handle_speed must be a callable (theta, theta_dot) -> m/s or None, got {handle_speed!r}")
        self._handle_speed = handle_speed
        self._period = float(period)
        self._watchdog = _nonnegative("watchdog_time", watchdog_time, " s")
        self._ramp_step = 1.0 if _nonnegative("ramp_time", ramp_time, " s") == 0 else period / ramp_time
        try:
            initial = SafetyState(initial_state)
        except ValueError:
            raise ValueError(f"initial_state must be a SafetyState, got {initial_state!r}") from None
        if initial not in (SafetyState.DISABLED, SafetyState.ENABLED):
            raise ValueError(f"initial_state must be DISABLED or ENABLED, got {initial.name}")
        self._engage_force = _nonnegative("engage_force", engage_force, " N")
        self._engage_ticks = int(_nonnegative("engage_ticks", engage_ticks, " ticks"))
        self._torque_limit = [float(x) for x in limits]
        self._scale_saturated = bool(scale_saturated)
        self._n = n

        self._rendering = self.DeclareVectorInputPort("rendering_torque", n)
        self._compensation = self.DeclareVectorInputPort("compensation_torque", n)
        self._force = self.DeclareVectorInputPort("desired_force", 3)
        self._angle = self.DeclareVectorInputPort("joint_angle", n)
        self._velocity = self.DeclareVectorInputPort("joint_velocity", n)
        self._sample = self.DeclareVectorInputPort("encoder_sample", 1)
        self._enable = self.DeclareVectorInputPort("enable", 1)
        self._stop = self.DeclareVectorInputPort("stop", 1)
        self._reading_ok = self.DeclareVectorInputPort("reading_ok", 1)
        ramp = 1.0 if initial == SafetyState.ENABLED else 0.0
        self._xd = self.DeclareDiscreteState([float(initial), 0.0, ramp, 0.0, 0.0, 0.0, 0.0])
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        depends = {self.all_input_ports_ticket(), self.xd_ticket()}
        # This tick's (instant cause, command): computed once for every output and the update.
        self._verdict = self.DeclareCacheEntry(
            description="verdict", value_producer=ValueProducer(allocate=lambda: Value[object](None),
                                                                calc=self._calc_verdict),
            prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("joint_torque", n, self._calc_torque, prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("state", 1, lambda c, o: o.SetAtIndex(0, self._x(c)[_STATE]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("cause", 1, lambda c, o: o.SetAtIndex(0, self._x(c)[_CAUSE]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("force_scale", 1, self._calc_scale, prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("fault", 1, self._calc_fault, prerequisites_of_calc=depends)

    @property
    def force_limit(self) -> float:
        """N, the handle force magnitude the command is clamped to."""
        return self._force_limit

    @property
    def force_fault_limit(self) -> float:
        """N, a commanded force above it is a FORCE fault."""
        return self._force_fault

    @property
    def speed_limit(self) -> float:
        """m/s, the handle speed threshold."""
        return self._speed_limit

    def _x(self, context):
        return context.get_discrete_state(self._xd).value()

    def _on(self, port, context) -> bool:
        return port.HasValue(context) and port.Eval(context)[0] > 0.5

    def _instant_cause(self, context) -> FaultCause:
        """The causes visible in this tick's inputs alone, most fundamental first."""
        force = self._force.Eval(context)
        # A NaN or inf anywhere makes the sum non-finite: one test for every input. Python's sum of a
        # list is several times cheaper than numpy's on a few entries.
        values = (force.tolist() + self._rendering.Eval(context).tolist() + self._compensation.Eval(context).tolist()
                  + self._angle.Eval(context).tolist() + self._velocity.Eval(context).tolist())
        if self._sample.HasValue(context):
            values.append(self._sample.Eval(context)[0])
        if not math.isfinite(sum(values)):
            return FaultCause.NAN
        if self._reading_ok.HasValue(context) and not self._reading_ok.Eval(context)[0] > 0.5:
            return FaultCause.ENCODER
        if self._on(self._stop, context):
            return FaultCause.SOFTWARE
        if math.sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]) > self._force_fault:
            return FaultCause.FORCE
        return FaultCause.NONE

    def _calc_verdict(self, context, value):
        cause = self._instant_cause(context)
        value.set_value((cause, self._command(context) if cause == FaultCause.NONE else None))

    def _command(self, context):
        """(torques, force scale), or None when the output is zero (the instant causes are clear)."""
        x = self._x(context)
        if x[_STATE] not in _ACTIVE:
            return None
        ramp = x[_RAMP] if x[_STATE] == SafetyState.ENABLING else 1.0
        if ramp <= 0.0:
            return None
        force = self._force.Eval(context)
        magnitude = math.sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2])
        clamp = self._force_limit / magnitude if magnitude > self._force_limit else 1.0
        rendering, compensation = self._rendering.Eval(context), self._compensation.Eval(context)
        shown = [ramp * clamp * rendering[i] for i in range(self._n)]
        held = [ramp * compensation[i] for i in range(self._n)]
        tau = [shown[i] + held[i] for i in range(self._n)]
        joint = 1.0
        if self._scale_saturated and any(abs(t) > limit for t, limit in zip(tau, self._torque_limit)):
            joint = self._joint_scale(shown, held)
            if joint is None:  # the compensation alone saturates: scale it all, keeping the command's direction
                joint = min(limit / abs(t) for t, limit in zip(tau, self._torque_limit) if t != 0.0)
                tau = [t * joint for t in tau]
            else:
                tau = [joint * shown[i] + held[i] for i in range(self._n)]
        return tau, ramp * clamp * joint

    def _joint_scale(self, shown, held):
        """The largest j in [0, 1] with |j shown_i + held_i| <= limit_i on every channel (None if none):
        the displayed force is scaled and keeps its direction, the compensation (which holds the
        device, no force on the hand) is kept whole."""
        joint = 1.0
        for a, b, limit in zip(shown, held, self._torque_limit):
            if abs(b) > limit:
                return None
            if abs(a + b) > limit:
                joint = min(joint, (limit - b) / a if a > 0 else (-limit - b) / a)
        return joint

    def _calc_torque(self, context, output):
        command = self._verdict.Eval(context)[1]
        output.SetFromVector(np.zeros(self._n) if command is None else command[0])

    def _calc_scale(self, context, output):
        command = self._verdict.Eval(context)[1]
        output.SetAtIndex(0, 0.0 if command is None else command[1])

    def _calc_fault(self, context, output):
        faulted = self._x(context)[_STATE] == SafetyState.FAULT or self._verdict.Eval(context)[0] != FaultCause.NONE
        output.SetAtIndex(0, 1.0 if faulted else 0.0)

    def _latched_cause(self, context, x) -> FaultCause:
        """This tick's cause, updating the watchdog's count in x."""
        cause = self._verdict.Eval(context)[0]
        if self._sample.HasValue(context) and self._watchdog > 0:
            sample = self._sample.Eval(context)[0]
            if sample != x[_LAST_SAMPLE]:
                x[_LAST_SAMPLE], x[_STALE] = sample, 0.0
            else:
                x[_STALE] += 1.0
            # Compared in whole ticks, so that 0.03 s at 1 ms is 30 ticks whatever the rounding.
            if cause == FaultCause.NONE and x[_STALE] >= max(1, round(self._watchdog / self._period)):
                cause = FaultCause.WATCHDOG
        if cause == FaultCause.NONE and self._handle_speed is not None and self._speed_limit < math.inf:
            speed = self._handle_speed(self._angle.Eval(context), self._velocity.Eval(context))
            if not speed <= self._speed_limit:
                cause = FaultCause.VELOCITY
        return cause

    def _update(self, context, discrete_state):
        x = self._x(context).copy()
        cause = self._latched_cause(context, x)
        enable = self._on(self._enable, context)
        rising = enable and x[_LAST_ENABLE] == 0.0
        x[_LAST_ENABLE] = 1.0 if enable else 0.0
        if x[_STATE] in _ACTIVE:
            if cause != FaultCause.NONE:
                x[_STATE], x[_CAUSE], x[_RAMP], x[_CALM] = float(SafetyState.FAULT), float(cause), 0.0, 0.0
            elif x[_STATE] == SafetyState.ENABLING:
                self._enabling(context, x)
        elif rising and cause == FaultCause.NONE:
            x[_STATE], x[_CAUSE], x[_RAMP], x[_CALM] = float(SafetyState.ENABLING), float(FaultCause.NONE), 0.0, 0.0
            self._enabling(context, x)
        discrete_state.get_mutable_vector(self._xd).SetFromVector(x)

    def _enabling(self, context, x):
        if x[_CALM] <= self._engage_ticks:
            force = self._force.Eval(context)
            calm = math.sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]) < self._engage_force
            x[_CALM] = x[_CALM] + 1.0 if calm else 0.0
            return
        x[_RAMP] = min(1.0, x[_RAMP] + self._ramp_step)
        if x[_RAMP] >= 1.0:
            x[_STATE] = float(SafetyState.ENABLED)
