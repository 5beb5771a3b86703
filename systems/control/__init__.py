"""LeafSystems that shape the command: force rendering, filtered derivatives, the motor current stage, a handle PID."""
