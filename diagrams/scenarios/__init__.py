"""Scenarios: the typed Scenario dataclass, the built-in scenarios and command-line overrides."""

from hapticsim.diagrams.scenarios.overrides import apply_overrides, with_backend

__all__ = ["apply_overrides", "with_backend"]
