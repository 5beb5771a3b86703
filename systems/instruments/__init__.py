"""LeafSystems of the test beds that hold the simulated handle: a force sensor, a linear stage's drive,
an operator's grasp and the hand's path. They read the plant's body poses and velocities and act on
it through its applied spatial force input; the controller never sees them."""
