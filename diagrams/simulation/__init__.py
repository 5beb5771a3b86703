"""Building a scenario's diagram, simulating it, its log, summary and output files."""
