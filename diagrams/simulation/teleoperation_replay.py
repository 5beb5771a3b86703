"""The remote site of a teleoperation run, drawn beside the master in its replay (replay.py).

The master (the device's mechanism, animated by the MeshcatVisualizer, and the handle's red ball) stays where
it is; the remote robot is drawn REMOTE_OFFSET_M beside the handle's start, under REMOTE, from the run's log
and in the same recording, so one time slider plays both. Its paths follow the robot's kinematic tree (the
x carriage carries the y carriage, which carries the tool), each moved by its own joint's coordinate, so
that the tool's place in the page is the logged slave_position:

- REMOTE/rail_x, fixed: the rail the x carriage runs on;
- REMOTE/carriage_x (x), with its rail_y; REMOTE/carriage_x/carriage_y (y); REMOTE/carriage_x/carriage_y/tool
  (z): the spherical tool (its radius) on its quill;
- REMOTE/wall or REMOTE/soft_object: what the tool touches, the remote plant's own shape and pose;
- REMOTE/tool_force: an arrow from the tool's centre along the contact force on it, FORCE_ARROW_M_PER_N long;
- REMOTE/commanded: a green ghost ball where the slave is told to go (slave_commanded_position: the master's
  displacement as the channel delivered it), and REMOTE/master a red one where the master's handle is now
  (handle_measured, from its start): the gap between them is the channel's delay, the gap from the
  commanded ball to the tool the slave's tracking and the wall.
"""

import math

import numpy as np
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba
from pydrake.geometry import Sphere as SphereShape
from pydrake.math import RigidTransform, RotationMatrix

from hapticsim.diagrams.teleoperation.environment import Teleoperation
from hapticsim.diagrams.teleoperation.remote_robot import TOOL_RADIUS_M, touched_geometry

REMOTE = "/remote"  # the Meshcat path of the remote site
REMOTE_OFFSET_M = (0.4, 0.0, 0.0)  # m: the remote tool's start from the master handle's start, in the page
GANTRY_HEIGHT_M = 0.08  # m: the carriages' rails above the tool's start (drawn only: the plant has no rails)
RAIL_LENGTH_M = 0.2  # m
RAIL_SECTION_M = 0.01  # m
QUILL_RADIUS_M = 0.002  # m
FORCE_ARROW_M_PER_N = 0.005  # m of arrow per N of contact force
FORCE_ARROW_RADIUS_M = 0.003  # m
CAMERA_FROM_TARGET_M = (0.15, 0.75, 0.35)  # m: where the page's camera starts, from between handle and tool
TOOL_PATH = f"{REMOTE}/carriage_x/carriage_y/tool"
_STEEL, _CARRIAGE = Rgba(0.45, 0.45, 0.5, 1.0), Rgba(0.25, 0.35, 0.6, 1.0)


def remote_origin(handle_start) -> np.ndarray:
    """(3, m) where the page draws the remote tool's start: beside the master handle's start."""
    return np.asarray(handle_start, dtype=float) + np.asarray(REMOTE_OFFSET_M)


def draw_remote_site(meshcat: Meshcat, environment: Teleoperation, handle_start) -> None:
    """The remote site's fixed parts and its robot at its start, REMOTE_OFFSET_M beside the handle's start."""
    meshcat.SetTransform(REMOTE, RigidTransform(remote_origin(handle_start)))
    height, length, section = GANTRY_HEIGHT_M, RAIL_LENGTH_M, RAIL_SECTION_M
    meshcat.SetObject(f"{REMOTE}/rail_x", Box(length, section, section), _STEEL)
    meshcat.SetTransform(f"{REMOTE}/rail_x", RigidTransform([0.0, 0.0, height + section]))
    meshcat.SetObject(f"{REMOTE}/carriage_x/rail_y", Box(section, length, section), _STEEL)
    meshcat.SetTransform(f"{REMOTE}/carriage_x/rail_y", RigidTransform([0.0, 0.0, height]))
    meshcat.SetObject(f"{REMOTE}/carriage_x/carriage_y/block", Box(2 * section, 2 * section, section), _CARRIAGE)
    meshcat.SetTransform(f"{REMOTE}/carriage_x/carriage_y/block", RigidTransform([0.0, 0.0, height - section]))
    meshcat.SetObject(f"{TOOL_PATH}/sphere", SphereShape(TOOL_RADIUS_M), Rgba(0.9, 0.5, 0.1, 1.0))
    meshcat.SetObject(f"{TOOL_PATH}/quill", Cylinder(QUILL_RADIUS_M, height), _STEEL)
    meshcat.SetTransform(f"{TOOL_PATH}/quill", RigidTransform([0.0, 0.0, 0.5 * height]))
    touched = touched_geometry(environment.remote)
    if touched is not None:
        name, shape, pose, colour = touched
        meshcat.SetObject(f"{REMOTE}/{name}", shape, Rgba(*colour))
        meshcat.SetTransform(f"{REMOTE}/{name}", pose)
    # A unit arrow along its z, scaled to the force's length frame by frame.
    meshcat.SetObject(f"{REMOTE}/tool_force/arrow/shaft", Cylinder(FORCE_ARROW_RADIUS_M, 1.0),
                      Rgba(0.85, 0.1, 0.75, 1.0))
    meshcat.SetTransform(f"{REMOTE}/tool_force/arrow/shaft", RigidTransform([0.0, 0.0, 0.5]))
    for name, colour in (("commanded", Rgba(0.1, 0.8, 0.2, 0.35)), ("master", Rgba(0.9, 0.1, 0.1, 0.35))):
        meshcat.SetObject(f"{REMOTE}/{name}", SphereShape(TOOL_RADIUS_M), colour)


def view_side_by_side(meshcat: Meshcat, handle_start) -> None:
    """The page opens looking at the master's handle and the remote tool together, from the handle's side."""
    target = 0.5 * (np.asarray(handle_start, dtype=float) + remote_origin(handle_start))
    meshcat.SetCameraPose(target + np.asarray(CAMERA_FROM_TARGET_M), target)


def record_remote_site(meshcat: Meshcat, log, frames: list[tuple[float, int]], handle_start) -> None:
    """The robot's joints, the contact force, the commanded and the master's positions, one key frame per
    (time in the recording, log row) of frames."""
    position, force = log.signals["slave_position"], log.signals["tool_force"]
    commanded = log.signals["slave_commanded_position"]
    master = log.signals["handle_measured"] - np.asarray(handle_start, dtype=float)
    for time, row in frames:
        x, y, z = (float(v) for v in position[row])
        meshcat.SetTransform(f"{REMOTE}/carriage_x", RigidTransform([x, 0.0, 0.0]), time_in_recording=time)
        meshcat.SetTransform(f"{REMOTE}/carriage_x/carriage_y", RigidTransform([0.0, y, 0.0]), time_in_recording=time)
        meshcat.SetTransform(TOOL_PATH, RigidTransform([0.0, 0.0, z]), time_in_recording=time)
        meshcat.SetTransform(f"{REMOTE}/commanded", RigidTransform(commanded[row]), time_in_recording=time)
        meshcat.SetTransform(f"{REMOTE}/master", RigidTransform(master[row]), time_in_recording=time)
        magnitude = math.sqrt(float(force[row] @ force[row]))
        rotation = RotationMatrix.MakeFromOneVector(force[row], 2) if magnitude > 1e-9 else RotationMatrix()
        meshcat.SetTransform(f"{REMOTE}/tool_force", RigidTransform(rotation, [x, y, z]), time_in_recording=time)
        # three.js cannot invert a zero scale: an arrow of no force is a micrometre long
        length = max(FORCE_ARROW_M_PER_N * magnitude, 1e-6)
        meshcat.SetProperty(f"{REMOTE}/tool_force/arrow", "scale", [1.0, 1.0, length], time_in_recording=time)
