"""An operator's hand that holds the handle through a soft grasp and moves it along a random smooth path, or
along a multisine made for measuring what it feels."""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.tree import SpatialInertia

from hapticsim.diagrams.test_beds.base import TestBedBase
from hapticsim.systems.instruments.hand_grasp import OperatorHandGrasp
from hapticsim.systems.instruments.hand_path import HandPath
from hapticsim.systems.instruments.multisine_path import MultisinePath, multisine_harmonics

# The literature's fingertip grasp (OperatorHand's docstring: Hajian and Howe, 1997): kg, N*s/m, N/m.
LITERATURE_HAND = {"mass": 0.006, "damping": 3.0, "stiffness": 400.0}
HAND_MASS_RADIUS_M = 0.01  # m, the hand's mass is a solid ball this size about the handle point


@dataclass
class HandMultisine:
    """`multisine: {...}` of an OperatorHand: its point follows a periodic multisine rather than the random
    waypoints (systems/instruments/multisine_path.py): components on every multiple of 1 / period_s within
    band_hz, each of the same velocity amplitude, Schroeder's phases, faded in over the first period from
    start_time; the hand's amplitude_m is its largest excursion per axis (segment_time and seed unused).
    A record of whole periods from start_time + period_s on holds each component on one bin of its Fourier
    transform, so an impedance is read there without leakage (diagrams/studies/teleoperation/transparency.py).

    Defaults: period 2 s, components every 0.5 Hz from 0.5 to 10 Hz (20 of them), the band the
    teleoperation experiment compares Z_t over.
    """

    period_s: float = 2.0  # s, the multisine's period (1 / period_s Hz between its components)
    band_hz: list[float] = field(default_factory=lambda: [0.5, 10.0])  # Hz, its lowest and highest component

    def validate(self):
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ValueError(f"OperatorHand.multisine.period_s must be positive (got {self.period_s} s)")
        if len(self.band_hz) != 2 or not all(math.isfinite(f) for f in self.band_hz) \
                or not 0 < self.band_hz[0] <= self.band_hz[1]:
            raise ValueError(f"OperatorHand.multisine.band_hz needs [low, high] with 0 < low <= high Hz "
                             f"(got {self.band_hz})")
        if not multisine_harmonics(self.period_s, self.band_hz):
            raise ValueError(f"OperatorHand.multisine: no multiple of 1 / period_s = {1 / self.period_s:g} Hz "
                             f"lies in band_hz {self.band_hz}")
        return self


@dataclass
class OperatorHand(TestBedBase):
    """An operator's hand holds the handle and moves it along a random smooth path (`!OperatorHand {...}`).

    The grasp is a translational spring-damper (stiffness, damping) between the handle point and the
    hand's point, with no torque stiffness (the handle may turn in the hand). The hand's point starts at
    the handle's initial position and holds still there until start_time; from then on it moves through
    waypoints one every segment_time: waypoint 0 is the start point, the others are drawn uniformly in
    the box start +- amplitude_m (per axis) from numpy's default_rng(seed), and a C2 cubic spline with
    zero velocity at its start joins them (`path(t)`: offset from the start and velocity). The same seed
    gives the same path, whatever duration is simulated (systems/instruments/hand_path.py). The spline
    passes through the waypoints, but between them it swings past the box: by at most
    PATH_OVERSHOOT_BOUND times the amplitude per axis, and over 100 waypoints its largest excursion is
    typically about 1.25 times the amplitude.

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
    force at 0.2 s. seed 0: a fixed path by default. press_offset_m zero: the hand takes hold of the handle
    where it is; `hapticsim experiment z-width` offsets it so that the hand presses the handle into a wall.

    mass (kg, default 0: none): the part of the hand that moves with the handle (the fingers on it), a
    small ball (HAND_MASS_RADIUS_M) welded about the handle point, so that the grasp is the usual
    second-order hand model, mass, damper and spring, between the handle and the hand's point. The arm
    carries the hand's weight: with a mass, the hand's point sits m g / stiffness higher, so that at rest
    the grasp holds that weight and presses with press_offset_m as before.

    The literature hand (`OperatorHand.from_literature()`, LITERATURE_HAND) is the hand the datasheet's
    "with the hand" stiffness assumes, beside the defaults above (kept: the delta experiments and the
    Z-width figures of docs/rendering.md are measured with them). Its figures, and why:
    - Hajian and Howe (1997), "Identification of the mechanical impedance at the human finger tip" (ASME
      J. Biomech. Eng. 119): the index finger's tip, perturbed while pressing with 2 to 20 N, fits a
      mass-damper-spring whose mass stays at a few grams, and whose damping (a few N*s/m) and stiffness
      (hundreds of N/m) rise with the pressing force. Taken for a fingertip pressing with a few newtons:
      mass 0.006 kg, damping 3 N*s/m, stiffness 400 N/m (mid-range values of that fit, as the paper is
      usually quoted; they have not been checked against its tables here).
    - Kuchenbecker, Park and Niemeyer (2003), "Characterizing the human wrist for improved haptic
      interaction" (IMECE): the hand's impedance on a haptic handle rises with grip force, and one subject's
      changes by several times; so a single hand is a choice, and the datasheet names the one it used.
    A lighter damper than the relaxed default's 5 N*s/m: Colgate and Brown's bound 2 b / T, with b mostly
    the hand's damping here, is then about 6000 N/m rather than 10 000 N/m.

    multisine (HandMultisine, default none): the hand's point follows a periodic multisine in place of the
    waypoints, for measuring an impedance at the handle (amplitude_m is then its largest excursion).

    Signals: sensor_force (3, N, base frame) and hand_position (3, m, base frame). Summary:
    max_hand_force_N, the largest hand force per axis once the hand moves.
    """

    stiffness: float = 300.0  # N/m, the grasp (a relaxed hand)
    damping: float = 5.0  # N*s/m, the grasp
    amplitude_m: list[float] = field(default_factory=lambda: [0.03, 0.03, 0.03])  # m, waypoint box half-widths
    segment_time: float = 1.0  # s, time between waypoints
    start_time: float = 0.2  # s, the hand holds still at the start until then
    seed: int = 0  # seeds the waypoints (numpy default_rng)
    # m, base frame: the hand's point sits this far from where the handle starts, so the grasp presses the
    # handle with stiffness * press_offset_m from t = 0 (into a virtual wall, say); zero: the hand takes
    # hold of the handle where it is
    press_offset_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    mass: float = 0.0  # kg, of the hand, carried by the handle point; 0: none
    # the hand's point follows this multisine (HandMultisine; amplitude_m its largest excursion per axis)
    # instead of the random waypoints; none: the waypoints
    multisine: HandMultisine | None = None

    signals = ("sensor_force", "hand_position")

    @classmethod
    def from_literature(cls, **changes) -> "OperatorHand":
        """The literature's fingertip grasp (LITERATURE_HAND, the class docstring), with any field changed."""
        return cls(**{**LITERATURE_HAND, **changes})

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
        if len(self.press_offset_m) != 3 or not all(math.isfinite(a) for a in self.press_offset_m):
            raise ValueError(f"OperatorHand.press_offset_m needs 3 finite values in m (got {self.press_offset_m})")
        if not (self.mass >= 0 and math.isfinite(self.mass)):
            raise ValueError(f"OperatorHand.mass must be a finite mass >= 0 in kg (got {self.mass})")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"OperatorHand.seed must be a whole number >= 0 (got {self.seed})")
        if self.multisine is not None:
            self.multisine.validate()
        return self

    def _hand_path(self) -> HandPath | MultisinePath:
        if self.multisine is not None:
            return MultisinePath(tuple(self.amplitude_m), self.multisine.period_s, tuple(self.multisine.band_hz),
                                 self.start_time)
        return HandPath(self.seed, tuple(self.amplitude_m), self.segment_time, self.start_time)

    def waypoints(self, count: int) -> np.ndarray:
        """The first `count` waypoints (count, 3), m from the start; waypoint 0 is the start itself.

        Drawn in sequence from the seed, so a longer list begins with a shorter one.
        """
        return HandPath(self.seed, tuple(self.amplitude_m), self.segment_time, self.start_time).waypoints(count)

    def path(self, t):
        """(position (..., 3) m relative to the start, velocity (..., 3) m/s) of the hand at time(s) t (s)."""
        return self._hand_path()(t)

    def add_physics(self, plant, handle, anchor_position) -> None:
        self.validate()  # the hand's force is applied through the plant's input
        if self.mass > 0:  # the hand's mass, a small ball welded to the handle point
            body = plant.AddRigidBody("operator_hand_mass", handle.body().model_instance(), SpatialInertia.SolidSphereWithMass(self.mass, HAND_MASS_RADIUS_M))
            plant.WeldFrames(handle.body().body_frame(), body.body_frame(), handle.GetFixedPoseInBodyFrame())

    def _hand_point(self, plant, anchor_position) -> np.ndarray:
        """The hand's point at rest (m, base frame): the anchor, press_offset_m, and m g / k up for the weight."""
        weight = self.mass * np.asarray(plant.gravity_field().gravity_vector(), dtype=float)  # N
        return (np.asarray(anchor_position, dtype=float) + np.asarray(self.press_offset_m, dtype=float)
                - weight / self.stiffness)

    def add_instruments(self, builder, plant, handle, anchor_position):
        grasp = builder.AddNamedSystem(
            "operator_hand",
            OperatorHandGrasp(handle.body().index(), handle.GetFixedPoseInBodyFrame().translation(),
                              self._hand_point(plant, anchor_position),
                              self.stiffness, self.damping, amplitude_m=self.amplitude_m,
                              segment_time=self.segment_time, start_time=self.start_time, seed=self.seed,
                              path=self._hand_path()),
        )
        builder.Connect(plant.get_body_poses_output_port(), grasp.get_input_port(0))
        builder.Connect(plant.get_body_spatial_velocities_output_port(), grasp.get_input_port(1))
        builder.Connect(grasp.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())
        return {"sensor_force": grasp.GetOutputPort("sensor_force"),
                "hand_position": grasp.GetOutputPort("hand_position")}

    def summarize(self, time, signals, scenario) -> dict:
        # What the operator had to apply: the hand's force on the handle, largest per axis once it moves.
        moving = time >= self.start_time
        hand_force = -signals["sensor_force"][moving]
        return {"max_hand_force_N": np.abs(hand_force).max(axis=0).tolist() if hand_force.size else None}
