"""The handle clamped to the world through a stiff force sensor."""

from dataclasses import dataclass

from pydrake.math import RigidTransform
from pydrake.multibody.tree import FixedOffsetFrame, LinearBushingRollPitchYaw

from hapticsim.diagrams.common import metrics
from hapticsim.diagrams.test_beds.base import TestBedBase
from hapticsim.systems.instruments.force_sensor import HandleForceSensor

FORCE_SETTLING_TIME = 0.5  # s, force errors count from here on (the transient of the step is over)


@dataclass
class ForceClamp(TestBedBase):
    """The handle clamped to the world through a stiff force sensor (`!ForceClamp {}`).

    The sensor is a translational spring-damper from the handle to an anchor at the handle's initial
    position; it reads the force the handle exerts on it, k (p - p0) + c v, in the base frame. Its
    stiffness is that of sensor plus clamp; the value is kept below what a 1 ms explicit step can
    integrate stably for the handle's effective mass (k h^2 / m << 4).

    The default stiffness is fitted: with the handle's effective mass it sets the resonance that
    limits the measured force bandwidth, and 3e4 N/m puts the default device's y bandwidth near the
    paper's 70 Hz (Fig. 7); the paper does not give its fixture's stiffness.

    Signals: sensor_force (3, N, base frame).
    """

    stiffness: float = 3.0e4  # N/m
    damping: float = 60.0  # N*s/m

    signals = ("sensor_force",)

    def validate(self):
        if not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(
                f"ForceClamp needs stiffness > 0 and damping >= 0 (got {self.stiffness}, {self.damping})"
            )
        return self

    def add_physics(self, plant, handle, anchor_position) -> None:
        self.validate()
        anchor = plant.AddFrame(
            FixedOffsetFrame("clamp_anchor", plant.world_frame(), RigidTransform(anchor_position))
        )
        k, c = self.stiffness, self.damping
        # Torque stiffness zero: the clamp holds the point, the handle may turn (a ball joint).
        plant.AddForceElement(
            LinearBushingRollPitchYaw(anchor, handle, [0, 0, 0], [0, 0, 0], [k, k, k], [c, c, c])
        )

    def add_instruments(self, builder, plant, handle, anchor_position):
        sensor = builder.AddNamedSystem(
            "force_sensor",
            HandleForceSensor(handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(),
                              anchor_position, self.stiffness, self.damping),
        )
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), sensor.get_input_port(1))
        return {"sensor_force": sensor.get_output_port()}

    def summarize(self, time, signals, scenario) -> dict:
        # The force displayed against the one asked for; undefined (null, with the reason beside it)
        # for a run that ends before the force has settled.
        settled = time[-1] >= FORCE_SETTLING_TIME
        summary = {
            "desired_force_N": list(map(float, scenario.desired_force)),
            "force_error_N": (
                metrics.force_error(time, signals["sensor_force"], signals["desired_force"],
                                    after=FORCE_SETTLING_TIME)
                if settled else None
            ),
        }
        if not settled:
            summary["force_error_note"] = (f"the run ends at {time[-1]:g} s, before the force settles at "
                                           f"{FORCE_SETTLING_TIME:g} s; run longer for a force error")
        return summary
