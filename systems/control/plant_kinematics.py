"""A handle's force map and speed on a tree plant whose positions follow the motors linearly, in C++.

A device whose loop closure is linear in the motor angles (q = A theta: the five-link parallelogram)
has J(theta) = J_tree(A theta) A. The handle position p(theta) is derived once, symbolically, from the
plant itself (MultibodyPlant.ToSymbolic), and differentiated; SymbolicVectorSystems then evaluate
J^T F and |J theta_dot| in C++ every tick, where a Python callback on the plant's Jacobian costs
tens of microseconds. The expressions are the plant's own kinematics, so they agree with its
numerical Jacobian to rounding (1e-16).
"""

import numpy as np
from pydrake import symbolic
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Multiplexer, SymbolicVectorSystem


def _linear_map(plant: MultibodyPlant, closure) -> np.ndarray:
    A = np.asarray(closure, dtype=float)
    if A.ndim != 2 or A.shape[0] != plant.num_positions() or plant.num_positions() != plant.num_velocities():
        raise ValueError(f"closure must be a ({plant.num_positions()} x n) matrix q = A theta on a plant with "
                         f"q_dot = v, got shape {A.shape}")
    return A


def _times(matrix, vector) -> np.ndarray:
    """matrix @ vector with Expressions, summed in Python (numpy's object matmul warns of invalid values)."""
    return np.array([sum(matrix[i, j] * vector[j] for j in range(len(vector))) for i in range(matrix.shape[0])],
                    dtype=object)


def handle_jacobian_expressions(plant: MultibodyPlant, frame: Frame, closure, theta) -> np.ndarray:
    """J = dp/dtheta (3 x n) of the frame's origin as Expressions of the Variables theta, for q = A theta."""
    A = _linear_map(plant, closure)
    symbolic_plant = plant.ToSymbolic()
    context = symbolic_plant.CreateDefaultContext()
    symbolic_plant.SetPositions(context, _times(A, theta))
    symbolic_frame = symbolic_plant.get_frame(frame.index())
    p = symbolic_plant.CalcPointsPositions(context, symbolic_frame, np.zeros(3), symbolic_plant.world_frame())
    return symbolic.Jacobian(p.ravel(), theta)


def _exported(system: SymbolicVectorSystem, inputs: list[tuple[str, int]], output: str, name: str, target: Diagram):
    """Builds target as a Diagram around system, its one vector input split into named ports."""
    builder = DiagramBuilder()
    builder.AddNamedSystem(name, system)
    mux = builder.AddNamedSystem("inputs", Multiplexer([size for _, size in inputs]))
    for i, (port, _) in enumerate(inputs):
        builder.ExportInput(mux.get_input_port(i), port)
    builder.Connect(mux.get_output_port(), system.get_input_port())
    builder.ExportOutput(system.get_output_port(), output)
    builder.BuildInto(target)


class PlantForceRendering(Diagram):
    """tau = J(theta)^T F on a tree plant with q = A theta: ForceRendering's ports, in C++.

    .. pydrake_system::

        name: PlantForceRendering
        input_ports:
        - joint_angle
        - desired_force
        output_ports:
        - joint_torque

    joint_angle: (n,) rad. desired_force: (3,) N, base frame. joint_torque: (n,) N*m. Stateless,
    direct feedthrough.

    Args:
        plant: a finalized tree MultibodyPlant of the device (positions q, q_dot = v).
        frame: the handle frame on that plant (its origin is the handle point).
        closure: A, (nq x n), the tree positions q = A theta of the motor angles theta.
    """

    def __init__(self, plant: MultibodyPlant, frame: Frame, closure):
        super().__init__()
        n = np.shape(closure)[1]
        theta, force = symbolic.MakeVectorVariable(n, "theta"), symbolic.MakeVectorVariable(3, "F")
        J = handle_jacobian_expressions(plant, frame, closure, theta)
        law = SymbolicVectorSystem(input=np.concatenate([theta, force]), output=_times(J.T, force))
        _exported(law, [("joint_angle", n), ("desired_force", 3)], "joint_torque", "force_map", self)
        self.set_name("PlantForceRendering")


class PlantHandleSpeed(Diagram):
    """|J(theta) theta_dot|, the handle's speed, on a tree plant with q = A theta, in C++.

    .. pydrake_system::

        name: PlantHandleSpeed
        input_ports:
        - joint_angle
        - joint_velocity
        output_ports:
        - handle_speed

    joint_angle: (n,) rad. joint_velocity: (n,) rad/s. handle_speed: (1,) m/s. Args as
    PlantForceRendering's.
    """

    def __init__(self, plant: MultibodyPlant, frame: Frame, closure):
        super().__init__()
        n = np.shape(closure)[1]
        theta, theta_dot = symbolic.MakeVectorVariable(n, "theta"), symbolic.MakeVectorVariable(n, "theta_dot")
        v = _times(handle_jacobian_expressions(plant, frame, closure, theta), theta_dot)
        law = SymbolicVectorSystem(input=np.concatenate([theta, theta_dot]),
                                   output=[symbolic.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])])
        _exported(law, [("joint_angle", n), ("joint_velocity", n)], "handle_speed", "speed", self)
        self.set_name("PlantHandleSpeed")
