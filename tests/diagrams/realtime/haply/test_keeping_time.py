"""How the service's loop keeps the wall clock after a stall (a fake clock): a tick a period or more late takes
the deadline grid up from itself; a shorter delay is caught up."""

import pytest

from hapticsim.diagrams.realtime.haply.service import resync_after_stall
from hapticsim.hardware.link.pacing import DeadlineClock, timing_summary
from tests.fake_clock import FakeTime

H = 1e-3
STEP_S = 0.9e-3  # a step that takes most of the period, as the whole closed loop did on a slow moment


def _run(stall_s: float, ticks: int = 60, resync=True):
    """ticks of STEP_S each on the service's pacing (no spin), the machine stalled stall_s before tick 20."""
    fake = FakeTime()
    clock = DeadlineClock(H, spin_s=0.0, clock=fake.clock, sleep=fake.sleep)
    clock.set_origin(fake.t)
    lost = []
    for k in range(1, ticks + 1):
        if k == 20:
            fake.t += stall_s
        clock.wait(k)
        if resync:
            lost.append(resync_after_stall(clock, k))
        fake.t += STEP_S
    return clock, lost


def test_a_stall_past_the_next_deadline_costs_one_late_tick_and_the_time_it_lost():
    clock, lost = _run(3e-3)
    late = [s - d for s, d in zip(clock.starts, clock.deadlines)]
    assert late[19] == pytest.approx(3e-3 - 0.1e-3, abs=1e-5)  # tick 20 started 2.9 ms late (the step's 0.9 ms ate 0.1)
    assert all(x < 0.1 * H for i, x in enumerate(late) if i != 19)  # every other tick on time
    assert [i for i, x in enumerate(lost) if x] == [19] and lost[19] == pytest.approx(late[19])
    out = timing_summary(clock.starts, clock.deadlines, H)
    assert out["deadline_misses"] == 1
    # Without taking the grid up, the 0.1 ms a period left by the step takes ticks 20 to 44 to catch up: 25 misses.
    caught_up, _ = _run(3e-3, resync=False)
    assert timing_summary(caught_up.starts, caught_up.deadlines, H)["deadline_misses"] == 25


def test_a_delay_within_a_period_is_caught_up_and_keeps_the_grid():
    clock, lost = _run(0.7e-3)
    late = [s - d for s, d in zip(clock.starts, clock.deadlines)]
    assert not any(lost)
    assert late[19] == pytest.approx(0.6e-3, abs=1e-5) and late[20] == pytest.approx(0.5e-3, abs=1e-5)
    assert all(x < 1e-5 for x in late[26:])  # caught up by 0.1 ms a period: on the original grid again
    assert clock.starts[-1] - clock.deadlines[-1] < 1e-5 and clock.origin == pytest.approx(100.0)
