"""The wing-screw task's scene: a wing screw in a threaded hole of a plate, a few turns from
seated; the hand's finger pushes a wing as the arm's wrist turns. The screw's friction torque
is small while it runs down its thread and rises steeply once its head seats. Done when the
screw is tight (and not over-tightened), without the wrist turning past its range.

The screw is a body on a hinge about the hole's axis and a slide along it, coupled by the
thread's pitch (a MuJoCo joint equality), so it sinks as it turns. Its friction torque is the
hinge's dry friction (``frictionloss``), set every physics step from how far it has turned:
:data:`RUNNING_TORQUE` until the head reaches the plate, then rising linearly with the turn
past that (the clamp load builds as it is turned), as steeply as the trial's seat draws.

Numbers and their sources:

- thread M6 coarse, pitch 1.0 mm (ISO 261); the screw starts 2.5-3.5 turns from seated;
- head (DIN 316 style, "American" rounded wings): a 12 mm hub, two wings 50 mm across; each
  wing is modelled as a rounded lobe (an ellipsoid, 20 mm long, 4 mm thick, 26 mm tall) whose
  widest point is :data:`LOBE_HEIGHT` above the head's seat. The paper's finger clears a hub up
  to 16 mm and meets wings that reach 8-32 mm from the axis (docs/paper-hands.md);
- mass 8-12 g (a steel M6 × 20 wing screw weighs about 10 g), drawn ± 20 % around that;
- where the hole is: up to 5 mm off the wrist's axis each way (the issue's placement);
- the wings' start angle: anywhere in a half turn ahead of the finger, 0-180°: the head is
  two-fold symmetric (two wings), so that half turn holds every pose it can be in, and the
  finger may be lowered onto a wing;
- running torque 0.02 N·m: a free-running, lightly oiled M6 thread (the prevailing torque of
  a free-running fastener is a few hundredths of a newton metre); assumed;
- after seating, a stiff seat: the torque reaches :data:`TIGHT_TORQUE` 2-5° past seated (drawn
  per trial) and goes on rising at the same rate, so that it is over-tightened
  (:data:`OVER_TORQUE`) about four times as far past seated, 8.5-21°: assumed (a steel screw
  seating on a plate and a washer; ISO 5393 calls a joint hard when its torque rises from snug
  to the target within 30° of turn, and 0.25 N·m is a small part of an M6's full torque);
- tight: at least :data:`TIGHT_TORQUE` = 0.25 N·m, the low end of finger-tight for M6;
  over-tightened: past :data:`OVER_TORQUE` = 1.0 N·m, more than fingers give a wing screw and
  enough to bend a zinc die-cast wing (assumed);
- the wrist: the paper says the UR5's wrist "cannot rotate more than one full rotation", so
  its angle may span at most :data:`WRIST_SPAN_DEG` = 360° over the trial.

The judge reads the screw's turn (kept by the scene's watch every physics step) and the
flange's path, not the state names.

The ranges every trial draws from (mass, friction, placement, the read-out's noise and the
rest) are the ``[scene]`` table of the task's data file (tasks/data/*.toml); each value drawn is
in the trial's ``values``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from handloom.tasks.scene import HandInfo, Ranges, Scene, TrialRecord, Verdict, draw, scene_ranges

PITCH = 0.001  # m a turn (M6 coarse)
HUB_RADIUS = 0.006
HUB_HEIGHT = 0.030
LOBE = (0.007, 0.003, 0.011)  # m: an ellipsoid's semi-axes, radial, thick, tall
LOBE_CENTRE = 0.024  # m from the axis: the lobes reach 17-31 mm out
LOBE_HEIGHT = 0.016  # m above the head's seat: the wings' widest point
RUNNING_TORQUE = 0.02  # N·m
TIGHT_TORQUE = 0.25  # N·m
OVER_TORQUE = 1.0  # N·m
WRIST_SPAN_DEG = 360.0
# The knitted cover is soft: the contact between wing and finger gives (MuJoCo averages this
# with the hand's stiff 2 ms), so the finger pushes the wing steadily instead of chattering.
CONTACT_SOLREF = [0.02, 1.0]
# The screw's inertia about its axis is about 2e-6 kg·m²; the joint carries more (armature)
# so that its friction constraint is stiff. At 90°/s it stores 0.1 mJ: nothing a finger feels.
ARMATURE = 1e-4  # kg·m²
FRICTION = 0.5  # the wing's steel (or zinc) on the knitted cover: assumed


def torque_at(turned: float, seat: float, stiffness: float) -> float:
    """The torque (N·m) it takes to turn the screw ``turned`` radians from its start, when its
    head seats after ``seat`` radians and the torque then rises ``stiffness`` N·m a radian."""
    return RUNNING_TORQUE + stiffness * max(0.0, turned - seat)


class _Watch:
    """Sets the screw's friction from its turn every step; keeps its largest turn."""

    def __init__(self, seat: float, stiffness: float) -> None:
        self.seat = seat
        self.stiffness = stiffness
        self.dof = -1
        self.qpos = -1
        self.turned = 0.0  # rad, the largest turn (the screw never turns back)
        self.peak_time = 0.0

    def __call__(self, data: mujoco.MjData) -> None:
        model = data.model
        if self.dof < 0:
            joint = model.joint("screw-turn")
            self.dof, self.qpos = int(joint.dofadr[0]), int(joint.qposadr[0])
        turned = float(data.qpos[self.qpos])
        if turned > self.turned:
            self.turned, self.peak_time = turned, float(data.time)
        model.dof_frictionloss[self.dof] = torque_at(turned, self.seat, self.stiffness)


def wrist_angles(flange: np.ndarray) -> np.ndarray:
    """The flange's turn about the vertical (rad, unwrapped) frame by frame: the direction of
    the hand's x axis seen from above."""
    x_axis = Rotation.from_quat(flange[:, [4, 5, 6, 3]]).apply([1.0, 0.0, 0.0])
    return np.unwrap(np.arctan2(x_axis[:, 1], x_axis[:, 0]))


def _add_screw(spec: mujoco.MjSpec, at: tuple[float, float], height: float, ahead: float,
               mass: float, friction: float = FRICTION) -> None:  # fmt: skip
    body = spec.worldbody.add_body(name="screw", pos=[at[0], at[1], height])
    # The finger starts on the hand's -x side, which points to -x in the scene; "ahead" is
    # clockwise from there seen from above (the way it turns to tighten).
    start = math.pi - math.radians(ahead)
    body.quat = [math.cos(start / 2), 0.0, 0.0, math.sin(start / 2)]
    body.mass = mass
    # A 12 mm hub and two wings, roughly: its inertia about the axis from the wings' span.
    axial = mass * (2 * LOBE_CENTRE**2) / 2
    body.inertia = [axial / 2, axial / 2, axial]
    body.ipos, body.iquat = [0, 0, HUB_HEIGHT / 2], [1, 0, 0, 0]
    body.explicitinertial = True
    # The thread bears the screw's weight: without this its slide and the hinge's friction,
    # both soft constraints, give way to each other and it creeps down its thread untouched.
    body.gravcomp = 1.0
    body.add_joint(name="screw-sink", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                   damping=0.5)  # fmt: skip
    # Clockwise from above tightens a right-hand thread: the hinge's positive turn.
    turn = body.add_joint(name="screw-turn", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, -1],
                          damping=2e-3, armature=ARMATURE, frictionloss=RUNNING_TORQUE)  # fmt: skip
    # MuJoCo's dry friction is a soft constraint, softer the lighter the body: near-hard, so
    # that less than the friction torque barely creeps it (under 0.04 rad/s at 80 %).
    turn.solimp_friction = [0.999, 0.999, 0.001, 0.5, 2.0]
    steel = [0.62, 0.64, 0.68, 1]
    body.add_geom(name="screw-hub", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[HUB_RADIUS, HUB_HEIGHT / 2, 0], pos=[0, 0, HUB_HEIGHT / 2],
                  friction=[friction, 0.005, 0.0001], rgba=steel)  # fmt: skip
    body.add_geom(name="screw-shank", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[0.003, 0.008, 0], pos=[0, 0, -0.008], contype=0, conaffinity=0,
                  rgba=steel)  # fmt: skip
    for k, side in enumerate((1.0, -1.0)):
        # The web from the hub to the lobe is drawn only: it is low (the finger stays above it)
        # and what turns the screw is the lobe.
        web = (LOBE_CENTRE - HUB_RADIUS) / 2
        body.add_geom(name=f"screw-web{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[web, LOBE[1] * 0.6, 0.002], pos=[side * (HUB_RADIUS + web), 0, 0.002],
                      contype=0, conaffinity=0, rgba=steel)  # fmt: skip
        body.add_geom(name=f"screw-wing{k}", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
                      size=list(LOBE), pos=[side * LOBE_CENTRE, 0, LOBE_HEIGHT],
                      friction=[friction, 0.005, 0.0001], condim=3, solref=CONTACT_SOLREF,
                      rgba=steel)  # fmt: skip
    # The thread: the screw sinks a pitch a turn (stiff, as the hand's contacts are: 2 ms).
    spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1="screw-sink", name2="screw-turn",
                      data=[0.0, -PITCH / (2 * math.pi)] + [0.0] * 10,
                      solref=[0.002, 1.0])  # fmt: skip


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator,
          ranges: Ranges | None = None) -> Scene:  # fmt: skip
    """The scene for one trial, its random values drawn from ``ranges`` (the machine file's
    ``[scene]`` table; None: the shipped one)."""
    ranges = scene_ranges("wing_screw", ranges)
    turns = draw(rng, ranges, "screw_turns_to_seat")
    mass = draw(rng, ranges, "screw_mass_kg")
    dx, dy = draw(rng, ranges, "screw_dx_m"), draw(rng, ranges, "screw_dy_m")
    ahead = draw(rng, ranges, "wing_ahead_deg")
    friction = draw(rng, ranges, "friction")
    # The seat's stiffness as the turn it takes from seated to tight (TIGHT_TORQUE).
    to_tight = draw(rng, ranges, "seat_tight_after_deg")
    stiffness = (TIGHT_TORQUE - RUNNING_TORQUE) / math.radians(to_tight)
    noise = draw(rng, ranges, "noise_scale")
    seat = 2 * math.pi * turns
    height = turns * PITCH  # the head's seat above the plate
    spec.worldbody.add_geom(
        name="plate", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.06, 0.06, 0.003],
        pos=[0, 0, -0.003], rgba=[0.5, 0.52, 0.55, 1], contype=0, conaffinity=0,
    )  # fmt: skip
    _add_screw(spec, (dx, dy), height, ahead, mass, friction)
    watch = _Watch(seat, stiffness)

    def judge(record: TrialRecord) -> Verdict:
        wrist = np.degrees(wrist_angles(record.flange))
        span = float(wrist.max() - wrist.min())
        if span > WRIST_SPAN_DEG + 1e-6:
            return Verdict(False, f"the wrist turned through {span:.0f}°, past its range "
                                  f"({WRIST_SPAN_DEG:g}°)")  # fmt: skip
        turned = watch.turned / (2 * math.pi)
        if watch.turned < seat:
            return Verdict(False, f"the screw is not seated: turned {turned:.2f} of the "
                                  f"{turns:.2f} turns to its seat")  # fmt: skip
        torque = torque_at(watch.turned, seat, stiffness)
        if torque < TIGHT_TORQUE:
            return Verdict(False, f"seated but loose: {torque:.2f} N·m (tight is "
                                  f"{TIGHT_TORQUE:g} N·m)")  # fmt: skip
        if torque > OVER_TORQUE:
            return Verdict(False, f"over-tightened: {torque:.2f} N·m at {watch.peak_time:.1f} s "
                                  f"(limit {OVER_TORQUE:g} N·m)")  # fmt: skip
        return Verdict(True, f"screwed in {turned:.2f} turns and tight at {torque:.2f} N·m; "
                             f"the wrist spanned {span:.0f}°")  # fmt: skip

    # Waypoints place the point of the wrist's axis level with the sensing points (the hand's
    # y axis is the wrist's), so the wrist turns the finger about the screw's axis.
    anchor = np.array([0.0, float(hand.grasp_point[1]), 0.0])
    return Scene(
        origin=np.array([0.0, 0.0, 0.0]),
        turn=Rotation.identity(),
        object_body="screw",
        judge=judge,
        monitor=watch,
        values={
            "screw_turns_to_seat": turns,
            "screw_mass_kg": mass,
            "screw_dx_m": dx,
            "screw_dy_m": dy,
            "wing_ahead_deg": ahead,
            "friction": friction,
            "seat_tight_after_deg": to_tight,
            "noise_scale": noise,
        },
        anchor=anchor,
    )
