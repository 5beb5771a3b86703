"""LeafSystems of the force-control chain and of the test beds' instruments; each knows only its own signals,
nothing of devices or scenarios."""
