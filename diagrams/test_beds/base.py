"""What every test bed type implements, so that the code that builds, logs and summarizes a run never
asks which test bed it has."""

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import DiagramBuilder, OutputPort


class TestBedBase(ABC):
    """A test bed: what holds the simulated handle, as a scenario's `test_bed` (a tagged dataclass).

    A test bed is part of the simulated plant (it is physics) and adds analysis outputs: what a real
    test bed's instruments would read. The controller never sees them.

    Class attributes:
        needs_plant: whether it needs the simulated plant (the SimulatedDevice back-end); a driver
            stub has none for it to hold.
        signals: the names of the analysis outputs add_instruments returns, in the order a run logs
            them (each becomes a logged signal of the same name).
    """

    __test__ = False  # its name starts with "Test", but it is not a test class

    needs_plant: ClassVar[bool] = True
    signals: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def validate(self):
        """Raises ValueError for fields out of their range; returns self."""

    def add_physics(self, plant: MultibodyPlant, handle: Frame, anchor_position) -> None:
        """Before Finalize: the test bed's bodies and force elements. handle is the frame it holds;
        anchor_position (3, m, base frame) is the handle's position at the initial configuration."""

    def add_instruments(self, builder: DiagramBuilder, plant: MultibodyPlant, handle: Frame,
                        anchor_position) -> dict[str, OutputPort]:
        """After Finalize: the test bed's instruments and drives; returns its analysis outputs by name
        (exactly `signals`)."""
        return {}

    @abstractmethod
    def summarize(self, time: np.ndarray, signals: dict[str, np.ndarray], scenario) -> dict:
        """The entries the test bed adds to a run's summary: pure functions of the log's time (s), its
        signals (name -> (N, size) array) and the run's scenario."""
