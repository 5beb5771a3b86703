"""`hapticsim run SCENARIO --device udp://HOST:PORT`: the scenario's controller on the wall clock against the link.

The scenario's Diagram is built as for `simulate`, with the `!Driver` back-end (hardware/link/udp_driver.py)
and a tap, LinkGuard, that turns the station's `link_ok` 0 (the link's COMM_LOSS) into the controller's
`safety_stop`: the controller Diagram itself is unchanged. A Drake Simulator steps it period by period and its monitor
paces each step (hardware/link/pacing.py), so every exchange with the device starts on its wall-clock deadline:
"deadline" sleeps and spins to it, "drake" leaves it to Simulator.set_target_realtime_rate(1) (kept for
the comparison in docs/realtime.md; it keeps worse time). The deadlines sit half a period after the
device's ticks (its first state's stamp on this machine's clock, or its arrival), so jitter of either side
up to half a period loses no state.

The ticks follow the device's clock: a host that wakes after the deadlines of later ticks (this machine
stalled it) runs the newest tick due, on the newest state, and skips the periods between (the Simulator's
time moves on to that tick; the log has no rows for them); they are counted and listed in the timing's
`skipped_periods` and `skips`. The periods the device ran while the host slept are not replayed on stale
states, and, as the host reads no period it skipped, they are not lost periods of the link either.

Before the run, the device's identity (the emulator's, device_identity.py) is compared with the scenario's
simulated device: a device whose parameters, start, friction or test bed are not the scenario's is warned
about in one line (`warn`) and named in the summary's link block (`device_differs`); the run goes on.

A fault (the supervisor's, or COMM_LOSS) makes every command carry STOP with zero currents; the run
ends `after_fault_s` later. Ctrl-C ends it too; either way the device is sent zero currents and the log
up to then is kept, ending on those zero currents (`with_closing_command`).
"""

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.diagrams.control.force_controller import DESIRED_FORCE, SAFETY_ENABLE, SAFETY_STOP
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.realtime.device_identity import device_identity, identity_differences
from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.simulation.run import (
    SimulationInterrupted,
    SimulationLog,
    advance,
    build_scenario,
    safety_summary,
)
from hapticsim.hardware.link.pacing import REALTIME_PRIORITY, DeadlineClock, RealtimePriority, timing_summary
from hapticsim.hardware.link_backend import Driver
from hapticsim.hardware.station_contract import ENCODER_ANGLE, ENCODER_SAMPLE, LINK_OK, MOTOR_CURRENT
from hapticsim.systems.control.safety_supervisor import FaultCause, SafetyState

PACINGS = ("deadline", "drake")
AFTER_FAULT_S = 0.1  # s the run goes on after a fault, the currents zero, before it ends


class LinkGuard(LeafSystem):
    """The tap between the link's station and the controller (build_scenario's `tap`).

    .. pydrake_system::

        name: LinkGuard
        input_ports:
        - encoder_angle
        - encoder_sample
        - desired_force
        - link_ok
        output_ports:
        - encoder_angle
        - encoder_sample
        - desired_force
        - safety_enable
        - safety_stop

    Passes the readings and the desired force through; safety_enable is 1; safety_stop (1,) is
    COMM_LOSS's code while the station's link_ok (1,) is 0, that is from the period the driver declared
    COMM_LOSS on (the station's link_ok holds it), else 0: the supervisor latches that cause (a stop that
    names a cause).
    """

    def __init__(self, num_motors: int):
        super().__init__()
        for name, size in ((ENCODER_ANGLE, num_motors), (ENCODER_SAMPLE, 1), (DESIRED_FORCE, 3)):
            port = self.DeclareVectorInputPort(name, size)
            self.DeclareVectorOutputPort(name, size, lambda context, output, port=port: output.SetFromVector(
                port.Eval(context)), prerequisites_of_calc={port.ticket()})
        self._link_ok = self.DeclareVectorInputPort(LINK_OK, 1)
        self.DeclareVectorOutputPort(SAFETY_ENABLE, 1, lambda context, output: output.SetAtIndex(0, 1.0),
                                     prerequisites_of_calc={self.nothing_ticket()})
        self.DeclareVectorOutputPort(SAFETY_STOP, 1, self._calc_stop, prerequisites_of_calc={self._link_ok.ticket()})

    def _calc_stop(self, context, output):
        lost = not self._link_ok.Eval(context)[0] > 0.5
        output.SetAtIndex(0, float(FaultCause.COMM_LOSS) if lost else 0.0)


@dataclass
class RealtimeRun:
    """A run against the link: its log (as simulate's), and how it kept time, the link and safety."""

    log: SimulationLog
    pacing: str
    ended: str  # "duration", "fault" or "interrupted"
    timing: dict
    link: dict
    safety: dict
    scheduling: str = "normal"
    comm_loss_time_s: float | None = None

    def summary_blocks(self) -> dict:
        return {"pacing": self.pacing, "scheduling": self.scheduling, "ended": self.ended, "timing": self.timing,
                "link": self.link, "safety": self.safety}


class _Pacer:
    """The Simulator's monitor: holds each step to its deadline, watches for a fault, ends the run after it."""

    def __init__(self, built, driver, pacing: str, after_fault_s: float):
        self.period = built.scenario.controller.period
        self.clock = DeadlineClock(self.period)
        self.driver, self.pacing = driver, pacing
        self._state_port = built.controller.GetOutputPort("safety_state")
        self._controller = built.controller
        self._after_ticks = max(1, round(after_fault_s / self.period))
        self.fault_tick = None
        self.wall_clock: dict[int, float] = {}  # tick -> the wall time (s since the epoch) it started
        self.comm_loss_time = None
        self.ended_by_fault = False

    def __call__(self, context):
        k = round(context.get_time() / self.period)
        if k == 0:
            self.clock.set_origin(time.perf_counter())
        elif k == 1:
            # The device streams its states since the first command (tick 0) enabled it: the deadlines
            # from here on half a period after its ticks, on its clock where it shares this machine's (the
            # state's stamp: a state that left late does not shift the grid), else after a state's arrival.
            arrival = self.driver.wait_for_state(0.05) or time.perf_counter()
            reading = self.driver.reading_time()
            self.clock.set_origin((arrival if reading is None else reading) + 0.5 * self.period - self.period)
        self._watch(context, k)
        logged = k  # the tick whose row the loggers have just written
        if self.pacing == "deadline" and k >= 2:
            due, _ = self.clock.wait_newest(k)
            if due > k:  # woke late: on to the newest tick due (module docstring)
                context.SetTime(due * self.period)  # the grid time Drake's periodic events compute
                k = due
        elif self.pacing == "deadline":
            self.clock.wait(k)
        else:  # the Simulator paces; record when each step begins
            self.clock.starts.append(time.perf_counter())
            self.clock.deadlines.append(self.clock.origin + k * self.period)
        # The row just logged is acted on now, whether the run goes on from its tick or from a later one.
        self.wall_clock[logged] = self.wall_clock[k] = time.time()

    def _watch(self, context, k: int) -> None:
        if self.driver.comm_lost and self.comm_loss_time is None:
            self.comm_loss_time = k * self.period
        if self.fault_tick is None:
            state = self._state_port.Eval(self._controller.GetMyContextFromRoot(context))[0]
            if state == float(SafetyState.FAULT) or self.driver.comm_lost:
                self.fault_tick = k
                self.driver.stop()
        elif k - self.fault_tick >= self._after_ticks:
            self.ended_by_fault = True
            raise KeyboardInterrupt  # ends the run; advance() keeps the log


def with_closing_command(log: SimulationLog, period: float) -> SimulationLog:
    """The log with, if its last currents are not zero, one more row one period later: the zero currents the
    driver sent at close (the other signals held), so that the log ends on what the device was last sent."""
    currents = log.signals[MOTOR_CURRENT]
    if not currents.size or not np.any(currents[-1]):
        return log
    signals = {name: np.concatenate([values, values[-1:]]) for name, values in log.signals.items()}
    signals[MOTOR_CURRENT][-1] = 0.0
    return dataclasses.replace(log, time=np.append(log.time, log.time[-1] + period), signals=signals)


def link_scenario(name: str, scenario: Scenario, url: str | None) -> Scenario:
    """The scenario on the link's back-end to url (None: its own !Driver's); ValueError if it cannot run there."""
    if url is not None:
        backend = Driver() if scenario.backend.runs_in_simulated_time else scenario.backend
        scenario = dataclasses.replace(scenario, backend=dataclasses.replace(backend, url=url))
    elif scenario.backend.runs_in_simulated_time:
        raise ValueError(f"scenario {name}: give the device's URL (--device udp://HOST:PORT) or a !Driver backend")
    if scenario.test_bed.needs_plant:
        raise ValueError(f"scenario {name}: a {type(scenario.test_bed).__name__} test bed needs the simulated "
                         "device; a run over the link takes a !Free one")
    return scenario.validate(name)


def run_realtime(name: str, scenario: Scenario, url: str | None = None, *, duration: float | None = None,
                 pacing: str = "deadline", after_fault_s: float = AFTER_FAULT_S,
                 priority: int | None = REALTIME_PRIORITY, warn=None) -> RealtimeRun:
    """Runs the scenario against the device at url (udp://HOST:PORT; None: the scenario's !Driver) for
    `duration` s (default the scenario's), at SCHED_FIFO `priority` when allowed (None: normal).
    warn(message), if given, hears of a device that is not the scenario's. ValueError if the device does
    not answer."""
    if pacing not in PACINGS:
        raise ValueError(f"pacing must be one of {', '.join(PACINGS)} (got {pacing!r})")
    described = scenario  # the simulated device it describes, which the link's back-end replaces
    scenario = link_scenario(name, scenario, url)
    built = build_scenario(name, scenario, tap=LinkGuard(get_device(scenario.device).num_motors))
    # The device the scenario expects at the far end: its started device (the parameters and start do not
    # depend on the back-end) with the simulated back-end it described.
    expected = device_identity(described, built.setup)
    driver = built.station.driver  # for the pacing and the last commands; the guard hears of COMM_LOSS on link_ok
    differs = _check_device(name, scenario, driver, expected, warn)
    pacer = _Pacer(built, driver, pacing, after_fault_s)
    ended = "duration"
    with RealtimePriority(priority) as realtime:
        def stepped():  # the device gets its last command (zero currents, disabled) before the log is collected
            driver.close()
            realtime.leave()

        try:
            log = advance(built, scenario.duration if duration is None else duration, monitor=pacer,
                          realtime_rate=1.0 if pacing == "drake" else 0.0, stepped=stepped)
        except SimulationInterrupted as stop:
            log, ended = stop.log, "fault" if pacer.ended_by_fault else "interrupted"
        finally:
            driver.close()
    log.interrupted = ended == "interrupted"
    # Each period's wall time, for a recording's stamps (diagrams/simulation/recording.py); NaN: not paced.
    ticks = np.round(log.time / scenario.controller.period).astype(int).tolist()
    log.signals["wall_clock"] = np.array([[pacer.wall_clock.get(k, np.nan)] for k in ticks]).reshape(-1, 1)
    closed = with_closing_command(log, pacer.period)
    if len(closed.time) > len(log.time):  # the closing zeros, sent a period after the last tick
        closed.signals["wall_clock"][-1] = closed.signals["wall_clock"][-2] + pacer.period
    log = closed
    safety = safety_summary(log.time, log.signals)
    timing = timing_summary(pacer.clock.starts, pacer.clock.deadlines, pacer.period, pacer.clock.skips)
    return RealtimeRun(log, pacing, ended, timing,
                       driver.summary() | {"device_differs": differs}, safety, realtime.granted,
                       pacer.comm_loss_time)


def _check_device(name: str, scenario: Scenario, driver, expected, warn) -> list[str] | None:
    """Probes the device (its first state) and compares its identity with the scenario's device: the parts
    that differ ([] none), or None for a device that does not say. A difference is warned about."""
    driver.connect()
    differs = identity_differences(expected, driver.device_state.identity)
    if differs and warn is not None:
        warn(f"the device at {driver.url} is not {name}'s simulated device: its {' and '.join(differs)} differ "
             f"(`hapticsim emulate {scenario.device} --scenario {name}` emulates that one)")
    return differs

