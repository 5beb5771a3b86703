"""Test beds that hold the simulated handle: free, force clamp, linear stage, operator hand."""
