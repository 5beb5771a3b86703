"""`hapticsim serve DEVICE`: the device's closed loop on the wall clock at 1 kHz, behind the Haply Inverse
Service's simulation channel (docs/haply.md).

The main thread paces the loop (pacing.DeadlineClock, SCHED_FIFO when allowed, sleeping to each deadline
without a spin: SPIN_S): at each deadline the state the last period ended in is published to the WebSocket
server (server.py, its own thread), which answers the sessions waiting for it, the client's latest command
becomes the period's desired force (command_law.py) and the closed loop steps one period (loop.py). A tick
the machine delayed past the next deadline starts the deadline grid anew: the periods lost are not run back
to back, each late, to catch up. At the end, by the duration or Ctrl-C / SIGTERM, the server closes its
connections and the run's log is kept as `simulate` keeps it.
"""

import gc
import math
import sys
import time
import zlib
from dataclasses import dataclass

from hapticsim.diagrams.realtime.haply import frames
from hapticsim.diagrams.realtime.haply.command_law import CommandLaw, CommandSlot
from hapticsim.diagrams.realtime.haply.loop import PacedDevice
from hapticsim.diagrams.realtime.haply.server import HaplyServer, listening_sockets
from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.simulation.run import SimulationLog, safety_summary
from hapticsim.hardware.link.pacing import REALTIME_PRIORITY, DeadlineClock, RealtimePriority, timing_summary

# The interpreter lets a thread hold the GIL this long before another may take it (5 ms by default): the
# WebSocket thread would wait for the loop's step that long. A tenth of a period keeps the round trip short.
SWITCH_INTERVAL_S = 1e-4
# s of spin before each deadline. The loop steps the whole closed loop, plant and controller, in 0.5-0.9 ms of
# the 1 ms period on this machine: with the pacing's 0.1 ms spin a slow moment put the SCHED_FIFO thread at
# 95 % of its core, past the kernel's real-time budget, and it was stopped for 50 ms about every second
# (docs/haply.md, "Keeping time"). At SCHED_FIFO a sleep wakes within tens of microseconds of its deadline.
SPIN_S = 0.0


@dataclass
class ServiceSettings:
    host: str = "127.0.0.1"
    port: int = 10001  # the Inverse Service's; 0: a free port the OS picks
    priority: int | None = REALTIME_PRIORITY  # SCHED_FIFO priority of the loop and the server when allowed


@dataclass
class ServiceRun:
    log: SimulationLog
    ended: str  # "duration" or "interrupted"
    blocks: dict  # the summary's entries beyond simulate's

    @property
    def interrupted(self) -> bool:
        return self.ended == "interrupted"


def served_device(scenario: Scenario) -> frames.ServedDevice:
    """The inventory's device: ids from the device's name (hex, as the service's), and its compensation."""
    code = zlib.crc32(scenario.device.encode()) & 0xFFFF
    return frames.ServedDevice(f"{code:04X}", f"{code ^ 0xFFFF:04X}", scenario.device, scenario.controller.gravity)


def resync_after_stall(clock: DeadlineClock, k: int) -> float:
    """After tick k's wait: if it started a period or more past its deadline (a stall of the machine), the grid
    is taken up from this tick, on time, and the time lost returned (s); otherwise 0 and the grid kept.

    A stall shorter than that is caught up; a longer one is not: its periods would run back to back, each late
    (with a step of 0.5-0.9 ms in the 1 ms period, a stall of 2 ms took 4 to 20 late ticks to catch up), and the
    client would get a burst of states. The runner skips such periods (pacing.DeadlineClock.wait_newest); here
    the device's time falls behind the wall clock by the stall.
    """
    late = clock.starts[-1] - clock.deadlines[-1]
    if late < clock.period:
        return 0.0
    clock.set_origin(clock.starts[-1] - k * clock.period)
    return late


def serve_haply(name: str, scenario: Scenario, settings: ServiceSettings | None = None, *,
                duration: float | None = None, listening=None, notify=None) -> ServiceRun:
    """Serves the scenario's device until duration s (None: until a KeyboardInterrupt).

    listening(port), if given, is called once the server accepts connections; notify(message) hears of
    sessions. ValueError for a scenario that cannot be served or an address that cannot be listened on.
    """
    settings = settings or ServiceSettings()
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive finite number of seconds (got {duration})")
    sockets = listening_sockets(settings.host, settings.port)
    try:
        device = PacedDevice(name, scenario)
    except BaseException:
        for sock in sockets:
            sock.close()
        raise
    slot = CommandSlot()
    law = CommandLaw(slot, device.period)
    server = HaplyServer(served_device(scenario), slot, device.state, sockets, start_position=device.start_position,
                         force_limit=device.force_fault_limit, priority=settings.priority, notify=notify).start()
    if listening is not None:
        listening(server.port)
    ticks = math.inf if duration is None else round(duration / device.period)
    clock = DeadlineClock(device.period, spin_s=SPIN_S)
    ended, switch, resyncs, lost_s = "duration", sys.getswitchinterval(), 0, 0.0
    # A cyclic collection holds the interpreter for half a millisecond and more: a late tick, whichever thread
    # started it. Off while serving, as in the emulator and the runner; what little the sessions leave in
    # cycles is collected at the end.
    collecting = gc.isenabled()
    gc.disable()
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    start = time.perf_counter()
    with RealtimePriority(settings.priority) as realtime:
        clock.set_origin(start)
        try:
            k = 0
            while k < ticks:
                k += 1
                clock.wait(k)
                lost = resync_after_stall(clock, k)
                if lost:
                    lost_s += lost
                    resyncs += 1
                state = device.state
                # The sessions waiting are answered at the deadline with the state the last period ended in
                # (a device reads its sensors at the start of its tick), while this period steps: a client
                # that answers each state within a period keeps the loop's rate, however long a step takes.
                server.publish(state)
                device.step(law.force(state.position, state.velocity), law.mode)
        except KeyboardInterrupt:
            ended = "interrupted"
        finally:
            wall = time.perf_counter() - start
            realtime.leave()
            sys.setswitchinterval(switch)
            server.stop()
            if collecting:
                gc.enable()
    log = device.log(wall, interrupted=ended == "interrupted")
    timing = timing_summary(clock.starts, clock.deadlines, device.period) | {"resyncs": resyncs, "lost_s": lost_s}
    safety = safety_summary(log.time, log.signals)
    blocks = {"protocol": "haply", "address": f"ws://{settings.host}:{server.port}", "ended": ended,
              "scheduling": realtime.granted, **server.summary(), "command_timeouts": law.timeouts,
              "timing": timing, "safety": {key: safety[key] for key in ("state", "cause", "fault_time_s")}}
    return ServiceRun(log, ended, blocks)
