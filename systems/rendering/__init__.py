"""Haptic rendering: virtual environments from the handle's position and velocity to a desired force, the
handle state from the encoders, and a passivity observer and controller."""
