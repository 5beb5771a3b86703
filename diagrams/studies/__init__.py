"""Studies over simulations and models: the papers' evaluations and experiments, optimization, calibration."""
