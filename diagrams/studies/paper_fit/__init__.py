"""The fits behind the built-in `paper-fit` parameter sets (docs/paper_fit.md): delta.py and five_link.py, each
runnable as `python -m hapticsim.diagrams.studies.paper_fit.DEVICE`; tags.py reads the sets' tags and bounds."""
