"""No test bed: nothing touches the handle."""

from dataclasses import dataclass

from hapticsim.diagrams.common import metrics
from hapticsim.diagrams.test_beds.base import TestBedBase


@dataclass
class Free(TestBedBase):
    """No test bed: nothing touches the handle (`!Free {}`). Any back-end runs it, a driver stub too."""

    needs_plant = False
    signals = ()

    def validate(self):
        return self

    def summarize(self, time, signals, scenario) -> dict:
        # Left alone, the handle should stay where it started: how far it strayed.
        return {"handle_drift_m": metrics.handle_drift(signals["handle_position"])}
