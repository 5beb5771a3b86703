"""A scenario's test bed as the simulated station's PlantAttachment (hardware/simulated_device.py).

Transitional: it forwards to the test beds' free functions. Once each test bed class has its own
add_physics and add_instruments, the test bed is the attachment and plant_attachment(test_bed) is
test_bed itself.
"""

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import DiagramBuilder, OutputPort

from hapticsim.diagrams.test_beds.beds import TestBed, add_test_bed_instruments, add_test_bed_physics
from hapticsim.hardware.simulated_device import PlantAttachment


class _TestBedAttachment:
    def __init__(self, test_bed: TestBed):
        self.test_bed = test_bed

    def add_physics(self, plant: MultibodyPlant, handle: Frame, anchor_position) -> None:
        add_test_bed_physics(plant, self.test_bed, handle, anchor_position)

    def add_instruments(self, builder: DiagramBuilder, plant: MultibodyPlant, handle: Frame,
                        anchor_position) -> dict[str, OutputPort]:
        return add_test_bed_instruments(builder, plant, self.test_bed, handle, anchor_position)


def plant_attachment(test_bed: TestBed) -> PlantAttachment:
    """What the station attaches to the plant for this test bed."""
    return _TestBedAttachment(test_bed)
