"""The remote robot: a 3-DOF Cartesian robot (three prismatic joints, x, y, z) with a spherical tool, and
what it touches (free space, a wall or a soft block), as a discrete MultibodyPlant with Drake's point
contact.

Why Cartesian: each axis is one prismatic joint, so the robot's dynamics are three decoupled masses (the
x carriage carries the y carriage and the tool, the y carriage the tool), the tool's Cartesian force is its
generalized force and the linearized two-port splits into one 1-DOF loop per axis, which is what the
analysis (studies/teleoperation) needs to be exact. Its contact is Drake's compliant point contact: the
tool's and the wall's point stiffnesses combine in series, so giving both 2 K_e makes the wall K_e.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    CoulombFriction,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia, UnitInertia

ROBOT = "remote_robot"
TOOL_RADIUS_M = 0.01  # m, the spherical tool's radius
# kg: the x carriage, the y carriage and the tool; an axis moves the bodies after it, so the axes' masses
# are 0.9 (x), 0.6 (y) and 0.3 kg (z)
CARRIAGE_MASSES_KG = (0.3, 0.3, 0.3)
WALL_SIZE_M = (0.4, 0.4, 0.1)  # m, the wall's box
ENVIRONMENTS = ("free", "wall", "soft-object")
SOFT_OBJECT_RADIUS_M = 0.03  # m, the soft object is a ball this size under the tool


@dataclass
class RemoteSite:
    """What the tool touches (`remote:` of `!Teleoperation`).

    environment: free (nothing), wall (a plane under the tool, normal +z), soft-object (a ball of radius
    SOFT_OBJECT_RADIUS_M under the tool, its top at the same gap). gap_m: how far below the tool's start
    the surface lies (m; 0: the tool starts touching it). stiffness: K_e, N/m, the contact's combined
    point stiffness. dissipation: Hunt and Crossley's, s/m (the contact damping is K_e d x, proportional to
    the penetration x). time_step: the plant's step, s.
    """

    environment: str = "wall"
    gap_m: float = 0.0  # m
    stiffness: float = 3000.0  # N/m
    dissipation: float = 0.0  # s/m
    time_step: float = 1e-3  # s

    def validate(self):
        if self.environment not in ENVIRONMENTS:
            raise ValueError(f"remote.environment must be one of {', '.join(ENVIRONMENTS)} (got {self.environment!r})")
        for name, value, positive in (("gap_m", self.gap_m, False), ("stiffness", self.stiffness, True),
                                      ("dissipation", self.dissipation, False), ("time_step", self.time_step, True)):
            if not (math.isfinite(value) and (value > 0 if positive else value >= 0)):
                raise ValueError(f"remote.{name} must be a finite number {'> 0' if positive else '>= 0'} (got {value})")
        return self


def _contact(stiffness: float, dissipation: float) -> ProximityProperties:
    properties = ProximityProperties()
    # Each of the two surfaces 2 K_e: in series they make K_e. No friction: the wall pushes along its normal.
    AddContactMaterial(dissipation=dissipation, point_stiffness=2.0 * stiffness,
                       friction=CoulombFriction(0.0, 0.0), properties=properties)
    return properties


def add_remote_robot(builder, site: RemoteSite) -> MultibodyPlant:
    """Adds the robot's plant and scene graph to builder; returns the plant, finalized.

    The tool's centre starts at the origin; joints x, y, z (in that order, q = the tool's centre, m).
    """
    site.validate()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, site.time_step)
    plant.set_name(ROBOT)
    # TAMSI: point contact on a tree needs no constraint solver, and it steps in a third of SAP's time here
    # (43 against 150 us a step in contact, the same penetration to 0.5 %).
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kTamsi)
    robot = plant.AddModelInstance(ROBOT)
    parent = plant.world_frame()
    bodies = []
    for axis, (name, mass) in enumerate(zip(("carriage_x", "carriage_y", "tool"), CARRIAGE_MASSES_KG)):
        body = plant.AddRigidBody(name, robot, SpatialInertia(mass, np.zeros(3), UnitInertia.SolidSphere(TOOL_RADIUS_M)))
        direction = np.eye(3)[axis]
        joint = plant.AddJoint(PrismaticJoint(f"joint_{'xyz'[axis]}", parent, body.body_frame(), direction))
        plant.AddJointActuator(f"motor_{'xyz'[axis]}", joint)
        parent = body.body_frame()
        bodies.append(body)
    tool = bodies[-1]
    properties = _contact(site.stiffness, site.dissipation)
    plant.RegisterCollisionGeometry(tool, RigidTransform(), Sphere(TOOL_RADIUS_M), "tool", properties)
    plant.RegisterVisualGeometry(tool, RigidTransform(), Sphere(TOOL_RADIUS_M), "tool", [0.9, 0.5, 0.1, 1.0])
    touched = touched_geometry(site)
    if touched is not None:
        name, shape, pose, colour = touched
        plant.RegisterCollisionGeometry(plant.world_body(), pose, shape, name, properties)
        plant.RegisterVisualGeometry(plant.world_body(), pose, shape, name, colour)
    plant.Finalize()
    return plant


def touched_geometry(site: RemoteSite):
    """What the tool touches, fixed to the world: (name, shape, pose in the world, RGBA colour), or None in free
    space. The world's origin is the tool's centre at its start."""
    surface = -TOOL_RADIUS_M - site.gap_m  # z of the surface under the tool's start
    if site.environment == "wall":
        return "wall", Box(*WALL_SIZE_M), RigidTransform([0.0, 0.0, surface - 0.5 * WALL_SIZE_M[2]]), [0.6, 0.6, 0.6, 0.5]
    if site.environment == "soft-object":
        return ("soft_object", Sphere(SOFT_OBJECT_RADIUS_M), RigidTransform([0.0, 0.0, surface - SOFT_OBJECT_RADIUS_M]),
                [0.3, 0.7, 0.3, 0.6])
    return None


def axis_masses(plant: MultibodyPlant) -> np.ndarray:
    """(3,) kg: the robot's mass along x, y and z (the diagonal of its mass matrix, which is diagonal)."""
    context = plant.CreateDefaultContext()
    return np.diag(plant.CalcMassMatrix(context)).copy()


def gravity_force(plant: MultibodyPlant) -> np.ndarray:
    """(3,) N: the actuation that holds the robot against gravity (the same in every configuration)."""
    return -plant.CalcGravityGeneralizedForces(plant.CreateDefaultContext())
