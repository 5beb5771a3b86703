"""LeafSystems of the force-control chain; each knows only its own signals, nothing of devices or scenarios."""
