"""The runner's wall clock (a recording's stamps): every row the loggers wrote gets the wall time it was acted
on, the row of a tick that woke late too (the run goes on from the newest tick due)."""

from types import SimpleNamespace

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.diagrams.realtime.runner import _Pacer
from hapticsim.systems.control.safety_supervisor import SafetyState


class _EnabledPort:
    def Eval(self, context):
        return np.array([float(SafetyState.ENABLED)])


class _Controller:
    def GetOutputPort(self, name):
        return _EnabledPort()

    def GetMyContextFromRoot(self, context):
        return context


class _Driver:
    comm_lost = False

    def wait_for_state(self, timeout):
        return None

    def reading_time(self):
        return None

    def stop(self):
        raise AssertionError("no fault here")


def test_the_row_of_a_late_tick_has_the_wall_time_of_the_wake_that_skipped_past_it():
    period = 1e-3
    built = SimpleNamespace(scenario=SimpleNamespace(controller=SimpleNamespace(period=period)),
                            controller=_Controller())
    pacer = _Pacer(built, _Driver(), "deadline", after_fault_s=0.1)
    # Ticks 2 to 4 on time, tick 5 wakes when tick 8 is due (a stall), then on time again.
    newest = {2: 2, 3: 3, 4: 4, 5: 8, 9: 9, 10: 10}
    pacer.clock.wait = lambda k: None
    pacer.clock.wait_newest = lambda k: (newest[k], 0.0)
    context = LeafSystem().CreateDefaultContext()
    logged, t = [], 0.0
    while round(t / period) <= 10:
        logged.append(round(t / period))  # the loggers publish at the step's end, before the monitor
        context.SetTime(t)
        pacer(context)
        t = context.get_time() + period  # the next step starts where the monitor left the time
    assert logged == [0, 1, 2, 3, 4, 5, 9, 10]
    walls = [pacer.wall_clock[k] for k in logged]  # a KeyError is a row without a wall time
    assert all(np.isfinite(walls)) and np.all(np.diff(walls) >= 0)
    assert pacer.wall_clock[5] == pacer.wall_clock[8]  # the same wake
