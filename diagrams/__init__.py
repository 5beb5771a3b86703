"""Device plants and parameters, scenarios, diagram builders, test beds, analyses and the command line."""
