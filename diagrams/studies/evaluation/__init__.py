"""Evaluations of a device as its papers do them: workspace, force, bandwidth, resolution, parasitic force."""
