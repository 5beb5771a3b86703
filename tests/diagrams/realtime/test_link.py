"""The controller against the emulated device over the link, on 127.0.0.1: a clean run, each fault of
the link at both ends, the runner killed, Ctrl-C at either end.

The emulator is a child process (tests/link_processes.py); the runner runs in this process, except
where it is the one killed or interrupted. Each run lasts a second or two of real time.
"""

import json
import signal
import socket
import threading
import time

import numpy as np
import pytest
from link_processes import Child, EmulatorProcess

from hapticsim.diagrams.realtime.runner import run_realtime
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.hardware.link.protocol import Command, DeviceCause, DeviceStatus, device_id_for, pack_command
from hapticsim.hardware.link.udp_driver import LOST_LIMIT
from hapticsim.hardware.link_backend import Driver


def _run(url, duration, *, tolerant=False, watchdog_s=None):
    """five-link-hold against url. tolerant: the watchdog and the lost limit at 0.2 s, so that a stall of this
    machine (one not granted SCHED_FIFO, under load) is not taken for a fault of the link. watchdog_s: the
    supervisor's watchdog (a link that stops answering also freezes the encoder sample, so a test of the
    link's own COMM_LOSS puts the watchdog beyond the 20 lost periods it takes: with the defaults, 20 and
    30 ms, a runner that read a backlog of states just before the loss can see the watchdog first)."""
    name, scenario = load_scenario("five-link-hold")
    if tolerant:
        scenario.controller.safety.watchdog_s = 0.2
        scenario.backend = Driver(url=url, lost_limit=200)
    if watchdog_s is not None:
        scenario.controller.safety.watchdog_s = watchdog_s
    return run_realtime(name, scenario, url, duration=duration)


def _intrude(emulator, foreign: int, garbage: int):
    """Once the runner has enabled the emulator: valid commands from another socket, then garbage."""
    emulator.wait_for_line("enabled the device")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as intruder:
        address = ("127.0.0.1", int(emulator.port_file.read_text()))
        for k in range(foreign):
            intruder.sendto(pack_command(Command(device_id_for("five-link"), k + 1, 0, (1.0, 1.0, 1.0))), address)
            time.sleep(0.01)
        for k in range(garbage):
            intruder.sendto(bytes([k]) * 44, address)
            time.sleep(0.01)


def test_a_lossy_link_keeps_running_and_intruders_are_counted_not_obeyed(tmp_path):
    # A 2 % loss never loses 20 states in a row (0.02^20); the limits are widened against stalls alone.
    emulator = EmulatorProcess(tmp_path, "--faults", "drop=0.02,corrupt=0.02,duplicate=0.01,reorder=0.01",
                               "--watchdog-ms", "200")
    try:
        intruder = threading.Thread(target=_intrude, args=(emulator, 10, 5))
        intruder.start()
        run = _run(emulator.url, 1.5, tolerant=True)
        intruder.join(timeout=10)
        summary = emulator.summary()
    finally:
        emulator.kill()
    assert run.ended == "duration" and run.safety == {"state": "ENABLED", "cause": "NONE", "fault_time_s": None}
    assert not run.link["comm_loss"]
    assert run.link["corrupt"] > 0 and run.link["duplicate"] > 0  # the injected ones, dropped
    # The intruders' packets: counted, and no command of theirs (1 A on every motor) reached the device.
    assert summary["packets"]["foreign"] == 10 and summary["packets"]["corrupt"] == 5
    assert summary["packets"]["peers"] == 1
    # The runner's closing commands disabled the device; Ctrl-C left its currents zero.
    assert summary["status"] == DeviceStatus.DISABLED.name and summary["currents_at_end_A"] == [0.0, 0.0, 0.0]
    # A row per period run; the periods a late wake skipped have none (docs/realtime.md, "Stalls").
    assert run.log.signals["safety_state"].shape[0] + run.timing["skipped_periods"] >= 1500


def test_a_burst_of_25_lost_states_is_comm_loss_and_10_is_not(tmp_path):
    emulator = EmulatorProcess(tmp_path, "--faults", "burst=10@0.3,burst=25@0.8")
    try:
        run = _run(emulator.url, 2.0, watchdog_s=0.1)
        summary = emulator.summary()
    finally:
        emulator.kill()
    assert run.ended == "fault" and run.safety["cause"] == "COMM_LOSS"
    assert run.comm_loss_time_s > 0.8  # the second burst, not the first
    assert run.link["longest_run_without_state"] >= LOST_LIMIT
    # The host's commands went on arriving, with STOP: the device latched it.
    assert (summary["status"], summary["cause"]) == (DeviceStatus.FAULT.name, DeviceCause.STOP.name)
    # Zero current commanded from the fault on.
    fault = np.flatnonzero(run.log.signals["safety_state"][:, 0] == 3.0)
    assert fault.size and np.all(run.log.signals["motor_current"][fault[0] + 1:] == 0.0)


def test_frozen_encoders_are_the_watchdog(tmp_path):
    emulator = EmulatorProcess(tmp_path, "--faults", "freeze=0.5@0.3")
    try:
        run = _run(emulator.url, 2.0)
        summary = emulator.summary()
    finally:
        emulator.kill()
    # The states go on arriving with the same sample: the link is fine, the supervisor's watchdog trips.
    assert run.ended == "fault" and run.safety["cause"] == "WATCHDOG" and not run.link["comm_loss"]
    assert run.safety["fault_time_s"] >= 0.3 + 0.03
    assert (summary["status"], summary["cause"]) == (DeviceStatus.FAULT.name, DeviceCause.STOP.name)


def test_a_crashed_device_is_comm_loss(tmp_path):
    emulator = EmulatorProcess(tmp_path, "--faults", "crash@0.3")
    try:
        run = _run(emulator.url, 2.0, watchdog_s=0.1)
        assert emulator.finish() == 3  # it exited at once, with no summary
    finally:
        emulator.kill()
    assert run.ended == "fault" and run.safety["cause"] == "COMM_LOSS" and run.comm_loss_time_s > 0.3


def _runner(tmp_path, emulator):
    runner = Child(["run", "five-link-hold", "--device", emulator.url, "--duration", 20, "--out", tmp_path / "out"],
                   tmp_path)
    emulator.wait_for_line("enabled the device")
    time.sleep(0.3)
    return runner


def test_the_runner_killed_leaves_the_device_at_zero_current_within_the_watchdog(tmp_path):
    emulator = EmulatorProcess(tmp_path)
    runner = None
    try:
        runner = _runner(tmp_path, emulator)
        runner.kill()  # SIGKILL: no last command
        emulator.wait_for_line("watchdog", timeout=5)
        summary = emulator.summary()
    finally:
        emulator.kill()
        if runner is not None:
            runner.kill()
    watchdog = [e for e in summary["events"] if e["event"] == "WATCHDOG"]
    # The device's own time: the currents of the last command held for 30 ticks of 1 ms, zero at the next.
    assert len(watchdog) == 1 and watchdog[0]["ticks_since_command"] <= 31
    assert (summary["status"], summary["cause"]) == (DeviceStatus.FAULT.name, DeviceCause.WATCHDOG.name)
    assert summary["currents_at_end_A"] == [0.0, 0.0, 0.0]


@pytest.mark.slow
def test_ctrl_c_ends_the_runner_with_its_log_and_the_device_disabled(tmp_path):
    emulator = EmulatorProcess(tmp_path)
    runner = None
    try:
        runner = _runner(tmp_path, emulator)
        runner.signal(signal.SIGINT)
        assert runner.finish() == 130, "".join(runner.lines)
        summary = emulator.summary()
    finally:
        emulator.kill()
        if runner is not None:
            runner.kill()
    run = json.loads((tmp_path / "out" / "five-link-hold.json").read_text())
    assert run["interrupted"] and run["ended"] == "interrupted" and run["backend"] == "link"
    assert {"timing", "link", "safety"} <= run.keys() and run["link"]["states_received"] > 0
    log = np.load(tmp_path / "out" / "five-link-hold.npz")
    assert log["time"].size > 0 and log["motor_current"].shape[1] == 3
    # It ends on the zero currents sent at close, one period after the last tick's (held against gravity).
    assert not log["motor_current"][-1].any() and log["motor_current"][-2].any()
    assert log["time"][-1] - log["time"][-2] == pytest.approx(1e-3)
    # The runner's last commands disabled the device (no fault); its own Ctrl-C left zero currents.
    assert summary["status"] == DeviceStatus.DISABLED.name and not summary["events"]
    assert summary["currents_at_end_A"] == [0.0, 0.0, 0.0] and summary["interrupted"]


def test_a_run_and_the_emulator_record_their_sides_on_the_wall_clock(tmp_path):
    from recordings import read_recording, stamp_ns

    from hapticsim.diagrams.simulation.recording import record_log

    emulator = EmulatorProcess(tmp_path, "--record", tmp_path / "device.mcap")
    try:
        before = time.time()
        run = _run(emulator.url, 0.3, tolerant=True)
        after = time.time()
        emulator.summary()
    finally:
        emulator.kill()
    record_log(run.log, tmp_path / "host.mcap")
    _, host = read_recording(tmp_path / "host.mcap")
    joints = [m for _, m in host["/five_link/measured_js"]]
    assert len(joints) == len(run.log.time) and len(host["/five_link/servo_cf"]) == len(run.log.time)
    stamps = np.array([stamp_ns(m) for m in joints]) * 1e-9
    assert before <= stamps[0] and stamps[-1] <= after + 1.0 and np.all(np.diff(stamps) > 0)
    assert np.array_equal([m.position for m in joints], run.log.signals["encoder_angle"])
    _, device = read_recording(tmp_path / "device.mcap")
    states = [m.status[0].values[0].value for _, m in device["/five_link/operating_state"]]
    assert "ENABLED" in states and len(device["/five_link/measured_js"]) == len(states)
    assert "/five_link/servo_cf" not in device  # the device has no desired force


def test_a_run_of_another_device_and_a_run_beside_a_held_one_say_what_is_wrong(tmp_path):
    # five-link; a runner of this loaded machine that stalls past a 30 ms watchdog would let the device go
    emulator = EmulatorProcess(tmp_path, "--watchdog-ms", "2000")
    runner = None
    try:
        name, delta = load_scenario("delta-hold")
        with pytest.raises(ValueError, match=r"is another device \(id 0xffec81b0, 3 motors\)"):
            run_realtime(name, delta, emulator.url, duration=1.0)
        emulator.wait_for_line("asks for another device", timeout=5)
        runner = _runner(tmp_path, emulator)  # holds the device
        name, scenario = load_scenario("five-link-hold")
        scenario.backend = Driver(url=emulator.url, connect_timeout_s=0.3)
        with pytest.raises(ValueError, match="held by another host"):
            run_realtime(name, scenario, duration=1.0)
        emulator.wait_for_line("answered BUSY", timeout=5)
    finally:
        emulator.kill()
        if runner is not None:
            runner.kill()
