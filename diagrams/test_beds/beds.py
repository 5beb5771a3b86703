"""Test beds that hold the simulated handle: nothing (a free handle), a clamp through a force sensor, a
linear stage that drags the handle through a universal joint and a force sensor, or an operator's hand
that holds the handle through a soft grasp and moves it along a random smooth path.

A test bed is part of the simulated plant (it is physics) and adds an analysis output: what a real
test bed's instrument would read. The controller never sees it.
"""

import functools
import math
from dataclasses import dataclass, field
from typing import Union

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Frame,
    LinearBushingRollPitchYaw,
    PrismaticJoint,
    SpatialInertia,
)
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort, ValueProducer
from scipy.interpolate import CubicSpline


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

    The default stiffness is fitted: with the handle's effective mass it sets the resonance that
    limits the measured force bandwidth, and 3e4 N/m puts the default device's y bandwidth near the
    paper's 70 Hz (Fig. 7); the paper does not give its fixture's stiffness.
    """

    stiffness: float = 3.0e4  # N/m
    damping: float = 60.0  # N*s/m

    def validate(self):
        if not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(
                f"ForceClamp needs stiffness > 0 and damping >= 0 (got {self.stiffness}, {self.damping})"
            )
        return self


STAGE_MASS = 10.0  # kg, the stage carriage (its drive carries it; the handle only feels the sensor)
STAGE_DRIVE_BANDWIDTH_HZ = 50.0  # Hz, the stage's position loop (critically damped), on top of feedforward


@dataclass
class LinearStage:
    """A linear stage drags the handle along world x (`!LinearStage {...}`), Fig. 9 of the five-link paper.

    The stage is a carriage on a prismatic joint along world x through the handle's initial position.
    It rests until start_time, accelerates at `acceleration` until it reaches `cruise_speed`, then
    cruises (`direction` +1 moves it toward +x, -1 toward -x). A real stage's servo cannot step its
    acceleration: it ramps linearly from 0 to `acceleration` over `jerk_time` at the start of the
    phase and back to 0 over `jerk_time` at its end, the speed rising at `acceleration` in between, so
    the phase lasts cruise_speed / acceleration + jerk_time (`acceleration_end()`) and covers
    cruise_speed times half that. `jerk_time` = 0 is the ideal printed profile: its steps ring the
    sensor coupling (the force overshoots its level by about 50 % at the start); 20 ms is about two
    periods of the coupling's mode and leaves 5 %. `profile(t)` gives x, v, a.

    The handle is joined to the carriage through a universal joint and a force sensor, modelled like
    ForceClamp's sensor: a translational spring-damper (stiffness, damping) from a point of the
    carriage (the anchor, at the handle's initial position when the stage is at 0) to the handle, with
    no torque stiffness (the handle may turn). The sensor reads the force the handle exerts on it,
    k (p_handle - p_anchor) + c (v_handle - v_anchor), in the base frame. The stiffness is five times
    the clamp's: a sensor on a universal joint on a stage carriage is stiff, and at 2e4 N/m the
    coupling's own mode (about 40 Hz with the handle's 0.3 kg) overshot every edge of the force by
    about 13 %; at 1e5 N/m the mode is near 90 Hz and the explicit 1 ms step still integrates it stably
    (k h^2 / m = 0.43 for the handle's lightest direction, 0.23 kg at the scenario's start).

    The carriage (STAGE_MASS) is driven by a force on it: feedforward of the profile's acceleration
    plus a stiff position loop (STAGE_DRIVE_BANDWIDTH_HZ, critically damped). It follows the profile
    within micrometres whatever the handle pulls, so its own mass never loads the device. (Drake's
    implicit PD on a joint actuator would be the other way, but an actuator on the stage would join
    the plant's actuation input, which the station's amplifier drives for the device's motors alone.)

    Defaults and why. The paper prints 5 m/s^2 up to 5 m/s; 5 m/s takes 2.5 m to reach, while the
    default device's workspace is about 57 cm wide in x. The built-in scenario starts the handle at
    theta1 = +0.35 rad (x = -0.21 m) and drags it toward +x at the paper's 5 m/s^2 up to
    cruise_speed = 0.5 m/s: reached after 0.12 s and 3 cm, it leaves 0.1 s for the transient and then a
    0.5 s constant-speed tail from x = -0.125 m to its mirror point +0.125 m. A tail symmetric about
    x = 0 matters: the x parts of the handle's gravity load (when gravity is not compensated) and of
    the device's velocity-product dynamics are odd in x and cancel in its mean, leaving the friction
    the paper puts the tail down to. (1 m/s would leave no symmetric tail in the workspace.)
    """

    acceleration: float = 5.0  # m/s^2, during the acceleration phase (the paper's)
    cruise_speed: float = 0.5  # m/s, constant speed after the acceleration phase (the paper's 5 m/s cannot fit)
    start_time: float = 0.1  # s, the stage rests until then
    jerk_time: float = 0.02  # s, ramp of the acceleration at each end of the phase (0: a step)
    direction: int = 1  # +1: the stage moves toward +x; -1: toward -x
    stiffness: float = 1.0e5  # N/m, force sensor plus universal joint (stiffer than the clamp, see above)
    damping: float = 60.0  # N*s/m, as ForceClamp's

    def validate(self):
        if not (self.stiffness > 0 and self.damping >= 0):
            raise ValueError(
                f"LinearStage needs stiffness > 0 and damping >= 0 (got {self.stiffness}, {self.damping})"
            )
        if not (self.acceleration > 0 and math.isfinite(self.acceleration)):
            raise ValueError(f"LinearStage.acceleration must be positive (got {self.acceleration} m/s^2)")
        if not (self.cruise_speed > 0 and math.isfinite(self.cruise_speed)):
            raise ValueError(f"LinearStage.cruise_speed must be positive (got {self.cruise_speed} m/s)")
        if not (self.start_time >= 0 and math.isfinite(self.start_time)):
            raise ValueError(f"LinearStage.start_time must not be negative (got {self.start_time} s)")
        if not 0 <= self.jerk_time <= self.cruise_speed / self.acceleration:
            raise ValueError(
                f"LinearStage.jerk_time must lie in [0, cruise_speed / acceleration = "
                f"{self.cruise_speed / self.acceleration:g}] s (got {self.jerk_time})"
            )
        if self.direction not in (1, -1):
            raise ValueError(f"LinearStage.direction must be +1 or -1 (got {self.direction})")
        return self

    def acceleration_end(self) -> float:
        """When the acceleration phase ends and the cruise begins (s)."""
        return self.start_time + self.cruise_speed / self.acceleration + self.jerk_time

    def profile(self, t):
        """(x, v, a) of the stage at time(s) t: m, m/s, m/s^2 along world x from its start position."""
        t = np.asarray(t, dtype=float)
        A, T = self.acceleration, self.jerk_time
        t0, t1 = self.start_time, self.acceleration_end()
        x, v, a = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
        x0 = v0 = 0.0
        # Piecewise-linear acceleration, integrated exactly segment by segment.
        for begin, end, a_begin, a_end in ((t0, t0 + T, 0.0, A), (t0 + T, t1 - T, A, A), (t1 - T, t1, A, 0.0)):
            length = end - begin
            if length <= 0:
                continue
            slope = (a_end - a_begin) / length
            inside = (t > begin) & (t <= end)
            tau = t[inside] - begin
            a[inside] = a_begin + slope * tau
            v[inside] = v0 + a_begin * tau + slope * tau**2 / 2
            x[inside] = x0 + v0 * tau + a_begin * tau**2 / 2 + slope * tau**3 / 6
            x0, v0 = x0 + v0 * length + a_begin * length**2 / 2 + slope * length**3 / 6, v0 + (a_begin + a_end) / 2 * length
        after = t > t1
        v[after] = v0
        x[after] = x0 + v0 * (t[after] - t1)
        s = float(self.direction)
        return s * x, s * v, s * a


PATH_BASE_SEGMENTS = 64  # the hand's path is built over 64 * 2^k segments, as many as the time asked needs
# Segments built beyond the last one asked for: a waypoint's influence on the spline decays by a factor
# 2 - sqrt(3) = 0.27 per segment, so after 40 the far end's clamp moves the path by less than 1e-22 of
# its amplitude, and every build agrees with every longer one to rounding.
PATH_MARGIN_SEGMENTS = 40
# Largest excursion of the path over the largest waypoint, per axis: the max-norm of clamped cubic
# spline interpolation at equally spaced knots (1.549, its Lebesgue constant) bounds it.
PATH_OVERSHOOT_BOUND = 1.55


@dataclass
class OperatorHand:
    """An operator's hand holds the handle and moves it along a random smooth path (`!OperatorHand {...}`).

    The grasp is a translational spring-damper (stiffness, damping) between the handle point and the
    hand's point, with no torque stiffness (the handle may turn in the hand). The hand's point starts at
    the handle's initial position and holds still there until start_time; from then on it moves through
    waypoints one every segment_time: waypoint 0 is the start point, the others are drawn uniformly in
    the box start +- amplitude_m (per axis) from numpy's default_rng(seed), and a C2 cubic spline with
    zero velocity at its start joins them (`path(t)`: offset from the start and velocity). The same seed
    gives the same path, whatever duration is simulated. The spline passes through the waypoints, but
    between them it swings past the box: by at most PATH_OVERSHOOT_BOUND times the amplitude per axis,
    and over 100 waypoints its largest excursion is typically about 1.25 times the amplitude.

    The hand's force on the handle is F = -k (p - p_start - x_hand(t)) - c (v - v_hand(t)), applied at
    the handle point. The instrument reads what a force sensor in the hand would: the force the handle
    exerts on the hand, -F = k (p - p_hand) + c (v - v_hand), in the base frame (ForceClamp's sensor's
    convention, with the hand's point for its anchor): holding a device that sags it reads the device's
    weight at the handle, pointing down. It also gives the hand's point, start + x_hand(t).

    Defaults and why. stiffness 300 N/m: a relaxed human grasp, soft next to the clamp's 3e4 N/m; the
    handle lags the hand by force / k (3 N of the device's inertia or uncompensated weight shows as
    1 cm), and with the handle's effective mass (0.2 to 0.3 kg for the five-link device, about 0.65 kg
    for the delta along x) the grasp resonates at 3 to 6 Hz, above the path's content. damping
    5 N*s/m: a lightly damped grasp (damping ratio about 0.2 to 0.3 for those masses). Both are integrated
    stably by the explicit 1 ms step (k h^2 / m and c h / m are far below 1). amplitude_m 3 cm per
    axis: a small exploratory motion, inside what both devices reach from their home positions, the
    overshoot above included. segment_time 1 s: a slow movement (about 5 cm/s on average, 0.1 m/s at
    most), whose frequencies (below 1 Hz) stay well under the grasp's resonance, so the handle follows
    quasi-statically. start_time 0.2 s: the hand holds still while the run's initial transients (the
    controller's filters, a step of desired force) pass, as the force-display scenarios start their
    force at 0.2 s. seed 0: a fixed path by default.
    """

    stiffness: float = 300.0  # N/m, the grasp (a relaxed hand)
    damping: float = 5.0  # N*s/m, the grasp
    amplitude_m: list[float] = field(default_factory=lambda: [0.03, 0.03, 0.03])  # m, waypoint box half-widths
    segment_time: float = 1.0  # s, time between waypoints
    start_time: float = 0.2  # s, the hand holds still at the start until then
    seed: int = 0  # seeds the waypoints (numpy default_rng)

    def validate(self):
        if not (self.stiffness > 0 and self.damping >= 0 and math.isfinite(self.stiffness)
                and math.isfinite(self.damping)):
            raise ValueError(
                f"OperatorHand needs stiffness > 0 and damping >= 0 (got {self.stiffness}, {self.damping})"
            )
        if len(self.amplitude_m) != 3 or not all(math.isfinite(a) and a >= 0 for a in self.amplitude_m):
            raise ValueError(f"OperatorHand.amplitude_m needs 3 values >= 0 in m (got {self.amplitude_m})")
        if not (self.segment_time > 0 and math.isfinite(self.segment_time)):
            raise ValueError(f"OperatorHand.segment_time must be positive (got {self.segment_time} s)")
        if not (self.start_time >= 0 and math.isfinite(self.start_time)):
            raise ValueError(f"OperatorHand.start_time must not be negative (got {self.start_time} s)")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"OperatorHand.seed must be a whole number >= 0 (got {self.seed})")
        return self

    def waypoints(self, count: int) -> np.ndarray:
        """The first `count` waypoints (count, 3), m from the start; waypoint 0 is the start itself.

        Drawn in sequence from the seed, so a longer list begins with a shorter one.
        """
        return _hand_waypoints(self.seed, tuple(map(float, self.amplitude_m)), int(count))[:count].copy()

    def path(self, t):
        """(position (..., 3) m relative to the start, velocity (..., 3) m/s) of the hand at time(s) t (s)."""
        t = np.asarray(t, dtype=float)
        tau = np.maximum(t - self.start_time, 0.0) / self.segment_time  # in segments; 0 until start_time
        needed = math.ceil(float(tau.max(initial=0.0))) + PATH_MARGIN_SEGMENTS
        segments = PATH_BASE_SEGMENTS * 2 ** max(0, math.ceil(math.log2(needed / PATH_BASE_SEGMENTS)))
        c = _hand_spline(self.seed, tuple(map(float, self.amplitude_m)), segments).c  # (4, segments, 3)
        # The spline's cubic pieces, evaluated directly (a scalar call runs once per plant step).
        k = np.minimum(tau.astype(int), segments - 1)
        d = (tau - k)[..., None]
        a3, a2, a1, a0 = c[0, k], c[1, k], c[2, k], c[3, k]
        position = ((a3 * d + a2) * d + a1) * d + a0
        velocity = ((3 * a3 * d + 2 * a2) * d + a1) / self.segment_time
        return position, velocity


@functools.lru_cache(maxsize=16)
def _hand_waypoints(seed: int, amplitude: tuple, count: int) -> np.ndarray:
    offsets = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(max(count - 1, 0), 3)) * np.asarray(amplitude)
    return np.vstack([np.zeros((1, 3)), offsets])


@functools.lru_cache(maxsize=16)
def _hand_spline(seed: int, amplitude: tuple, segments: int) -> CubicSpline:
    """The hand's path in units of segments: waypoint k at tau = k, zero velocity at both ends."""
    points = _hand_waypoints(seed, amplitude, segments + 1)
    return CubicSpline(np.arange(segments + 1, dtype=float), points, axis=0, bc_type="clamped")


TestBed = Union[Free, ForceClamp, LinearStage, OperatorHand]

# The test beds whose sensor logs `sensor_force` (they need a plant: the SimulatedDevice backend).
SENSOR_TEST_BEDS = (ForceClamp, LinearStage, OperatorHand)


class HandleForceSensor(LeafSystem):
    """The reading of a test bed's force sensor (the clamp's, or the linear stage's).

    .. pydrake_system::

        name: HandleForceSensor
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - force

    force (3, N, base frame): the force the handle exerts on the sensor,
    k (p_handle - p_anchor) + c (v_handle - v_anchor), which is exactly the negative of what the
    plant's bushing applies to the handle. The anchor is fixed in the world (a clamp) or a point of a
    moving body (the linear stage's carriage).

    Args:
        body_index: index of the body carrying the handle.
        p_BH: handle point in that body's frame (m).
        p0: the anchor: in the base frame (m) if anchor_body_index is None, else in that body's frame.
        stiffness (N/m), damping (N*s/m): the sensor's.
        anchor_body_index: the body the anchor moves with, or None for an anchor fixed in the world.
    """

    def __init__(self, body_index, p_BH, p0, stiffness, damping, anchor_body_index=None):
        super().__init__()
        self._body = int(body_index)
        self._p_BH = np.asarray(p_BH, dtype=float)
        self._p0 = np.asarray(p0, dtype=float)
        self._anchor_body = None if anchor_body_index is None else int(anchor_body_index)
        self._k, self._c = float(stiffness), float(damping)
        self._poses = self.DeclareAbstractInputPort("body_poses", Value[list[RigidTransform]]([]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value[list[SpatialVelocity]]([])
        )
        self.DeclareVectorOutputPort("force", 3, self._calc)

    @staticmethod
    def _point(poses, velocities, body, p_B):
        X_WB, V_WB = poses[body], velocities[body]
        p_B_W = X_WB.rotation().multiply(p_B)
        return X_WB.translation() + p_B_W, V_WB.translational() + np.cross(V_WB.rotational(), p_B_W)

    def _calc(self, context, output):
        poses, velocities = self._poses.Eval(context), self._velocities.Eval(context)
        p, v = self._point(poses, velocities, self._body, self._p_BH)
        if self._anchor_body is None:
            p_anchor, v_anchor = self._p0, 0.0
        else:
            p_anchor, v_anchor = self._point(poses, velocities, self._anchor_body, self._p0)
        output.SetFromVector(self._k * (p - p_anchor) + self._c * (v - v_anchor))


class StageDrive(LeafSystem):
    """The linear stage's drive: the force on its carriage that makes it follow its profile.

    .. pydrake_system::

        name: StageDrive
        input_ports:
        - stage_state
        output_ports:
        - spatial_forces

    stage_state: [x (m), v (m/s)] of the stage's prismatic joint. spatial_forces: one
    ExternallyAppliedSpatialForce on the carriage along world x,
    F = m a_ff + m w^2 (x_ref - x) + 2 m w (v_ref - v), with a_ff the mean profile acceleration over
    the coming plant step (so that a free carriage's velocity lands on the profile at the next sample)
    and w = 2 pi bandwidth_hz. The force is applied explicitly by the discrete plant: the loop is kept
    well inside what a step h integrates (w h ~ 0.3 at 50 Hz and 1 ms).

    Args:
        stage: the LinearStage (its profile).
        body_index: the carriage's body index.
        mass: the carriage's mass (kg).
        time_step: the plant's step (s).
        bandwidth_hz: the position loop's bandwidth (Hz).
    """

    def __init__(self, stage: LinearStage, body_index, mass, time_step, bandwidth_hz=STAGE_DRIVE_BANDWIDTH_HZ):
        super().__init__()
        self._stage = stage
        self._body = body_index
        self._m, self._h = float(mass), float(time_step)
        w = 2 * math.pi * bandwidth_hz
        self._kp, self._kd = self._m * w**2, 2 * self._m * w
        self._state = self.DeclareVectorInputPort("stage_state", 2)
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: Value[list[ExternallyAppliedSpatialForce]]([]), self._calc
        )

    def _calc(self, context, output):
        t = context.get_time()
        x, v = self._state.Eval(context)
        (x_ref, x_next), (v_ref, v_next), _ = self._stage.profile([t, t + self._h])
        a_ff = (v_next - v_ref) / self._h
        force = self._m * a_ff + self._kp * (x_ref - x) + self._kd * (v_ref - v)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._body
        applied.p_BoBq_B = np.zeros(3)
        applied.F_Bq_W = SpatialForce(np.zeros(3), np.array([force, 0.0, 0.0]))
        output.set_value([applied])


class OperatorHandGrasp(LeafSystem):
    """The operator's hand: its grasp's force on the handle, and what a sensor in the hand reads.

    .. pydrake_system::

        name: OperatorHandGrasp
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - spatial_forces
        - sensor_force
        - hand_position

    spatial_forces: one ExternallyAppliedSpatialForce on the handle's body at the handle point,
    F = -k (p - p_hand) - c (v - v_hand), with p_hand = p_start + x_hand(t) and v_hand the hand's path
    (OperatorHand.path). The plant applies it explicitly over its step (k h^2 / m << 1 for a grasp).
    sensor_force (3, N, base frame): -F, the force the handle exerts on the hand. hand_position (3, m,
    base frame): p_hand.

    Args:
        hand: the OperatorHand (grasp and path).
        body_index: index of the body carrying the handle.
        p_BH: handle point in that body's frame (m).
        p_start: the hand's start point, the handle's initial position (m, base frame).
    """

    def __init__(self, hand: OperatorHand, body_index, p_BH, p_start):
        super().__init__()
        self._hand = hand
        self._body_index = body_index  # a BodyIndex, as ExternallyAppliedSpatialForce takes it
        self._body = int(body_index)
        self._p_BH = np.asarray(p_BH, dtype=float)
        self._p_start = np.asarray(p_start, dtype=float)
        self._k, self._c = float(hand.stiffness), float(hand.damping)
        self._path_at = (None, None)  # (t, path(t)): the outputs of one instant share it
        self._poses = self.DeclareAbstractInputPort("body_poses", Value[list[RigidTransform]]([]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value[list[SpatialVelocity]]([])
        )
        # F, once per instant for both outputs that need it.
        self._force = self.DeclareCacheEntry(
            "hand_force", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(3)), calc=self._calc_hand_force),
            prerequisites_of_calc={self.time_ticket(), self.all_input_ports_ticket()},
        )
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: Value[list[ExternallyAppliedSpatialForce]]([]), self._calc_spatial_forces,
            prerequisites_of_calc={self._force.ticket()},
        )
        self.DeclareVectorOutputPort("sensor_force", 3, self._calc_sensor_force,
                                     prerequisites_of_calc={self._force.ticket()})
        self.DeclareVectorOutputPort("hand_position", 3, self._calc_hand_position,
                                     prerequisites_of_calc={self.time_ticket()})

    def _path(self, t: float):
        # A function of time alone, so remembering the last instant's is exact.
        if self._path_at[0] != t:
            self._path_at = (t, self._hand.path(t))
        return self._path_at[1]

    def _calc_hand_force(self, context, value):
        """F (N, base frame): the hand's force on the handle."""
        X_WB, V_WB = self._poses.Eval(context)[self._body], self._velocities.Eval(context)[self._body]
        r = X_WB.rotation().multiply(self._p_BH)  # body origin to handle point, base frame
        w = V_WB.rotational()
        # v = v_Bo + w x r, written out: np.cross costs more than the rest of the step's work here.
        p = X_WB.translation() + r
        v = V_WB.translational() + np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                                             w[0] * r[1] - w[1] * r[0]])
        x_hand, v_hand = self._path(context.get_time())
        value.set_value(-self._k * (p - self._p_start - x_hand) - self._c * (v - v_hand))

    def hand_force(self, context) -> np.ndarray:
        """F (N, base frame): the hand's force on the handle."""
        return self._force.Eval(context)

    def _calc_spatial_forces(self, context, output):
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._body_index
        applied.p_BoBq_B = self._p_BH
        applied.F_Bq_W = SpatialForce(np.zeros(3), self.hand_force(context))
        output.set_value([applied])

    def _calc_sensor_force(self, context, output):
        output.SetFromVector(-self.hand_force(context))

    def _calc_hand_position(self, context, output):
        output.SetFromVector(self._p_start + self._path(context.get_time())[0])


STAGE_MODEL = "linear_stage"  # model instance of the stage
STAGE_BODY = "stage_carriage"
STAGE_JOINT = "stage_x"  # prismatic, along world x; its position is the stage's travel from its start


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
    if isinstance(test_bed, LinearStage):
        test_bed.validate()
        instance = plant.AddModelInstance(STAGE_MODEL)
        side = 0.1  # m, a cube of the carriage's mass (its inertia only matters to its own drive)
        carriage = plant.AddRigidBody(
            STAGE_BODY, instance, SpatialInertia.SolidBoxWithMass(STAGE_MASS, side, side, side)
        )
        rail = plant.AddFrame(FixedOffsetFrame("stage_rail", plant.world_frame(), RigidTransform(p0)))
        plant.AddJoint(PrismaticJoint(STAGE_JOINT, rail, carriage.body_frame(), [1.0, 0.0, 0.0]))
        k, c = test_bed.stiffness, test_bed.damping
        # Torque stiffness zero: the universal joint lets the handle turn; the sensor holds the point.
        plant.AddForceElement(
            LinearBushingRollPitchYaw(carriage.body_frame(), handle, [0, 0, 0], [0, 0, 0], [k, k, k], [c, c, c])
        )
        return carriage.body_frame()
    if isinstance(test_bed, OperatorHand):
        test_bed.validate()  # no bodies: the hand's force is applied through the plant's input
        return None
    raise TypeError(f"unknown test bed {type(test_bed).__name__}")


def add_test_bed_instruments(
    builder: DiagramBuilder, plant: MultibodyPlant, test_bed: TestBed, handle: Frame, p0
) -> dict[str, OutputPort]:
    """After Finalize: the test bed's instruments (and drives), as named analysis outputs.

    ForceClamp: sensor_force (3, N). LinearStage: sensor_force (3, N) and stage_state
    ([x (m), v (m/s)] of the stage's travel from its start); its drive takes the plant's applied
    spatial force input. OperatorHand: sensor_force (3, N) and hand_position (3, m); its grasp takes
    the plant's applied spatial force input.
    """
    if isinstance(test_bed, ForceClamp):
        sensor = builder.AddNamedSystem(
            "force_sensor",
            HandleForceSensor(handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(), p0,
                              test_bed.stiffness, test_bed.damping),
        )
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), sensor.get_input_port(1))
        return {"sensor_force": sensor.get_output_port()}
    if isinstance(test_bed, LinearStage):
        instance = plant.GetModelInstanceByName(STAGE_MODEL)
        carriage = plant.GetBodyByName(STAGE_BODY, instance)
        sensor = builder.AddNamedSystem(
            "force_sensor",
            HandleForceSensor(handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(), np.zeros(3),
                              test_bed.stiffness, test_bed.damping, anchor_body_index=carriage.index()),
        )
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), sensor.get_input_port(1))
        drive = builder.AddNamedSystem(
            "stage_drive", StageDrive(test_bed, carriage.index(), STAGE_MASS, plant.time_step())
        )
        stage_state = plant.get_state_output_port(instance)
        builder.Connect(stage_state, drive.get_input_port())
        builder.Connect(drive.get_output_port(), plant.get_applied_spatial_force_input_port())
        return {"sensor_force": sensor.get_output_port(), "stage_state": stage_state}
    if isinstance(test_bed, OperatorHand):
        grasp = builder.AddNamedSystem(
            "operator_hand",
            OperatorHandGrasp(test_bed, handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(), p0),
        )
        builder.Connect(plant.get_body_poses_output_port(), grasp.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), grasp.get_input_port(1))
        builder.Connect(grasp.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())
        return {"sensor_force": grasp.GetOutputPort("sensor_force"),
                "hand_position": grasp.GetOutputPort("hand_position")}
    return {}
