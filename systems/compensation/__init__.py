"""LeafSystems that compensate the device: dynamics (gravity, inertia, friction), friction model, calibration grids."""
