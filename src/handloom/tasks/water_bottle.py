"""The water-bottle task's scene: a person hands the hand a bottle, full or empty, lying across
its two lower fingers; the hand "weighs" it on them, pours a full one, and drops an empty one
into a bin.

The scene's frame has its origin where the bottle's centre is handed over, z up, x along the
bottle (its neck toward -x), and the bin on the floor toward +x. The bottle is held there by
the person (a weld to the world) until its ``release_s`` (drawn), after the controller's
baseline, and then let go 5 mm above the fingers.

Numbers and their sources:

- the bottle: a 1 L PET water bottle, 80 mm across and about 280 mm long with its cap (1 L
  still-water bottles are 78–85 mm across and 270–300 mm tall). It is modelled as a capsule
  80 × 260 mm (its body, rounded base and shoulder) and a neck 27 mm across (the 28 mm PCO
  finish), 20 mm long;
- mass: an empty 1 L bottle with its cap weighs 25–35 g; a full one holds 0.95–1.0 kg of
  water (filled to the shoulder or the neck), so the draws are
  ``empty_mass_kg`` and ``full_mass_kg``; whether it is full is drawn too, even odds;
- where it is put: ``bottle_dx_m`` along the fingers and ``bottle_dy_m`` across them (a
  person's hand-over, from a fixed place as the paper's objects were), its axis at 36 mm on
  the palm's y axis, the lower fingers spanning 30–50 mm (the machine's ``hold`` waypoint
  puts it there). The bottle's rounded end
  touches a finger at one point, and the fingers' sensing points feel only within 2.7 mm of
  themselves: wider draws put the bottle between them, where no finger feels it
  (docs/tasks.md says more);
- friction 0.5 between PET and the knitted cover (assumed: none is published; PET on nylon is
  0.2–0.4 dry, a knit grips more), and rolling friction :data:`ROLLING`: the cover's 2 mm of
  knit gives under the bottle, so a round bottle lying on a finger does not roll away on the
  slightest slope as it would on bare plastic (it starts rolling at about 3° of slope);
- the bin: a box 0.34 × 0.34 m inside, its walls 0.22 m high (an office waste bin), on the
  floor :data:`DROP_HEIGHT` below the hand-over point.

The judge reads only the bottle's path, not the states' names. A full bottle must have been
tipped neck down at least :data:`POUR_TILT` (degrees below level) while on the hand, never left
the hand (it stays within :data:`HELD` of where it sat in the hand's frame), and be on the hand
at the end. An empty bottle must end at rest inside the bin. A full bottle in the bin, or an
empty one still in the hand, was taken for the other: the hand did not tell them apart. No water
is simulated: pouring is judged by the tilt, and the bottle keeps its mass while it pours.

The ranges every trial draws from (mass, friction, placement, the read-out's noise and the
rest) are the ``[scene]`` table of the task's data file (tasks/data/*.toml); each value drawn is
in the trial's ``values``.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from handloom.tasks.arm_weld import hang_on_weld, start_on_arm
from handloom.tasks.scene import HandInfo, Ranges, Scene, TrialRecord, Verdict, draw, scene_ranges

RADIUS = 0.040  # m, the bottle's body
LENGTH = 0.260  # m, body with its rounded base and shoulder
NECK_RADIUS = 0.0135  # m
NECK_LENGTH = 0.020  # m
ROLLING = 0.002  # m: the knit gives under the bottle, so it does not roll freely
DROP_HEIGHT = 0.45  # m, from the hand-over point down to the floor
BIN_CENTRE = (0.45, -0.08)  # m, in the scene's frame (x, y)
BIN_INSIDE = 0.34  # m, square
BIN_WALL = 0.22  # m, high
BIN_THICKNESS = 0.01  # m
POUR_TILT = 30.0  # degrees below level, the neck down
HELD = 0.010  # m: a kept bottle may shift this much in the hand (it rolls a little on the knit)


def _bin(spec: mujoco.MjSpec, floor: float) -> None:
    cx, cy = BIN_CENTRE
    half, t, h = BIN_INSIDE / 2, BIN_THICKNESS / 2, BIN_WALL / 2
    box = mujoco.mjtGeom.mjGEOM_BOX
    grey = [0.35, 0.4, 0.45, 1]
    body = spec.worldbody.add_body(name="bin", pos=[cx, cy, floor])
    body.add_geom(name="bin-floor", type=box, size=[half + 2 * t, half + 2 * t, t],
                  pos=[0, 0, t], rgba=grey)  # fmt: skip
    for k, (dx, dy) in enumerate(((1, 0), (-1, 0), (0, 1), (0, -1))):
        size = [t, half + 2 * t, h] if dx else [half + 2 * t, t, h]
        body.add_geom(name=f"bin-wall{k}", type=box, size=size,
                      pos=[dx * (half + t), dy * (half + t), h], rgba=grey)  # fmt: skip


def _bottle(spec: mujoco.MjSpec, at: list[float], mass: float, full: bool, friction: float
            ) -> None:  # fmt: skip
    body = spec.worldbody.add_body(name="bottle", pos=at)
    # Its own z along the scene's x, the neck toward -x.
    x, y, z, w = Rotation.from_euler("y", -90, degrees=True).as_quat()
    body.quat = [w, x, y, z]
    body.mass = mass
    half = LENGTH / 2
    along = mass * (3 * RADIUS**2 + LENGTH**2) / 12
    body.inertia = [along, along, mass * RADIUS**2 / 2]
    body.ipos, body.iquat = [0, 0, 0], [1, 0, 0, 0]
    body.explicitinertial = True
    body.add_freejoint()
    clear = [0.75, 0.85, 0.95, 0.6] if not full else [0.3, 0.55, 0.9, 0.8]
    body.add_geom(
        name="bottle", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[RADIUS, half - RADIUS, 0],
        friction=[friction, 0.005, ROLLING], condim=6, rgba=clear,
    )  # fmt: skip
    body.add_geom(
        name="bottle-neck", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[NECK_RADIUS, NECK_LENGTH / 2, 0], pos=[0, 0, half + NECK_LENGTH / 2 - 0.004],
        friction=[friction, 0.005, 0.0005], rgba=[0.9, 0.9, 0.95, 1],
    )  # fmt: skip
    body.add_site(name="bottle-neck", pos=[0, 0, half + NECK_LENGTH])
    # The person's hold until the release: a weld to the world at the hand-over pose.
    # Stiff (4 ms), so that a full bottle does not sag onto the fingers before it is let go.
    # Its data: the anchor at the body's origin and a zero relative pose, which MuJoCo replaces
    # by the pose at the start (the spec's default places the anchor 1 m off).
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name="handover", name1="bottle",
                      objtype=mujoco.mjtObj.mjOBJ_BODY, solref=[0.004, 1.0],
                      data=[0.0] * 10 + [1.0, 0.0])  # fmt: skip


class _Person:
    """Puts the hand where the arm holds it at the start, and lets go of the bottle at the
    release time."""

    def __init__(self, release: float) -> None:
        self.release = release
        self.let_go = False
        self.started = False

    def __call__(self, data: mujoco.MjData) -> None:
        if not self.started:
            start_on_arm(data)  # the free flange starts where the runner put the arm, at rest
            self.started = True
        if not self.let_go and data.time >= self.release:
            data.eq_active[data.model.equality("handover").id] = 0
            self.let_go = True


def _neck_down_deg(poses: np.ndarray) -> np.ndarray:
    """Per frame, how far the bottle's neck points below level (degrees; negative: above)."""
    turn = Rotation.from_quat(poses[:, [4, 5, 6, 3]])
    axis = turn.apply(np.array([0.0, 0.0, 1.0]))  # toward the neck
    result: np.ndarray = np.degrees(np.arcsin(np.clip(-axis[:, 2], -1.0, 1.0)))
    return result


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator,
          ranges: Ranges | None = None) -> Scene:  # fmt: skip
    """The scene for one trial, its random values drawn from ``ranges`` (the machine file's
    ``[scene]`` table; None: the shipped one)."""
    ranges = scene_ranges("water_bottle", ranges)
    full = bool(rng.random() < 0.5)
    mass = draw(rng, ranges, "full_mass_kg" if full else "empty_mass_kg")
    dx = draw(rng, ranges, "bottle_dx_m")
    dy = draw(rng, ranges, "bottle_dy_m")
    release = draw(rng, ranges, "release_s")
    friction = draw(rng, ranges, "friction")
    noise = draw(rng, ranges, "noise_scale")
    floor = -DROP_HEIGHT
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
        pos=[0, 0, floor], rgba=[0.55, 0.5, 0.45, 1],
    )  # fmt: skip
    hang_on_weld(spec)
    _bin(spec, floor)
    _bottle(spec, [dx, dy, 0.0], mass, full, friction)
    person = _Person(release)

    def judge(record: TrialRecord) -> Verdict:
        poses = record.object_pose
        after = record.times >= release + 0.5
        if not after.any():
            return Verdict(False, "the trial ended before the bottle was let go")
        end = poses[-1, :3]
        cx, cy = BIN_CENTRE
        in_bin = (
            abs(end[0] - cx) < BIN_INSIDE / 2
            and abs(end[1] - cy) < BIN_INSIDE / 2
            and end[2] < floor + BIN_WALL
        )
        # Where the bottle sits in the flange's frame, from when it has settled on the fingers.
        flange = record.flange[after]
        turn = Rotation.from_quat(flange[:, [4, 5, 6, 3]])
        held = turn.inv().apply(poses[after, :3] - flange[:, :3])
        moved = np.linalg.norm(held - held[0], axis=1)
        on_hand = moved <= HELD
        kept = bool(on_hand.all())
        if not full:
            if in_bin:
                return Verdict(True, f"the empty bottle ({mass * 1000:.0f} g) is in the bin")
            if kept:
                return Verdict(False, f"the empty bottle ({mass * 1000:.0f} g) was kept in the "
                                      "hand, taken for full")  # fmt: skip
            return Verdict(False, f"the empty bottle fell outside the bin, at "
                                  f"({end[0]:.2f}, {end[1]:.2f}, {end[2]:.2f}) m")  # fmt: skip
        if in_bin:
            return Verdict(False, f"the full bottle ({mass * 1000:.0f} g) was thrown in the bin, "
                                  "taken for empty")  # fmt: skip
        if not kept:
            lost = float(record.times[after][int(np.argmax(~on_hand))])
            return Verdict(False, f"the full bottle left the hand at {lost:.1f} s (moved "
                                  f"{moved.max() * 1000:.0f} mm in it)")  # fmt: skip
        tilt = float(_neck_down_deg(poses[after]).max())
        if tilt < POUR_TILT:
            return Verdict(False, f"the full bottle was tipped only {tilt:.0f}° neck down "
                                  f"(pouring needs {POUR_TILT:g}°)")  # fmt: skip
        return Verdict(True, f"the full bottle ({mass * 1000:.0f} g) was poured, tipped "
                             f"{tilt:.0f}° neck down, and kept")  # fmt: skip

    return Scene(
        origin=np.zeros(3),
        turn=Rotation.identity(),
        object_body="bottle",
        judge=judge,
        monitor=person,
        values={
            "full": float(full),
            "bottle_mass_kg": mass,
            "bottle_dx_m": dx,
            "bottle_dy_m": dy,
            "release_s": release,
            "friction": friction,
            "noise_scale": noise,
        },
    )
