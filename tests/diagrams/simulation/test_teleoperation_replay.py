"""`hapticsim simulate five-link-teleop-wall --replay FILE.html` (and the delta's): the master device and the
remote robot side by side in one recorded animation, the robot's joints, its tool force and the channel's
command moved as the run's log says."""

import numpy as np
import pytest
from cli import run_cli
from meshcat_page import page_messages

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.diagrams.simulation.replay import FRAMES_PER_SECOND, recorded_frames, simulate_replay
from hapticsim.diagrams.simulation.teleoperation_replay import (
    FORCE_ARROW_M_PER_N,
    REMOTE,
    TOOL_PATH,
    remote_origin,
)
from hapticsim.diagrams.teleoperation.remote_robot import TOOL_RADIUS_M, WALL_SIZE_M


def _page(path):
    """(every track by path and name, the last static transform of each path, the paths given objects)."""
    messages = page_messages(path.read_text())
    animations = [m for m in messages if m["type"] == "set_animation"]
    assert len(animations) == 1  # one recording: one time slider plays master and slave together
    tracks = {a["path"]: {t["name"]: t["keys"] for t in a["clip"]["tracks"]} for a in animations[0]["animations"]}
    placed = {m["path"]: np.reshape(m["matrix"], (4, 4)).T for m in messages if m["type"] == "set_transform"}
    objects = {m["path"] for m in messages if m["type"] == "set_object"}
    return tracks, placed, objects


def _value(tracks, path, name, frame):
    return np.asarray(tracks[path][name][frame]["value"], dtype=float)


def test_a_teleoperation_replay_shows_the_master_and_the_remote_robot_in_step_with_the_delay(tmp_path):
    """five-link-teleop-wall over 50 ms each way: the five-link links and handle, and beside them the Cartesian
    robot whose tool sits, frame by frame, where the log puts it; the tool-force arrow as long as the logged
    contact force; the commanded ball the master's displacement as it was 50 ms earlier."""
    name, scenario = load_scenario("five-link-teleop-wall")
    page, delay_s, duration = tmp_path / "teleop.html", 0.05, 0.6
    scenario.environment.delay_s = delay_s
    log = simulate_replay(name, scenario, page, duration=duration)
    tracks, placed, objects = _page(page)
    frames = recorded_frames(log)
    assert len(frames) == int(duration * FRAMES_PER_SECOND) + 1
    # The master: the device's links (the visualizer's) and the handle's ball, animated over every frame.
    links = [path for path in tracks if path.startswith("/drake/visualizer/five_link/")]
    assert len(links) >= 5 and all(len(tracks[p][".position"]) >= len(frames) - 1 for p in links)
    assert len(tracks["/environment/handle"][".position"]) == len(frames)
    # The remote robot beside it, named as its plant names its bodies and geometry.
    handle_start = np.asarray(start_device(name, scenario).initial_handle_position)
    origin = remote_origin(handle_start)
    np.testing.assert_allclose(placed[REMOTE][:3, 3], origin, atol=1e-12)
    assert {f"{TOOL_PATH}/sphere", f"{REMOTE}/wall", f"{REMOTE}/rail_x", f"{REMOTE}/carriage_x/rail_y"} <= objects
    assert abs(origin - handle_start)[0] > WALL_SIZE_M[0] / 2  # side by side: the handle beyond the wall's edge
    # The wall's top face where the plant's is: the tool's radius below the tool's start (gap 0).
    np.testing.assert_allclose(placed[f"{REMOTE}/wall"][:3, 3], [0.0, 0.0, -TOOL_RADIUS_M - WALL_SIZE_M[2] / 2])
    position, force = log.signals["slave_position"], log.signals["tool_force"]
    checked = [0, len(frames) // 3, 2 * len(frames) // 3, len(frames) - 1]
    for frame in checked:
        row = frames[frame][1]
        # each carriage moved by its own joint; the tool's place in the page the logged one, beside the master
        tool = (origin + _value(tracks, f"{REMOTE}/carriage_x", ".position", frame)
                + _value(tracks, f"{REMOTE}/carriage_x/carriage_y", ".position", frame)
                + _value(tracks, TOOL_PATH, ".position", frame))
        np.testing.assert_allclose(tool, origin + position[row], atol=1e-12)
        np.testing.assert_allclose(_value(tracks, f"{REMOTE}/tool_force", ".position", frame), position[row],
                                   atol=1e-12)
        length = _value(tracks, f"{REMOTE}/tool_force/arrow", ".scale", frame)[2]
        assert length == pytest.approx(max(FORCE_ARROW_M_PER_N * np.linalg.norm(force[row]), 1e-6), rel=1e-6)
    # The hand presses the handle down: the tool is on the wall, pushed up (the arrow along +z, its length the force).
    pressed = max(range(len(frames)), key=lambda f: force[frames[f][1], 2])
    assert force[frames[pressed][1], 2] > 1.0
    quaternion = _value(tracks, f"{REMOTE}/tool_force", ".quaternion", pressed)  # three.js: x, y, z, w
    tilt = 2 * np.arcsin(min(1.0, np.linalg.norm(quaternion[:2])))
    assert tilt < np.radians(10)
    # The channel's delay: the command is the master's displacement 50 periods late, and one more: the channel
    # samples at a tick what the handle's state was before the tick's update (the log's first row is the start's).
    lag = round(delay_s / scenario.controller.period) + 1
    master = log.signals["handle_measured"] - handle_start
    commanded = log.signals["slave_commanded_position"]
    np.testing.assert_allclose(commanded[lag + 1:], master[1:-lag], atol=1e-12)
    np.testing.assert_allclose(commanded[:lag + 1], 0.0, atol=1e-12)  # the channel's first packets: zeros
    assert np.abs(commanded[lag:] - master[lag:]).max() > 1e-4  # the lag is seen: the handle moves meanwhile
    for frame in checked:
        row = frames[frame][1]
        np.testing.assert_allclose(_value(tracks, f"{REMOTE}/commanded", ".position", frame), commanded[row])
        np.testing.assert_allclose(_value(tracks, f"{REMOTE}/master", ".position", frame), master[row])


def test_the_delta_teleoperation_replay_and_a_bad_replay_path(tmp_path):
    """delta-teleop-wall through the command line: the delta's links and the remote tool in one animation, the
    tool where the saved log puts it; a --replay path that cannot be written is refused before the run."""
    page, out = tmp_path / "delta.html", tmp_path / "out"
    result = run_cli("simulate", "delta-teleop-wall", "--duration", 0.3, "--replay", page, "--out", out)
    assert result.returncode == 0, result.stderr
    tracks, placed, _ = _page(page)
    assert [p for p in tracks if p.startswith("/drake/visualizer/delta")]
    with np.load(out / "delta-teleop-wall.npz") as saved:
        time, position = saved["time"], saved["slave_position"]
    last = len(tracks[TOOL_PATH][".position"]) - 1
    row = min(int(np.searchsorted(time, last / FRAMES_PER_SECOND)), len(time) - 1)
    tool = sum(_value(tracks, path, ".position", last)
               for path in (f"{REMOTE}/carriage_x", f"{REMOTE}/carriage_x/carriage_y", TOOL_PATH))
    np.testing.assert_allclose(tool, position[row], atol=1e-12)
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    result = run_cli("simulate", "delta-teleop-wall", "--duration", 0.3, "--replay", blocker / "delta.html",
                     "--out", tmp_path / "refused")
    assert result.returncode != 0
    assert "--replay file" in result.stderr and "is a file" in result.stderr
    assert "Traceback" not in result.stderr and "simulating" not in result.stderr  # refused before the run
    assert not (tmp_path / "refused").exists()
