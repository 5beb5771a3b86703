# Built-in scenarios of `hapticsim simulate NAME`. Every field is documented (with its unit) in
# diagrams/scenarios.py; a field left out keeps its default there.

five-link-hold:
  # Gravity compensation on, nobody at the handle: the handle must stay where it was released.
  # (--set controller.inertia=true --set controller.friction=true gives the paper's full compensation.)
  device: five-link
  initial_q: [0.0, 0.6, -0.2]
  duration: 5.0
  controller:
    gravity: true
    friction_estimate: {coulomb: [0.02, 0.03, 0.03], viscous: [0.002, 0.002, 0.002]}
  backend: !SimulatedDevice
    friction: {coulomb: [0.02, 0.03, 0.03], viscous: [0.002, 0.002, 0.002]}
  test_bed: !Free {}

five-link-force-display:
  # The handle clamped to the world through a stiff force sensor; 3 N commanded along -z (downwards)
  # from 0.2 s, gravity compensated.
  device: five-link
  initial_q: [0.0, 0.6, -0.2]
  duration: 1.5
  desired_force: [0.0, 0.0, -3.0]
  desired_force_start: 0.2
  controller:
    gravity: true
  backend: !SimulatedDevice
    friction: {coulomb: [0.02, 0.03, 0.03], viscous: [0.002, 0.002, 0.002]}
  test_bed: !ForceClamp {}

five-link-free-fall:
  # No compensation: released at rest, the device falls under its own weight.
  device: five-link
  initial_q: [0.0, 0.6, -0.2]
  duration: 2.0
  controller:
    gravity: false
  backend: !SimulatedDevice
    friction: {coulomb: [0.02, 0.03, 0.03], viscous: [0.002, 0.002, 0.002]}
  test_bed: !Free {}
