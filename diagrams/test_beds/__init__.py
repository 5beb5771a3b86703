"""Test beds that hold the simulated handle: free, force clamp, linear stage, operator hand.

One module per test bed type, each a dataclass loaded from a scenario's YAML by its tag (`!Free {}`,
`!ForceClamp {...}`, `!LinearStage {...}`, `!OperatorHand {...}`) and implementing TestBedBase
(base.py): validate(), needs_plant, add_physics (bodies and force elements, before Finalize),
add_instruments (instruments and drives, after Finalize, as named analysis outputs), signals (those
outputs' names, which a run logs) and summarize (its entries in a run's summary). Their LeafSystems
live in systems/instruments/.
"""

from typing import Union

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import DiagramBuilder, OutputPort

from hapticsim.diagrams.test_beds.base import TestBedBase
from hapticsim.diagrams.test_beds.force_clamp import ForceClamp
from hapticsim.diagrams.test_beds.free import Free
from hapticsim.diagrams.test_beds.linear_stage import LinearStage
from hapticsim.diagrams.test_beds.operator_hand import OperatorHand

# The scenario's tagged union: yaml_load_typed picks the member by its YAML tag.
TestBed = Union[Free, ForceClamp, LinearStage, OperatorHand]


def add_test_bed_physics(plant: MultibodyPlant, test_bed: TestBed, handle: Frame, p0) -> None:
    """Before Finalize: the test bed's bodies and force elements (TestBedBase.add_physics)."""
    test_bed.add_physics(plant, handle, p0)


def add_test_bed_instruments(builder: DiagramBuilder, plant: MultibodyPlant, test_bed: TestBed, handle: Frame,
                             p0) -> dict[str, OutputPort]:
    """After Finalize: the test bed's instruments, as named analysis outputs (TestBedBase.add_instruments)."""
    return test_bed.add_instruments(builder, plant, handle, p0)


__all__ = ["TestBed", "TestBedBase", "Free", "ForceClamp", "LinearStage", "OperatorHand",
           "add_test_bed_physics", "add_test_bed_instruments"]
