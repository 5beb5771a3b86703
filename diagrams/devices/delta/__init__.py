"""The Delta-like two-chain, four-motor device of the gravity-compensation paper: parameters, kinematics, statics, grid."""
