"""The applications: the command line, the report and the benchmarks."""
