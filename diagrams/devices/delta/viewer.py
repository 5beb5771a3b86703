"""`view delta`: the Delta-like device in Meshcat, posed by platform-position sliders."""

import sys
import time

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.inspection import HOME_GRID_SPACING, home_position
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.plant import add_delta, consistent_positions

SLIDERS = ("x", "y", "z")
SLIDER_STEP_M = 0.001


def workspace_bounds(params: DeltaParameters) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) m: the bounding box of the reachable 20 mm grid vertices."""
    grid = workspace_grid(params, HOME_GRID_SPACING)
    if grid.count == 0:
        raise ValueError("the delta device reaches no point of a 20 mm grid: check its parameters")
    return grid.points.min(axis=0), grid.points.max(axis=0)


def view_delta(params: DeltaParameters, duration: float | None = None, meshcat: Meshcat | None = None):
    """Serves the device in Meshcat (prints the URL on stderr: stdout stays free for results) until Ctrl-C or `duration` seconds.

    The sliders set the platform position (m) within the workspace's bounding box; the inverse
    kinematics sets every joint, so every loop is closed in each pose shown. A slider position the
    device cannot reach (the box is larger than the workspace) leaves the last reachable pose shown.
    """
    meshcat = meshcat or Meshcat()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    elements = add_delta(plant, params, loop_constraints=False)
    plant.Finalize()
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)

    lower, upper = workspace_bounds(params)
    home = home_position(params)
    for name, lo, hi, value in zip(SLIDERS, lower, upper, home):
        meshcat.AddSlider(name, float(lo), float(hi), SLIDER_STEP_M, float(value))
    print(f"Meshcat: {meshcat.web_url()}  (Ctrl-C to quit)", file=sys.stderr, flush=True)

    shown = None
    start = time.monotonic()
    try:
        while duration is None or time.monotonic() - start < duration:
            p = np.array([meshcat.GetSliderValue(name) for name in SLIDERS])
            if (shown is None or not np.array_equal(p, shown)) and kinematics.inverse_kinematics(params, p) is not None:
                plant.SetPositions(plant_context, consistent_positions(plant, elements, p))
                diagram.ForcedPublish(context)
                shown = p
            time.sleep(0.05)
    finally:
        for name in SLIDERS:
            meshcat.DeleteSlider(name)
