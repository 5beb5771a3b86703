"""The plant the simulated five-link station wraps: the device, its test bed and their instruments."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.diagrams.devices.five_link.plant import ACTUATED_JOINTS, add_five_link_plant
from hapticsim.diagrams.test_beds import TestBed, add_test_bed_instruments, add_test_bed_physics
from hapticsim.hardware.simulated_device import MechanismPlant


def five_link_mechanism(params: FiveLinkParameters, test_bed: TestBed, time_step: float, handle_start):
    """add_mechanism(builder) for make_station: the device (loop closed, SAP) and the test bed.

    handle_start (m) is where a test bed anchors (the handle's position at the initial configuration).
    The returned MechanismPlant carries the device's FiveLinkElements as `device_elements`.
    """

    def add(builder: DiagramBuilder) -> MechanismPlant:
        plant, scene_graph, elements = add_five_link_plant(
            builder, params, time_step=time_step,
            before_finalize=lambda plant, elements: add_test_bed_physics(
                plant, test_bed, elements.handle, handle_start),
        )
        outputs = add_test_bed_instruments(builder, plant, test_bed, elements.handle, handle_start)
        outputs["query_object"] = scene_graph.get_query_output_port()
        mechanism = MechanismPlant(
            plant=plant,
            actuated_joints=[elements.joints[name] for name in ACTUATED_JOINTS],
            torque_constant=np.asarray(params.K, dtype=float),
            gear_ratio=np.asarray(params.G, dtype=float),
            analysis_outputs=outputs,
            device_elements=elements,
        )
        return mechanism

    return add
