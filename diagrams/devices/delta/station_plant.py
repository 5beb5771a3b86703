"""The plant the simulated delta station wraps: the device, its test bed and their instruments."""

from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.plant import ACTUATED_JOINTS, add_delta_plant
from hapticsim.diagrams.test_beds import TestBed, add_test_bed_instruments, add_test_bed_physics
from hapticsim.hardware.simulated_device import MechanismPlant


def delta_mechanism(params: DeltaParameters, test_bed: TestBed, time_step: float, handle_start, passive: bool = False):
    """add_mechanism(builder) for make_station: the delta device, loops closed, in a SAP plant, with
    the counterweight mechanism if passive, and the test bed.

    The test bed holds the platform frame at P_e (the handle); handle_start (m) is where it anchors
    (the platform's position at the initial configuration). The returned MechanismPlant carries the
    device's DeltaElements as `device_elements`.
    """

    def add(builder: DiagramBuilder) -> MechanismPlant:
        plant, scene_graph, elements = add_delta_plant(
            builder, params, time_step=time_step, passive=passive,
            before_finalize=lambda plant, elements: add_test_bed_physics(
                plant, test_bed, elements.platform, handle_start),
        )
        outputs = add_test_bed_instruments(builder, plant, test_bed, elements.platform, handle_start)
        outputs["query_object"] = scene_graph.get_query_output_port()
        K, G = params.motor_constants()
        return MechanismPlant(
            plant=plant,
            actuated_joints=[elements.joints[name] for name in ACTUATED_JOINTS],
            torque_constant=K,
            gear_ratio=G,
            analysis_outputs=outputs,
            device_elements=elements,
        )

    return add
