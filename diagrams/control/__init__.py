"""The force-control Diagram (any device) and its configuration; gravity compensation from a grid file."""
