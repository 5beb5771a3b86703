"""Identification of a device's gravity parameters from its calibration grid."""
