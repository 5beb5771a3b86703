"""Calibration of a device's holding forces on a grid of its workspace, and the grid files it writes."""
