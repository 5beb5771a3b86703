"""Test beds that hold the simulated handle: free, force clamp, linear stage, operator hand.

One module per test bed type, each a dataclass loaded from a scenario's YAML by its tag (`!Free {}`,
`!ForceClamp {...}`, `!LinearStage {...}`, `!OperatorHand {...}`) and implementing TestBedBase
(base.py): validate(), needs_plant, add_physics (bodies and force elements, before Finalize),
add_instruments (instruments and drives, after Finalize, as named analysis outputs), signals (those
outputs' names, which a run logs) and summarize (its entries in a run's summary). Their LeafSystems
live in systems/instruments/.
"""

from typing import Union

from hapticsim.diagrams.test_beds.base import TestBedBase
from hapticsim.diagrams.test_beds.force_clamp import ForceClamp
from hapticsim.diagrams.test_beds.free import Free
from hapticsim.diagrams.test_beds.linear_stage import LinearStage
from hapticsim.diagrams.test_beds.operator_hand import HandMultisine, OperatorHand

# The scenario's tagged union: yaml_load_typed picks the member by its YAML tag.
TestBed = Union[Free, ForceClamp, LinearStage, OperatorHand]


__all__ = ["TestBed", "TestBedBase", "Free", "ForceClamp", "LinearStage", "OperatorHand", "HandMultisine"]
