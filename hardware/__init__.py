"""The station contract and its back-ends: the simulated device and the driver stub."""
