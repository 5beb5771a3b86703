"""`hapticsim serve` against clients written here from the Inverse Service's documentation (its WebSocket
Protocol page, the Print Inverse3 and Hello Floor tutorials) and from how Isaac Lab's HaplyDevice uses it:
on 127.0.0.1, a port the OS picks (--port-file), each service a child process bounded by --duration and
stopped by its pid. The physics is read from the service's own log (the npz `simulate` writes).
"""

import asyncio
import json
import math
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import websockets
from link_processes import Child
from websockets.sync.client import connect

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.hardware.link.pacing import RealtimePriority

DOCS = Path(__file__).resolve().parents[4] / "docs" / "haply.md"


class Service(Child):
    """`hapticsim serve DEVICE` on 127.0.0.1, port 0; its summary to DIR/serve.json, its log in DIR/out."""

    def __init__(self, tmp_path, device="five-link", duration=30.0):
        self.port_file, self.json, self.out = tmp_path / "port", tmp_path / "serve.json", tmp_path / "out"
        super().__init__(["serve", device, "--port", "0", "--port-file", self.port_file, "--duration", duration,
                          "--json", self.json, "--out", self.out], tmp_path)
        self.wait_for_line("serving")
        self.url = f"ws://localhost:{int(self.port_file.read_text())}"  # as clients are written

    def stop(self) -> tuple[dict, dict]:
        """Ctrl-C; its summary and its log."""
        self.signal(signal.SIGINT)
        assert self.finish() == 130, "".join(self.lines)
        summary = json.loads(self.json.read_text())
        with np.load(summary["log"]) as log:
            return summary, {name: log[name] for name in log.files}


def _force_message(device_id, force, profile=None):
    message = {"inverse3": [{"device_id": device_id,
                             "commands": {"set_cursor_force": {"values": dict(zip("xyz", map(float, force)))}}}]}
    if profile:
        message["session"] = {"configure": {"profile": {"name": profile}}}
    return message


def _vector(frame, field):
    values = frame["inverse3"][0]["state"][field]
    return np.array([values[axis] for axis in "xyz"])


def _stream(ws, device_id, seconds, force_of=lambda z: (0.0, 0.0, 0.0)):
    """The tutorials' loop: on each state, the next command (a force from the cursor's z); the cursors seen."""
    positions, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        frame = json.loads(ws.recv(timeout=5))
        position = _vector(frame, "cursor_position")
        positions.append(position)
        ws.send(json.dumps(_force_message(device_id, force_of(position[2]))))
    json.loads(ws.recv(timeout=5))  # the answer to the last one
    return np.array(positions)


async def _isaac_like_client(url, pushes):
    """As Isaac Lab's HaplyDevice uses the service: wait up to 5 s for an Inverse3 and a VerseGrip with state,
    read the cursor from every frame, send set_cursor_force at 200 Hz (a sleep after each send). pushes:
    [(force, seconds)] in turn. Returns the cursor positions seen."""
    positions = []
    async with websockets.connect(url, ping_interval=None) as ws:
        frame = json.loads(await asyncio.wait_for(ws.recv(), timeout=5.0))
        device_id = frame["inverse3"][0]["device_id"]
        assert frame["inverse3"][0]["state"] and frame["wireless_verse_grip"][0]["state"]["orientation"]
        for force, seconds in pushes:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                await ws.send(json.dumps(_force_message(device_id, force)))
                frame = json.loads(await asyncio.wait_for(ws.recv(), timeout=1.0))
                positions.append(_vector(frame, "cursor_position"))
                await asyncio.sleep(1 / 200)
    return np.array(positions)


BAD = [("{not json", "malformed"),
       ('{"inverse3": [{"device_id": "049D", "commands": {"set_cursor_force": {"values": {"x": 1, "y": 0, "z": 0}}}}]}',
        "unknown_device"),
       ('{"inverse3": [{"device_id": "ID", "commands": {"set_cursor_force": {"values": {"x": NaN, "y": 0, "z": 0}}}}]}',
        "invalid_values"),
       ('{"inverse3": [{"device_id": "ID", "commands": {"set_cursor_force": {"values": {"x": 1e6, "y": 0, "z": 0}}}}]}',
        "absurd_value"),
       ('{"inverse3": [{"device_id": "ID", "commands": {"set_angular_torques": {"values": {}}}}]}',
        "unsupported_command")]


def _effective_displacement(setup, force, tau):
    """The handle's displacement along the force after tau s from rest, from the device's model: the
    operational-space mobility T^T (M + rotor inertia)^-1 T at the start (T = J^T, the force map)."""
    model = setup.controller_model()
    theta = setup.initial_motor_angles
    T = model.force_to_torque(theta)
    mobility = T.T @ np.linalg.solve(model.mass_matrix(theta) + np.diag(model.reflected_inertia), T)
    u = force / np.linalg.norm(force)
    return float(u @ mobility @ force) * tau**2 / 2


@pytest.mark.slow
def test_a_documented_client_an_isaac_like_client_and_bad_messages_against_the_five_link_device(tmp_path):
    service = Service(tmp_path, duration=40.0)
    try:
        with connect(service.url) as ws:  # Print Inverse3: the inventory, the one-shot handshake, the keepalive
            inventory = json.loads(ws.recv(timeout=5))
            inverse3 = inventory["inverse3"][0]
            device_id = inverse3["device_id"]
            assert isinstance(inventory["session_id"], int)
            assert inverse3["config"]["gravity_compensation"]["enabled"] is True  # five-link-hold compensates
            assert set(inverse3["state"]) >= {"cursor_position", "cursor_velocity", "current_cursor_force",
                                              "angular_position", "angular_velocity", "current_angular_torques"}
            assert set(inventory["wireless_verse_grip"][0]["state"]["buttons"]) == {"a", "b", "c"}
            ws.send(json.dumps(_force_message(device_id, (0, 0, 0), profile="co.hapticsim.tests:print")))
            held = _stream(ws, device_id, 0.5)
            answered = len(held) + 1
            for text, code in BAD:  # each answered with one state, its refusal named, nothing acted on
                ws.send(text.replace('"ID"', json.dumps(device_id)))
                frame = json.loads(ws.recv(timeout=5))
                assert [error["code"] for error in frame["errors"]] == [code]
                assert not _vector(frame, "current_cursor_force").any()
            with connect(service.url) as observer:  # a second session: states, and its commands refused as busy
                json.loads(observer.recv(timeout=5))
                observer.send(json.dumps(_force_message(device_id, (0, 0, 5))))
                assert [e["code"] for e in json.loads(observer.recv(timeout=5))["errors"]] == ["busy"]
        pushed = asyncio.run(_isaac_like_client(service.url, [((2.0, 0, 0), 0.06), ((-2.0, 0, 0), 0.06),
                                                              ((0, 0, 0), 0.1)]))
        with connect(service.url) as positioner:  # the handle position controller: 1 cm down, then held there
            start = _vector(json.loads(positioner.recv(timeout=5)), "cursor_position")
            target = dict(zip("xyz", start + [0.0, 0.0, -0.01]))
            move = json.dumps({"inverse3": [{"device_id": device_id,
                                             "commands": {"set_cursor_position": {"values": target}}}]})
            positioner.send(move)
            moves, end = 1, time.monotonic() + 0.6
            while time.monotonic() < end:
                reached = json.loads(positioner.recv(timeout=5))
                positioner.send(move)
                moves += 1
            positioner.recv(timeout=5)
        assert reached["inverse3"][0]["state"]["control_mode"] == "position"
        assert np.linalg.norm(_vector(reached, "cursor_position") - start - [0, 0, -0.01]) < 1.5e-3
        with connect(service.url) as stale:  # a force, then silence: the command times out; then a disconnect
            json.loads(stale.recv(timeout=5))
            stale.send(json.dumps(_force_message(device_id, (0, 0, 0.5))))
            json.loads(stale.recv(timeout=5))
            time.sleep(0.3)
    finally:
        summary, log = service.stop()
    # One state per message, every message counted, every bad one refused and counted.
    assert summary["states_sent"] == summary["messages_received"]
    assert summary["messages_received"] == answered + len(BAD) + 1 + len(pushed) + moves + 1
    assert summary["commands"]["set_cursor_position"] == moves
    assert summary["rejected"] == len(BAD) + 1
    assert summary["refusals"] == {code: 1 for _, code in BAD} | {"busy": 1}
    assert summary["commands"]["configure"] == 1 and summary["profiles"] == ["co.hapticsim.tests:print"]
    assert summary["safety"] == {"state": "ENABLED", "cause": "NONE", "fault_time_s": None}
    assert summary["command_timeouts"] >= 1
    # The zero-force keepalive held the compensated handle.
    assert np.abs(held - held[0]).max() < 2e-3
    # The Isaac-like push: the handle moves along +x as the force and the device's effective mass predict
    # over the first 50 ms (from the log: the displayed force's first tick on).
    t, force, handle = log["time"], log["desired_force"], log["handle_position"]
    onset = int(np.flatnonzero(force[:, 0] > 1.9)[0])
    after = int(np.searchsorted(t, t[onset] + 0.05))
    moved = handle[after, 0] - handle[onset, 0]
    name, scenario = load_scenario("five-link-hold")
    predicted = _effective_displacement(start_device(name, scenario), np.array([2.0, 0, 0]), t[after] - t[onset])
    assert moved == pytest.approx(predicted, rel=0.25)
    assert pushed[:, 0].max() - pushed[0, 0] > 0.5 * predicted  # the client saw it move the way it pushed
    # The stale command: 0.5 N up, then ramped to zero within the timeout and ramp, and zero from then on.
    last = int(np.flatnonzero(np.isclose(force[:, 2], 0.5))[-1])
    settled = int(np.searchsorted(t, t[last] + 0.1 + 0.02))
    assert not force[settled:].any()


@pytest.mark.slow
def test_a_floor_rendered_by_the_client_holds_a_push_at_the_penetration_it_predicts(tmp_path):
    """Hello Floor's law, force_z = max(0, (floor - z) K), with a downward push ramped in: at rest the floor
    carries the push, so the handle stops push / K below the floor (the gravity compensated)."""
    stiffness, push = 300.0, 1.5
    service = Service(tmp_path, duration=20.0)
    try:
        with connect(service.url) as ws:
            frame = json.loads(ws.recv(timeout=5))
            device_id = frame["inverse3"][0]["device_id"]
            floor = _vector(frame, "cursor_position")[2]
            ws.send(json.dumps(_force_message(device_id, (0, 0, 0), profile="co.hapticsim.tests:hello-floor")))
            start = time.monotonic()

            def law(z):
                ramp = min(1.0, (time.monotonic() - start) / 0.5)
                return 0.0, 0.0, max(0.0, (floor - z) * stiffness) - ramp * push

            # The client's own delay is part of the loop the floor closes (a wall's stiffness times the delay is
            # the damping it takes from the handle): it runs as a haptic thread does, at real-time priority.
            with RealtimePriority():
                z = _stream(ws, device_id, 1.5, law)[:, 2]
    finally:
        summary, _ = service.stop()
    assert summary["states_sent"] == summary["messages_received"] and summary["rejected"] == 0
    penetration = floor - z[-len(z) // 4:].mean()  # the last quarter, well after the ramp
    # The loop's timing beside a failure: the floor's stability depends on its delay.
    loop = f"client at {len(z) / 1.5:.0f} Hz; the service's timing {summary['timing']}"
    assert penetration == pytest.approx(push / stiffness, rel=0.15), loop
    assert np.ptp(z[-len(z) // 4:]) < 0.5 * push / stiffness, loop  # at rest, not ringing


@pytest.mark.slow
def test_the_delta_device_is_served_holds_its_handle_at_zero_force_and_runs_the_docs_example(tmp_path, capsys):
    service = Service(tmp_path, device="delta", duration=30.0)
    try:
        with connect(service.url) as ws:
            inventory = json.loads(ws.recv(timeout=5))
            device_id = inventory["inverse3"][0]["device_id"]
            assert sorted(inventory["inverse3"][0]["state"]["angular_position"]) == ["a0", "a1", "a2", "a3"]
            ws.send(json.dumps(_force_message(device_id, (0, 0, 0), profile="co.hapticsim.tests:delta")))
            held = _stream(ws, device_id, 2.0)
        example = DOCS.read_text().split("```python\n", 1)[1].split("```", 1)[0]
        example = example.replace('"ws://localhost:10001"', repr(service.url)).replace("DURATION_S = 5.0", "DURATION_S = 0.3")
        exec(compile(example, str(DOCS), "exec"), {"__name__": "docs_example"})  # it runs as written
    finally:
        summary, _ = service.stop()
    assert "cursor z" in capsys.readouterr().out
    assert summary["states_sent"] == summary["messages_received"] > len(held) + 1
    assert summary["profiles"] == ["co.hapticsim.tests:delta", "co.example:hello-floor"]
    assert summary["rejected"] == 0 and summary["commands"]["configure"] == 3  # two profiles and the preset
    assert np.abs(held - held[0]).max() < 2e-3
    assert math.isfinite(summary["round_trip_ms"]["p99"])
