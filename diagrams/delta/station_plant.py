"""The plant the simulated delta station wraps: the device alone (no test bed for it yet)."""

from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.delta.parameters import DeltaParameters
from hapticsim.diagrams.delta.plant import ACTUATED_JOINTS, add_delta_plant
from hapticsim.diagrams.test_beds import Free, TestBed
from hapticsim.hardware.simulated_device import MechanismPlant


def delta_mechanism(params: DeltaParameters, test_bed: TestBed, time_step: float, passive: bool = False):
    """add_mechanism(builder) for make_station: the delta device, loops closed, in a SAP plant, with
    the counterweight mechanism if passive."""
    if not isinstance(test_bed, Free):
        raise ValueError(f"the delta device has no {type(test_bed).__name__} test bed yet (only Free)")

    def add(builder: DiagramBuilder) -> MechanismPlant:
        plant, scene_graph, elements = add_delta_plant(builder, params, time_step=time_step, passive=passive)
        K, G = params.motor_constants()
        return MechanismPlant(
            plant=plant,
            actuated_joints=[elements.joints[name] for name in ACTUATED_JOINTS],
            torque_constant=K,
            gear_ratio=G,
            analysis_outputs={"query_object": scene_graph.get_query_output_port()},
            device_elements=elements,
        )

    return add
