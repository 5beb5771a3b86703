"""Builds a scenario's diagram (station + controller + test bed + loggers) and simulates it.

`simulate(scenario)` returns a SimulationLog; the command line, tests and notebooks all go through it.
"""

import gc
import math
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.analysis import InitializeParams, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    Multiplexer,
    ZeroOrderHold,
)

from hapticsim.diagrams.control.force_controller import (
    DESIRED_FORCE,
    FAULT,
    SAFETY_ENABLE,
    SAFETY_OUTPUTS,
    SAFETY_STOP,
)
from hapticsim.diagrams.devices import DeviceSetup
from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.diagrams.simulation.force_source import force_source
from hapticsim.hardware.simulated_device import settle_amplifiers
from hapticsim.hardware.station import Station
from hapticsim.hardware.station_contract import ENCODER_ANGLE, ENCODER_SAMPLE, MOTOR_CURRENT, SIMULATION_ONLY_PREFIX
from hapticsim.systems.control.safety_supervisor import FaultCause, SafetyState

SAMPLE_AND_HOLD = "logged_sample"  # the ZeroOrderHold every logged signal goes through
CURRENT_HOLD = "motor_current_hold"  # the ZeroOrderHold of the current, for a plant stepping faster than the loop


@dataclass
class BuiltScenario:
    """A scenario's diagram and the handles needed to start it and read its logs."""

    name: str
    scenario: Scenario
    diagram: object
    station: Station
    controller: object
    setup: DeviceSetup  # the device bound to its parameters, its model, its start and its mechanism
    logger: object = None  # the one VectorLogSystem of every logged signal, stacked
    logged: dict[str, slice] = field(default_factory=dict)  # signal name -> its rows in the logger's data

    def logged_signals(self, context) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The logger's sample times (s) and each logged signal as an (N, size) array, in logging order."""
        data = self.logger.FindLog(context)
        rows = data.data()
        return data.sample_times().copy(), {signal: rows[part].T.copy() for signal, part in self.logged.items()}


@dataclass
class SimulationLog:
    """Sampled signals of one run (one row per control period) and its cost."""

    name: str
    scenario: Scenario
    time: np.ndarray  # s
    signals: dict[str, np.ndarray]  # name -> (N, size) array, see build_scenario for the names
    wall_time_s: float
    interrupted: bool = False  # True: the run was stopped (Ctrl-C) before its end; the log ends where it stopped
    setup: DeviceSetup | None = field(default=None, repr=False)  # the run's device, where the log has it

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return float(self.time[-1] / self.wall_time_s) if self.wall_time_s > 0 else float("inf")


class SimulationInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (or a KeyboardInterrupt from a monitor); `log` holds it up to then.

    A KeyboardInterrupt, so that a caller that does not look for the partial log stops as before.
    """

    def __init__(self, log: SimulationLog):
        super().__init__(f"interrupted at t = {log.time[-1]:g} s")
        self.log = log


def _connect_current(builder, scenario: Scenario, controller, station: Station, num_motors: int) -> None:
    """Controller to station. A plant that steps several times per control period gets the current held
    over the period (a ZeroOrderHold, as a real controller's DAC holds it), so that it sees one command per
    period, however often it steps; then the plant between two samples is nearly continuous."""
    current = controller.GetOutputPort(MOTOR_CURRENT)
    period = scenario.controller.period
    if scenario.backend.plant_steps_faster_than(period):
        hold = builder.AddNamedSystem(CURRENT_HOLD, ZeroOrderHold(period, num_motors))
        builder.Connect(current, hold.get_input_port())
        current = hold.get_output_port()
    builder.Connect(current, station.diagram.GetInputPort(MOTOR_CURRENT))


def _connect_commands(builder, station, controller, source, tap):
    """Station readings and the desired force to the controller, through the tap if there is one; returns
    the desired-force port the controller gets."""
    if tap is None:
        for port in (ENCODER_ANGLE, ENCODER_SAMPLE):
            builder.Connect(station.GetOutputPort(port), controller.GetInputPort(port))
        builder.Connect(source, controller.GetInputPort(DESIRED_FORCE))
        return source
    builder.AddNamedSystem("tap", tap)
    for k in range(tap.num_input_ports()):  # desired_force from the source, the others from the station by name
        port = tap.get_input_port(k)
        builder.Connect(source if port.get_name() == DESIRED_FORCE else station.GetOutputPort(port.get_name()), port)
    for port in (ENCODER_ANGLE, ENCODER_SAMPLE, DESIRED_FORCE, SAFETY_ENABLE, SAFETY_STOP):
        builder.Connect(tap.GetOutputPort(port), controller.GetInputPort(port))
    return tap.GetOutputPort(DESIRED_FORCE)


def build_scenario(name: str, scenario: Scenario, meshcat=None, *, tap=None) -> BuiltScenario:
    """Composes station + controller + desired-force source + loggers for a scenario of any device.

    tap, if given, is a system between them (a fault injector, the link's guard): inputs desired_force (from
    the source) and station outputs by name (encoder_angle, encoder_sample; the link's guard link_ok too);
    outputs encoder_angle, encoder_sample and desired_force to the controller and its safety_enable and
    safety_stop. The desired force logged is the one the controller gets.

    Logged signals: encoder_angle (rad), motor_current (A), desired_force (N), fault, the safety
    supervisor's safety_state and safety_cause (SafetyState and FaultCause values) and force_scale; with the
    simulated back-end also joint_angle (true, rad) and joint_torque (N*m, delivered), with a force
    clamp, a linear stage or an operator's hand sensor_force (N, the force the handle exerts on the
    sensor, or on the hand), with a linear stage stage_state ([x (m), v (m/s)], the stage's travel from
    its start), and with an operator's hand hand_position (m, the hand's point). With an environment also
    handle_measured (m, from the encoders) and handle_velocity (m/s, the estimate it renders from), with a
    sphere proxy_position (m, its god object), and with its passivity controller observed_energy (J) and passivity_damping (N*s/m;
    a teleoperation's: passivity_force_scale).
    """
    setup = start_device(name, scenario)
    period = scenario.controller.period
    builder = DiagramBuilder()
    try:
        controller = setup.controller(scenario.controller)
    except ValueError as error:
        raise ValueError(f"scenario {name}: {error}") from None
    station = setup.station(scenario.backend, scenario.test_bed, period, geometry=meshcat is not None)
    builder.AddSystem(station.diagram)
    builder.AddSystem(controller)
    source, rendered = force_source(builder, scenario, station, setup)
    _connect_current(builder, scenario, controller, station, setup.num_motors)
    commanded = _connect_commands(builder, station.diagram, controller, source, tap)

    ports = {
        "encoder_angle": station.diagram.GetOutputPort(ENCODER_ANGLE),
        "motor_current": controller.GetOutputPort(MOTOR_CURRENT),
        "fault": controller.GetOutputPort(FAULT),
        "desired_force": commanded,
    }
    if station.mechanism is not None:
        for signal in ("plant_state", "joint_torque", *scenario.test_bed.signals):  # test bed's instruments
            ports[signal] = station.diagram.GetOutputPort(SIMULATION_ONLY_PREFIX + signal)
    for signal in SAFETY_OUTPUTS:  # the supervisor's state, cause and force scale
        ports[signal] = controller.GetOutputPort(signal)
    ports.update(rendered)
    logger, logged = _add_logger(builder, ports, period)
    if station.mechanism is not None and meshcat is not None:
        MeshcatVisualizer.AddToBuilder(
            builder, station.diagram.GetOutputPort(SIMULATION_ONLY_PREFIX + "query_object"), meshcat
        )
    diagram = builder.Build()
    return BuiltScenario(name, scenario, diagram, station, controller, setup, logger, logged)


def station_alone(name: str, scenario: Scenario):
    """The scenario's station at zero motor current, with no controller and no logger: (diagram, context),
    the device at rest at its initial configuration. What the closed loop costs beyond the plant is
    measured against it."""
    setup = start_device(name, scenario)
    station = setup.station(scenario.backend, scenario.test_bed, scenario.controller.period)
    builder = DiagramBuilder()
    builder.AddSystem(station.diagram)
    zero = builder.AddNamedSystem("zero_current", ConstantVectorSource(np.zeros(setup.num_motors)))
    builder.Connect(zero.get_output_port(), station.diagram.GetInputPort(MOTOR_CURRENT))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.SetRandomContext(context, RandomGenerator(scenario.random_seed))
    setup.set_initial_state(context)
    return diagram, context


def _add_logger(builder: DiagramBuilder, ports: dict, period: float) -> tuple[object, dict[str, slice]]:
    """One Multiplexer -> one ZeroOrderHold -> one logger for every signal: a pair of systems per signal
    would cost each tick a hold update and a publish per signal (DESIGN.md fact 16).

    The hold logs what the loop saw at each tick: a sample taken with the tick's own updates, so the
    log reads a state and never makes the controller chain recompute for the logger.
    """
    sizes = [port.size() for port in ports.values()]
    mux = builder.AddNamedSystem("logged_signals", Multiplexer(sizes))
    logged, row = {}, 0
    for k, (signal, port) in enumerate(ports.items()):
        builder.Connect(port, mux.get_input_port(k))
        logged[signal] = slice(row, row + sizes[k])
        row += sizes[k]
    sample = builder.AddNamedSystem(SAMPLE_AND_HOLD, ZeroOrderHold(period, row))
    builder.Connect(mux.get_output_port(), sample.get_input_port())
    return LogVectorOutput(sample.get_output_port(), builder, publish_period=period), logged


def initial_context(built: BuiltScenario):
    """A context with the device at rest at its initial configuration, loops closed (the encoders read
    the plant state)."""
    diagram = built.diagram
    context = diagram.CreateDefaultContext()
    diagram.SetRandomContext(context, RandomGenerator(built.scenario.random_seed))
    mechanism = built.station.mechanism
    if mechanism is not None:
        built.setup.set_initial_state(context)
        settle_amplifiers(built.station.diagram, context)
    # Run the initialization events now (a driver's first encoder read, filters' first samples), so
    # the loggers' sample-and-holds can start from the signals' values at t = 0 rather than from zero.
    diagram.ExecuteInitializationEvents(context)
    holds = [SAMPLE_AND_HOLD] + ([CURRENT_HOLD] if diagram.HasSubsystemNamed(CURRENT_HOLD) else [])
    for name in holds:
        hold = diagram.GetSubsystemByName(name)
        hold_context = hold.GetMyMutableContextFromRoot(context)
        hold.SetVectorState(hold_context, hold.get_input_port().Eval(hold_context))
    if mechanism is not None and len(holds) > 1:
        settle_amplifiers(built.station.diagram, context)  # to the held current, now that it has its value
    return context


def simulate(name: str, scenario: Scenario, *, duration: float | None = None, meshcat=None,
             monitor=None, tap=None) -> SimulationLog:
    """Runs the scenario (for `duration` s, default the scenario's) and returns its log.

    monitor: called as monitor(context) after every step. A KeyboardInterrupt, from Ctrl-C or raised by
    the monitor, stops the run: SimulationInterrupted is raised with the log up to the time reached.
    tap: see build_scenario. A device over the link (`!Driver`) runs in real time: `hapticsim run`
    (diagrams/realtime), not here.
    """
    if not scenario.backend.runs_in_simulated_time:
        raise ValueError(f"scenario {name}: a device over the link (!Driver) runs in real time, with "
                         "`hapticsim run`, not in simulated time")
    end = scenario.duration if duration is None else duration
    built = build_scenario(name, scenario, meshcat, tap=tap)
    return advance(built, end, monitor=monitor, realtime_rate=1.0 if meshcat is not None else 0.0)


def advance(built: BuiltScenario, end: float, *, monitor=None, realtime_rate: float = 0.0,
            stepped=None) -> SimulationLog:
    """Runs a built scenario from its initial context to `end` s and returns its log (see simulate).

    realtime_rate: the Simulator's target real-time rate (0: as fast as it goes). stepped: called with no
    arguments once the stepping ends (at its end or interrupted), before the log is collected.
    """
    if not (isinstance(end, (int, float)) and math.isfinite(end) and end > 0):
        raise ValueError(f"duration must be a positive finite number of seconds (got {end!r})")
    context = initial_context(built)
    simulator = Simulator(built.diagram, context)
    if realtime_rate > 0:
        simulator.set_target_realtime_rate(realtime_rate)
    if monitor is not None:
        simulator.set_monitor(lambda step_context: monitor(step_context) or EventStatus.Succeeded())
    simulator.Initialize(InitializeParams(suppress_initialization_events=True))  # done in initial_context
    start = time.perf_counter()
    # The loop allocates many short-lived objects that reference counting frees; a cyclic collection
    # pass in the middle of it is pure overhead (about 6 % of a run).
    collecting = gc.isenabled()
    gc.disable()
    try:
        try:
            simulator.AdvanceTo(end)
        finally:
            if stepped is not None:
                stepped()
    except KeyboardInterrupt:
        # The loggers hold every tick published before the interrupt: keep them.
        log = collect_log(built, context, time.perf_counter() - start, interrupted=True)
        if log.time.size == 0:
            raise
        raise SimulationInterrupted(log) from None
    finally:
        if collecting:
            gc.enable()
    wall = time.perf_counter() - start
    return collect_log(built, context, wall)


def collect_log(built: BuiltScenario, context, wall: float, interrupted: bool = False) -> SimulationLog:
    """The log of a built scenario stepped in `context` (its loggers' ticks so far); wall: its wall time, s."""
    # One logger: an interrupt leaves every signal with the same ticks.
    times, signals = built.logged_signals(context)
    mechanism, setup = built.station.mechanism, built.setup
    if mechanism is not None:
        q = signals.pop("plant_state")[:, : mechanism.plant.num_positions()]
        signals["joint_angle"] = np.array([setup.true_motor_angles(row) for row in q])
        signals["handle_position"] = np.array([setup.true_handle_position(row) for row in q])
    else:
        # A stub has no true state: the handle as measured.
        signals["handle_position"] = np.array([setup.handle_position(motors) for motors in signals["encoder_angle"]])
    return SimulationLog(built.name, built.scenario, np.asarray(times), signals, wall, interrupted, setup)


def saturated_fraction(current: np.ndarray, max_current: float) -> list[float]:
    """Per motor, the fraction of ticks whose current command is at the amplifier's limit.

    current: (N, motors) A, as logged; the motor current stage clips to +-max_current, so a saturated
    tick holds the limit itself (the relative margin only absorbs rounding).
    """
    at_limit = np.abs(np.asarray(current)) >= max_current * (1 - 1e-9)
    return at_limit.mean(axis=0).tolist()


def summarize(log: SimulationLog) -> dict:
    """The summary JSON of a run: scenario, duration, real-time factor, whether it was interrupted, the
    fraction of ticks each motor's current spent at the limit, and the test bed's metrics (its
    summarize)."""
    current = log.signals["motor_current"]
    out = {
        "scenario": log.name,
        "duration_s": float(log.time[-1]),
        "interrupted": log.interrupted,
        "realtime_factor": log.realtime_factor,
        "backend": log.scenario.backend.short_name,
        "max_abs_current_A": float(np.abs(current).max()),
        "saturated_fraction": saturated_fraction(current, log.scenario.controller.max_current),
        "fault": bool(log.signals["fault"].max() > 0),
    }
    out["safety"] = safety_summary(log.time, log.signals)
    out.update(log.scenario.test_bed.summarize(log.time, log.signals, log.scenario))
    return out


def safety_summary(times: np.ndarray, signals: dict) -> dict:
    """{state: the supervisor's state at the end, cause: the first fault's cause ("NONE" if none),
    fault_time_s: the first period logged in FAULT (None if none)}."""
    states, causes = signals["safety_state"][:, 0], signals["safety_cause"][:, 0]
    faulted = np.flatnonzero(states == float(SafetyState.FAULT))
    first = int(faulted[0]) if faulted.size else None
    return {"state": SafetyState(int(states[-1])).name,
            "cause": FaultCause(int(causes[first])).name if first is not None else "NONE",
            "fault_time_s": float(times[first]) if first is not None else None}
