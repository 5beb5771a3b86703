"""Building blocks every other package uses: errors, atomic files, parameter files, closed-chain dynamics,
figures, metrics over arrays and the calibration grid file format. Knows nothing of devices or scenarios."""
