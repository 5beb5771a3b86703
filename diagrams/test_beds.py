"""Test beds that hold the simulated handle: nothing (a free handle), or a clamp through a force sensor.

A test bed is part of the simulated plant (it is physics) and adds an analysis output: what a real
test bed's instrument would read. The controller never sees it.
"""

from dataclasses import dataclass
from typing import Union

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, Frame, LinearBushingRollPitchYaw
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort


@dataclass
class Free:
    """No test bed: nothing touches the handle (`!Free {}`)."""


@dataclass
class ForceClamp:
    """The handle clamped to the world through a stiff force sensor (`!ForceClamp {}`).

    The sensor is a translational spring-damper from the handle to an anchor at the handle's initial
    position; it reads the force the handle exerts on it, k (p - p0) + c v, in the base frame. Its
    stiffness is that of sensor plus clamp; the value is kept below what a 1 ms explicit step can
    integrate stably for the handle's effective mass (k h^2 / m << 4).
    """

    stiffness: float = 2.0e4  # N/m
    damping: float = 60.0  # N*s/m

    def validate(self):
        if not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(
                f"ForceClamp needs stiffness > 0 and damping >= 0 (got {self.stiffness}, {self.damping})"
            )
        return self


TestBed = Union[Free, ForceClamp]


class HandleForceSensor(LeafSystem):
    """The reading of the clamp's force sensor.

    .. pydrake_system::

        name: HandleForceSensor
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - force

    force (3, N, base frame): the force the handle exerts on the sensor, k (p - p0) + c v, which is
    exactly the negative of what the plant's bushing applies to the handle.

    Args:
        body_index: index of the body carrying the handle.
        p_BH: handle point in that body's frame (m).
        p0: anchor, the sensor's rest position (m, base frame).
        stiffness (N/m), damping (N*s/m): the clamp's.
    """

    def __init__(self, body_index, p_BH, p0, stiffness, damping):
        super().__init__()
        self._body = int(body_index)
        self._p_BH = np.asarray(p_BH, dtype=float)
        self._p0 = np.asarray(p0, dtype=float)
        self._k, self._c = float(stiffness), float(damping)
        self._poses = self.DeclareAbstractInputPort("body_poses", Value[list[RigidTransform]]([]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value[list[SpatialVelocity]]([])
        )
        self.DeclareVectorOutputPort("force", 3, self._calc)

    def _calc(self, context, output):
        X_WB = self._poses.Eval(context)[self._body]
        V_WB = self._velocities.Eval(context)[self._body]
        p_BH_W = X_WB.rotation().multiply(self._p_BH)
        p = X_WB.translation() + p_BH_W
        v = V_WB.translational() + np.cross(V_WB.rotational(), p_BH_W)
        output.SetFromVector(self._k * (p - self._p0) + self._c * v)


def add_test_bed_physics(plant: MultibodyPlant, test_bed: TestBed, handle: Frame, p0) -> Frame | None:
    """Before Finalize: the test bed's bodies and force elements. Returns the anchor frame, if any."""
    if isinstance(test_bed, Free):
        return None
    if isinstance(test_bed, ForceClamp):
        test_bed.validate()
        anchor = plant.AddFrame(FixedOffsetFrame("clamp_anchor", plant.world_frame(), RigidTransform(p0)))
        k, c = test_bed.stiffness, test_bed.damping
        # Torque stiffness zero: the clamp holds the point, the handle may turn (a ball joint).
        plant.AddForceElement(
            LinearBushingRollPitchYaw(anchor, handle, [0, 0, 0], [0, 0, 0], [k, k, k], [c, c, c])
        )
        return anchor
    raise TypeError(f"unknown test bed {type(test_bed).__name__}")


def add_test_bed_instruments(
    builder: DiagramBuilder, plant: MultibodyPlant, test_bed: TestBed, handle: Frame, p0
) -> dict[str, OutputPort]:
    """After Finalize: the test bed's instruments, as named analysis outputs."""
    if isinstance(test_bed, ForceClamp):
        sensor = builder.AddNamedSystem(
            "force_sensor",
            HandleForceSensor(handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(), p0,
                              test_bed.stiffness, test_bed.damping),
        )
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), sensor.get_input_port(1))
        return {"sensor_force": sensor.get_output_port()}
    return {}
