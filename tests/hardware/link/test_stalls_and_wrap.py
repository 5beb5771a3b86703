"""A loop that wakes late skips the periods it missed (a fake clock), and the u32 sequence numbers wrap."""

import socket

import pytest

from hapticsim.hardware.link import protocol
from hapticsim.hardware.link.pacing import DeadlineClock, timing_summary
from hapticsim.hardware.link.udp_driver import UdpDriver
from tests.fake_clock import FakeTime

H = 1e-3
WRAP = protocol.SEQUENCE_MODULUS


def test_a_loop_that_wakes_late_runs_the_newest_tick_and_skips_the_ones_between():
    fake = FakeTime()
    clock = DeadlineClock(H, clock=fake.clock, sleep=fake.sleep)
    ran = []
    k = 0
    while k < 100:
        k, _ = clock.wait_newest(k + 1)
        ran.append(k)
        if k == 40:
            fake.t += 25.4 * H  # the machine stalled this tick for 25.4 periods
    # On time every tick runs; after the stall, ticks 41 to 65 are due at once: 65 runs, 41-64 are skipped.
    assert ran[:40] == list(range(1, 41))
    assert ran[40] == 65 and ran[41:] == list(range(66, 101))
    assert clock.skipped == 24 and clock.skips == [(65, 24)]
    # Every tick run starts after its own deadline, and within a period of it: no tick is replayed late.
    assert all(0 <= s - d < H for s, d in zip(clock.starts, clock.deadlines))
    out = timing_summary(clock.starts, clock.deadlines, H, clock.skips)
    assert out["skipped_periods"] == 24 and out["skips"] == [[pytest.approx(0.065), 24]]
    assert out["period_ms"]["max"] == pytest.approx(25.4, abs=0.05) and out["deadline_misses"] == 0


def test_a_wait_that_ends_within_a_period_of_its_deadline_skips_nothing():
    fake = FakeTime()
    clock = DeadlineClock(H, clock=fake.clock, sleep=fake.sleep)
    clock.wait_newest(1)
    fake.t += 0.9 * H  # late, but tick 2's deadline is still ahead of tick 3's
    assert clock.wait_newest(2)[0] == 2 and clock.skipped == 0


@pytest.mark.parametrize("a, b, ahead", [(0, WRAP - 1, 1), (WRAP - 1, 0, -1), (5, WRAP - 3, 8), (7, 7, 0),
                                         (2**31 - 1, 0, 2**31 - 1), (2**31, 0, -2**31)])
def test_sequence_arithmetic_across_the_wrap(a, b, ahead):
    assert protocol.sequence_ahead(a, b) == ahead
    assert protocol.next_sequence(WRAP - 1) == 0


def _state(sequence, sample, stamp_us):
    return protocol.pack_state(protocol.State(protocol.device_id_for("five-link"), sequence, stamp_us, sample,
                                              sequence, 1, (0.0, 0.1, 0.2), protocol.DeviceStatus.ENABLED))


def test_the_driver_reads_and_sends_across_the_wrap():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as device:
        device.bind(("127.0.0.1", 0))
        device.settimeout(2.0)
        driver = UdpDriver(f"udp://127.0.0.1:{device.getsockname()[1]}", device_id=protocol.device_id_for("five-link"),
                           num_motors=3, period=H, first_sequence=WRAP - 2)
        try:
            driver.write_currents([0.0, 0.0, 0.0])
            _, host = device.recvfrom(256)
            driver._connected = True  # the handshake is another test's: here the states alone
            sequences = [WRAP - 3, WRAP - 2, WRAP - 1, 0, 1, 2]
            for n, sequence in enumerate(sequences):
                device.sendto(_state(sequence, n, 0), host)
            driver.wait_for_state(1.0)
            while driver.counters["states_received"] + driver.counters["out_of_order"] < len(sequences):
                assert driver.wait_for_state(1.0) is not None
            device.sendto(_state(WRAP - 1, 9, 0), host)  # older than the newest (2), across the wrap
            device.sendto(_state(3, 10, 0), host)
            assert driver.read_encoders() is not None
            for _ in range(3):
                driver.write_currents([0.0, 0.0, 0.0])
            sent = [protocol.unpack_command(device.recvfrom(256)[0]).sequence for _ in range(3)]
        finally:
            driver.close()
    assert driver.counters["states_received"] == 7 and driver.counters["sequence_gaps"] == 0
    assert driver.counters["out_of_order"] == 1 and driver.device_state.sequence == 3
    assert sent == [WRAP - 1, 0, 1]  # the first command was WRAP - 2
