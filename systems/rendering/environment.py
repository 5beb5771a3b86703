"""What every virtual environment is: a LeafSystem from the handle's position and velocity to a force."""

import math

from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import finite_vector


def unit_vector(name: str, values) -> list[float]:
    x, y, z = finite_vector(name, values)
    norm = math.sqrt(x * x + y * y + z * z)
    if not norm > 0:
        raise ValueError(f"{name} must not be zero (got {values!r})")
    return [x / norm, y / norm, z / norm]


class VirtualEnvironment(LeafSystem):
    """A stateless environment: desired_force = force(handle_position, handle_velocity).

    .. pydrake_system::

        name: VirtualEnvironment
        input_ports:
        - handle_position
        - handle_velocity
        output_ports:
        - desired_force

    handle_position (3, m), handle_velocity (3, m/s), desired_force (3, N): base frame; the force is the one
    the handle applies to the operator (ForceRendering's convention). Subclasses implement force(p, v) on
    Python lists (scalar math: the 1 kHz path). An environment with a state (the sphere's proxy) declares
    it and overrides _calc_force.
    """

    def __init__(self):
        super().__init__()
        self._position = self.DeclareVectorInputPort("handle_position", 3)
        self._velocity = self.DeclareVectorInputPort("handle_velocity", 3)
        self.DeclareVectorOutputPort("desired_force", 3, self._calc_force, prerequisites_of_calc=self._depends())

    def _depends(self) -> set:
        return {self.all_input_ports_ticket()}

    def inputs(self, context) -> tuple[list[float], list[float]]:
        """(p, v) as lists."""
        return self._position.Eval(context).tolist(), self._velocity.Eval(context).tolist()

    def force(self, p: list[float], v: list[float]) -> list[float]:
        raise NotImplementedError

    def _calc_force(self, context, output):
        output.SetFromVector(self.force(*self.inputs(context)))
