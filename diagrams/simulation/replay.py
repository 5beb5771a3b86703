"""A run recorded for a browser: `hapticsim simulate SCENARIO --replay FILE.html`.

The scenario runs as fast as it goes (not in real time) with a MeshcatVisualizer on a Meshcat server that
binds localhost on a port it picks; Meshcat records every frame the visualizer publishes (the mechanism's
links and handle, 64 frames per simulated second by the visualizer's default), and the run's environment
is drawn beside it: a wall as a thin grey slab whose top face is the wall's plane, a sphere as a sphere,
a spring's anchor as a small ball, and the handle's true position as a red ball moved with the recording
and a sphere's god-object proxy as a yellow one (both from the log, one key frame per recorded frame). A
viscous field has nothing to draw. A teleoperation run's remote robot, what it touches, its tool force and
the channel's command are drawn beside the master, in the same recording (teleoperation_replay.py).

StaticHtml() then gives one self-contained page (three.js and the recorded animation inlined), playable
offline from the file; it is written atomically. The server stops when the Meshcat object is freed.
"""

import math

import numpy as np
from pydrake.geometry import Box, Meshcat, MeshcatParams, Rgba
from pydrake.geometry import Sphere as SphereShape
from pydrake.math import RigidTransform, RotationMatrix

from hapticsim.diagrams.common.files import write_atomically
from hapticsim.diagrams.rendering.environment import Sphere, Spring, Teleoperation, Wall
from hapticsim.diagrams.scenarios.scenario import Scenario
from hapticsim.diagrams.simulation.run import SimulationInterrupted, SimulationLog, advance, build_scenario
from hapticsim.diagrams.simulation.teleoperation_replay import (
    draw_remote_site,
    record_remote_site,
    view_side_by_side,
)

FRAMES_PER_SECOND = 64.0  # the recording's frame rate: MeshcatVisualizer's default publish rate
ROOT = "/environment"  # the Meshcat path of everything drawn beside the mechanism
WALL_SIZE_M = (0.12, 0.12, 0.002)  # m, the slab drawn for a wall (a plane has no size)
MARKER_RADIUS_M = 0.004  # m, the handle's and the proxy's balls


def local_meshcat() -> Meshcat:
    """A Meshcat server on localhost only, on a port it picks (MeshcatParams: host "localhost", port None)."""
    params = MeshcatParams()
    params.host = "localhost"
    params.port = None
    return Meshcat(params)


def _draw_environment(meshcat: Meshcat, environment, origin) -> None:
    """The scenario's environment, its points offset by origin (3, m, the handle's start)."""
    origin = np.asarray(origin, dtype=float)
    if isinstance(environment, Wall):
        normal = np.asarray(environment.normal, dtype=float)
        normal = normal / np.linalg.norm(normal)
        rotation = RotationMatrix.MakeFromOneVector(normal, 2)  # the slab's z along the normal
        centre = origin + np.asarray(environment.point, dtype=float) - 0.5 * WALL_SIZE_M[2] * normal
        meshcat.SetObject(f"{ROOT}/wall", Box(*WALL_SIZE_M), Rgba(0.6, 0.6, 0.65, 0.6))
        meshcat.SetTransform(f"{ROOT}/wall", RigidTransform(rotation, centre))
    elif isinstance(environment, Sphere):
        meshcat.SetObject(f"{ROOT}/sphere", SphereShape(environment.radius), Rgba(0.3, 0.5, 0.9, 0.5))
        meshcat.SetTransform(f"{ROOT}/sphere", RigidTransform(origin + np.asarray(environment.centre, dtype=float)))
    elif isinstance(environment, Spring):
        meshcat.SetObject(f"{ROOT}/anchor", SphereShape(0.003), Rgba(0.2, 0.7, 0.2, 1.0))
        meshcat.SetTransform(f"{ROOT}/anchor", RigidTransform(origin + np.asarray(environment.anchor, dtype=float)))


def recorded_frames(log: SimulationLog) -> list[tuple[float, int]]:
    """(time in the recording, s; the log's row at it) for each recorded frame, 1/FRAMES_PER_SECOND apart."""
    if log.time.size == 0:
        return []
    frames = int(math.floor(log.time[-1] * FRAMES_PER_SECOND)) + 1
    return [(frame / FRAMES_PER_SECOND,
             min(int(np.searchsorted(log.time, frame / FRAMES_PER_SECOND)), len(log.time) - 1))
            for frame in range(frames)]


def _record_points(meshcat: Meshcat, log: SimulationLog) -> None:
    """The handle's true position as a red ball and a sphere's proxy as a yellow one, one key frame per recorded
    frame, from the log."""
    for signal, name, colour in (("handle_position", "handle", Rgba(0.9, 0.1, 0.1, 1.0)),
                                 ("proxy_position", "proxy", Rgba(0.95, 0.8, 0.1, 1.0))):
        if signal not in log.signals or log.time.size == 0:
            continue
        path = f"{ROOT}/{name}"
        meshcat.SetObject(path, SphereShape(MARKER_RADIUS_M), colour)
        positions = log.signals[signal]
        for time, row in recorded_frames(log):
            meshcat.SetTransform(path, RigidTransform(positions[row]), time_in_recording=time)


def simulate_replay(name: str, scenario: Scenario, path, *, duration: float | None = None) -> SimulationLog:
    """Runs the scenario, writes its recorded Meshcat animation to path (an .html page) and returns its log.

    A run stopped by Ctrl-C still writes the replay up to where it stopped, then raises SimulationInterrupted.
    ValueError for a scenario without a simulated mechanism (the driver stub has nothing to draw).
    """
    meshcat = local_meshcat()
    built = build_scenario(name, scenario, meshcat)
    if built.station.mechanism is None:
        raise ValueError(f"scenario {name}: a replay needs the simulated device (the {type(scenario.backend).__name__}"
                         " back-end has no mechanism to draw)")
    handle_start = built.setup.initial_handle_position
    teleoperation = isinstance(scenario.environment, Teleoperation)
    if teleoperation:
        draw_remote_site(meshcat, scenario.environment, handle_start)
        view_side_by_side(meshcat, handle_start)
    elif scenario.environment is not None:
        _draw_environment(meshcat, scenario.environment, handle_start)
    meshcat.StartRecording(frames_per_second=FRAMES_PER_SECOND, set_visualizations_while_recording=False)
    interrupted = None
    try:
        log = advance(built, scenario.duration if duration is None else duration)
    except SimulationInterrupted as stop:
        log, interrupted = stop.log, stop
    _record_points(meshcat, log)
    if teleoperation:
        record_remote_site(meshcat, log, recorded_frames(log), handle_start)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html = meshcat.StaticHtml()
    write_atomically(path, lambda tmp: tmp.write_text(html))
    if interrupted is not None:
        raise interrupted
    return log
