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

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer, Multiplexer, SymbolicVectorSystem

from hapticsim.systems.control.safety_states import FaultCause, SafetyState
from hapticsim.systems.control.supervisor_law import (
    CALM,
    CAUSE,
    LAST_ENABLE,
    LAST_SAMPLE,
    RAMP,
    STALE,
    STATE,
    LawInputs,
    gate_law,
    scaling_law,
)
from hapticsim.systems.validation import positive_int

_ACTIVE = (float(SafetyState.ENABLING), float(SafetyState.ENABLED))
# The members as module constants: an Enum class attribute lookup costs microseconds at 1 kHz.
_ENABLING, _ENABLED, _FAULTED = float(SafetyState.ENABLING), float(SafetyState.ENABLED), float(SafetyState.FAULT)
_NONE, _NAN, _VELOCITY, _WATCHDOG = 0.0, float(FaultCause.NAN), float(FaultCause.VELOCITY), float(FaultCause.WATCHDOG)
_SOFTWARE = float(FaultCause.SOFTWARE)
# The causes a stop may name (a NaN is the inputs' own, not a stop's).
_STOP_CAUSES = frozenset(float(c) for c in FaultCause if c >= FaultCause.FORCE)
_INPUTS = ("rendering_torque", "compensation_torque", "desired_force", "joint_angle", "joint_velocity")
_OPTIONAL = ("encoder_sample", "enable", "stop", "reading_ok", "handle_speed")
_LAW_OUTPUTS = ("joint_torque", "force_scale", "instant_cause", "fault", "state", "cause")  # scaling_law's order


def _nonnegative(name, value, unit, *, allow_inf=False):
    if not (np.ndim(value) == 0 and (math.isfinite(value) or (allow_inf and value == math.inf)) and value >= 0):
        raise ValueError(f"{name} must be a non-negative {'' if allow_inf else 'finite '}number, got {value}{unit}")
    return float(value)


class SafetySupervisor(Diagram):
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
        - handle_speed (optional)
        output_ports:
        - joint_torque
        - state
        - cause
        - force_scale
        - fault

    rendering_torque: (n,) N*m, T(theta) F. compensation_torque: (n,) N*m, the compensators' sum.
    desired_force: (3,) N, F. joint_angle: (n,) rad. joint_velocity: (n,) rad/s (filtered).
    encoder_sample: (1,) count, a number that changes with every new encoder reading. enable, stop:
    (1,) each, on above 0.5; a stop whose value is a FaultCause's code from 2 up latches that cause (the
    link's guard stops with COMM_LOSS), any other stop SOFTWARE. reading_ok: (1,) below 0.5 for a reading the model cannot take
    (ReadingGuard's). An optional input left unconnected is off (no watchdog, no enable, no stop, every
    reading ok). handle_speed: (1,) m/s, the handle's speed (unconnected: no speed check).

    joint_torque: (n,) N*m, r (c j rendering_torque + compensation_torque), where r is the ramp (1 when
    ENABLED) and c = min(1, force_limit / |F|) clamps the handle force keeping its direction; when a
    channel would exceed its torque_limit the rendered part is scaled by the largest j that keeps
    every channel within its limit, compensation kept whole, so the displayed force keeps its
    direction (when scale_saturated; else the current stage clips each channel). If the compensation
    alone exceeds a limit, the whole command is scaled instead. Zero in DISABLED and
    FAULT, during ENABLING until the force is calm, and at once (direct feedthrough) for a non-finite
    input (but encoder_sample), a stop or a force beyond force_fault_limit. state: (1,) a SafetyState. cause: (1,) the
    FaultCause of the last fault (NONE when not faulted). force_scale: (1,) r c j, the factor on the
    displayed handle force. fault: (1,) 1.0 while in FAULT or while a cause is present, else 0.0.

    A periodic discrete update latches the causes: those above, a non-finite encoder_sample (NAN;
    it counts readings and changes every tick, so it is read by the update alone: the torque is zero
    from the next tick), the handle speed beyond speed_limit (the handle_speed input) and the
    watchdog (the same encoder_sample for watchdog_time).

    Inside: the state machine (SupervisorLogic, Python: its update only) and the command law
    (supervisor_law.py: two SymbolicVectorSystems in series, C++, between one Multiplexer and one
    Demultiplexer), so that a tick's command costs no Python callback.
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
        watchdog_time: s, >= 0 (0: off).
        ramp_time: s, >= 0 (0: engage at once).
        initial_state: the SafetyState a new context starts in (DISABLED or ENABLED).
        scale_saturated: scale the channels together (True) or leave the clip to the current stage.
        engage_force: N, > 0; engage_ticks: ticks, >= 0.
    """

    def __init__(self, num_motors, period, torque_limit, *, force_limit, force_fault_limit, speed_limit,
                 watchdog_time=0.03, ramp_time=2.0, initial_state=SafetyState.ENABLED,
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
        initial_machine = [float(initial), 0.0, 1.0 if initial == SafetyState.ENABLED else 0.0, 0.0, 0.0, 0.0, 0.0]
        logic = SupervisorLogic(period, initial_machine, watchdog_ticks=max(1, round(self._watchdog / self._period))
                                if self._watchdog > 0 else 0, speed_limit=self._speed_limit,
                                ramp_step=self._ramp_step, engage_force=self._engage_force,
                                engage_ticks=self._engage_ticks)
        u = LawInputs.make(n)
        gates = gate_law(u, self._force_limit, self._force_fault)
        stage = symbolic.MakeVectorVariable(len(gates), "stage")  # stage one's output, stage two's input
        commands = scaling_law(stage[:2 * n], stage[2 * n:], self._torque_limit, self._scale_saturated)
        builder = DiagramBuilder()
        logic = builder.AddNamedSystem("state_machine", logic)
        inputs = builder.AddNamedSystem("law_inputs", Multiplexer(u.sizes()))
        gate = builder.AddNamedSystem("gate_law", SymbolicVectorSystem(input=u.vector(), output=gates))
        scaling = builder.AddNamedSystem("scaling_law", SymbolicVectorSystem(input=stage, output=commands))
        outputs = builder.AddNamedSystem("law_outputs", Demultiplexer([n, 1, 1, 1, 1, 1]))
        for i, name in enumerate(_INPUTS):
            builder.ExportInput(inputs.get_input_port(i), name)
        builder.ConnectInput("desired_force", logic.GetInputPort("desired_force"))
        for name in _OPTIONAL:
            builder.ExportInput(logic.GetInputPort(name), name)
        builder.Connect(logic.GetOutputPort("flags"), inputs.get_input_port(5))
        builder.Connect(logic.GetOutputPort("machine"), inputs.get_input_port(6))
        builder.Connect(inputs.get_output_port(), gate.get_input_port())
        builder.Connect(gate.get_output_port(), scaling.get_input_port())
        builder.Connect(scaling.get_output_port(), outputs.get_input_port())
        builder.Connect(outputs.get_output_port(_LAW_OUTPUTS.index("instant_cause")), logic.GetInputPort("instant_cause"))
        for name in ("fault", "state", "cause", "joint_torque", "force_scale"):  # the order the ports have had
            builder.ExportOutput(outputs.get_output_port(_LAW_OUTPUTS.index(name)), name)
        builder.BuildInto(self)
        self.set_name("SafetySupervisor")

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


class SupervisorLogic(LeafSystem):
    """The supervisor's state machine: the latched causes, the enable, the ramp (its periodic update).

    Inputs instant_cause (1, the command law's), desired_force (3, N) and the supervisor's optional
    encoder_sample, enable, stop, reading_ok and handle_speed. Outputs machine (the discrete state, in
    the layout of supervisor_law) and flags (2: the stop's cause, 0 for none; reading rejected), which the command law
    reads so that a stop or a bad reading zeroes the torque in the same tick. flags depends on stop
    and reading_ok alone, so that it is recomputed only when one of them changes; the encoder
    sample, which changes every tick, is read by the update alone (a non-finite one latches NAN).
    """

    def __init__(self, period, initial_machine, *, watchdog_ticks, speed_limit, ramp_step, engage_force, engage_ticks):
        super().__init__()
        self._watchdog_ticks, self._speed_limit, self._ramp_step = watchdog_ticks, speed_limit, ramp_step
        self._engage_force, self._engage_ticks = engage_force, engage_ticks
        self._instant = self.DeclareVectorInputPort("instant_cause", 1)
        self._force = self.DeclareVectorInputPort("desired_force", 3)
        self._sample, self._enable, self._stop, self._reading_ok, self._handle_speed = (
            self.DeclareVectorInputPort(name, 1) for name in _OPTIONAL)
        self._xd = self.DeclareDiscreteState(initial_machine)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("machine", self._xd)
        tickets = {self.input_port_ticket(port.get_index()) for port in (self._stop, self._reading_ok)}
        self.DeclareVectorOutputPort("flags", 2, self._calc_flags, prerequisites_of_calc=tickets)

    def _on(self, port, context) -> bool:
        return port.HasValue(context) and port.Eval(context)[0] > 0.5

    def _calc_flags(self, context, output):
        rejected = self._reading_ok.HasValue(context) and not self._reading_ok.Eval(context)[0] > 0.5
        output.SetFromVector([self._stop_cause(context), 1.0 if rejected else 0.0])

    def _stop_cause(self, context) -> float:
        """The stop's cause: 0 when off, the stop's value when it is a cause's code from 2 up, else SOFTWARE."""
        if not self._on(self._stop, context):
            return _NONE
        value = self._stop.Eval(context)[0]
        return value if value in _STOP_CAUSES else _SOFTWARE

    def _latched_cause(self, context, x) -> float:
        """This tick's cause, updating the watchdog's count in x."""
        cause = self._instant.Eval(context)[0]
        if self._sample.HasValue(context):
            sample = self._sample.Eval(context)[0]
            if not math.isfinite(sample):
                return _NAN
            if self._watchdog_ticks:
                if sample != x[LAST_SAMPLE]:
                    x[LAST_SAMPLE], x[STALE] = sample, 0.0
                else:
                    x[STALE] += 1.0
                # Compared in whole ticks, so that 0.03 s at 1 ms is 30 ticks whatever the rounding.
                if cause == _NONE and x[STALE] >= self._watchdog_ticks:
                    cause = _WATCHDOG
        if cause == _NONE and self._speed_limit < math.inf and self._handle_speed.HasValue(context):
            if not self._handle_speed.Eval(context)[0] <= self._speed_limit:
                cause = _VELOCITY
        return cause

    def _update(self, context, discrete_state):
        # Drake hands the update the state's current values: changed in place, read without a copy.
        x = discrete_state.get_mutable_value(self._xd)
        cause = self._latched_cause(context, x)
        enable = self._on(self._enable, context)
        rising = enable and x[LAST_ENABLE] == 0.0
        x[LAST_ENABLE] = 1.0 if enable else 0.0
        if x[STATE] in _ACTIVE:
            if cause != _NONE:
                x[STATE], x[CAUSE], x[RAMP], x[CALM] = _FAULTED, cause, 0.0, 0.0
            elif x[STATE] == _ENABLING:
                self._enabling(context, x)
        elif rising and cause == _NONE:
            x[STATE], x[CAUSE], x[RAMP], x[CALM] = _ENABLING, _NONE, 0.0, 0.0
            self._enabling(context, x)

    def _enabling(self, context, x):
        if x[CALM] <= self._engage_ticks:
            force = self._force.Eval(context)
            calm = math.sqrt(force[0] * force[0] + force[1] * force[1] + force[2] * force[2]) < self._engage_force
            x[CALM] = x[CALM] + 1.0 if calm else 0.0
            return
        x[RAMP] = min(1.0, x[RAMP] + self._ramp_step)
        if x[RAMP] >= 1.0:
            x[STATE] = _ENABLED
