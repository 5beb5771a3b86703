"""`hapticsim view five-link`: the mechanism in Meshcat, posed by three angle sliders."""

import sys
import time

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.diagrams.devices.five_link.plant import ACTUATED_JOINTS, add_five_link, consistent_positions


def view_five_link(params: FiveLinkParameters, duration: float | None = None, meshcat: Meshcat | None = None):
    """Serves the device in Meshcat (prints the URL on stderr: stdout stays free for results) until Ctrl-C or `duration` seconds.

    The sliders set theta1..theta3 within the joint limits; the passive joints follow, so the loop
    stays closed in every pose shown.
    """
    meshcat = meshcat or Meshcat()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    elements = add_five_link(plant, params, loop_constraint=False)
    plant.Finalize()
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)

    limits = params.joint_limits()
    home = params.home_configuration()
    for name, value in zip(ACTUATED_JOINTS, home):
        lo, hi = limits[name]
        meshcat.AddSlider(name, lo, hi, 0.005, value)
    print(f"Meshcat: {meshcat.web_url()}  (Ctrl-C to quit)", file=sys.stderr, flush=True)

    shown = None
    start = time.monotonic()
    while duration is None or time.monotonic() - start < duration:
        theta = np.array([meshcat.GetSliderValue(name) for name in ACTUATED_JOINTS])
        if shown is None or not np.array_equal(theta, shown):
            plant.SetPositions(plant_context, consistent_positions(plant, elements, theta))
            diagram.ForcedPublish(context)
            shown = theta
        time.sleep(0.05)
    for name in ACTUATED_JOINTS:
        meshcat.DeleteSlider(name)
