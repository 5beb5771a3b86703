"""Scenarios: the typed Scenario dataclass, the built-in scenarios and command-line overrides."""
