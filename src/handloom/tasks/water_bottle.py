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
  person's hand-over, ±5 mm each way as issue 24 asks) about the place the machine's ``hold``
  waypoint chooses, the bottle's axis 37.8 mm along the palm's y axis, where the lower fingers
  span 30–50 mm. The bottle's rounded end touches a finger at one point, and nothing but friction
  holds it across the finger: laid near a finger's edge it rolls off (docs/tasks.md says
  more);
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

from dataclasses import dataclass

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
# The person: looks every CHECK_EVERY physics steps; takes a poured full bottle back once it
# has been level (within TAKE_LEVEL_DEG), still (under STILL m/s) and within TAKE_NEAR of where it
# was handed over for TAKE_STILL_S, and puts it ASIDE; counts the first bottle gone once it is
# below GONE_BELOW (dropped toward the bin); hands the second over once the hand has been empty,
# still and within HOME_NEAR of where it started for SECOND_WAIT s (the baseline's time again).
CHECK_EVERY = 10
TAKE_LEVEL_DEG = 8.0
STILL = 0.01  # m/s
TAKE_NEAR = 0.03  # m
TAKE_STILL_S = 0.4
ASIDE = (-0.4, -0.6, 0.2)  # m: a shelf, out of the hand's way
WAITING = [0.0, -0.6, 0.0]  # m: where the second bottle waits in the person's hand
GONE_BELOW = -0.15  # m
HOME_NEAR = 0.005  # m
SECOND_WAIT = 1.6  # s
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


def _bottle(spec: mujoco.MjSpec, name: str, at: list[float], mass: float, full: bool,
            friction: float) -> None:  # fmt: skip
    """A bottle lying along the scene's x at ``at``, in the person's hand (welded to the mocap
    body ``NAME-person``, which starts where the bottle is)."""
    body = spec.worldbody.add_body(name=name, pos=at)
    # Its own z along the scene's x, the neck toward -x.
    x, y, z, w = Rotation.from_euler("y", -90, degrees=True).as_quat()
    body.quat = [w, x, y, z]
    body.mass = mass
    half = LENGTH / 2
    along = mass * (3 * RADIUS**2 + LENGTH**2) / 12
    body.inertia = [along, along, mass * RADIUS**2 / 2]
    body.ipos, body.iquat = [0, 0, 0], [1, 0, 0, 0]
    body.explicitinertial = True
    body.add_freejoint(name=name)
    clear = [0.75, 0.85, 0.95, 0.6] if not full else [0.3, 0.55, 0.9, 0.8]
    body.add_geom(
        name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[RADIUS, half - RADIUS, 0],
        friction=[friction, 0.005, ROLLING], condim=6, rgba=clear,
    )  # fmt: skip
    body.add_geom(
        name=f"{name}-neck", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[NECK_RADIUS, NECK_LENGTH / 2, 0], pos=[0, 0, half + NECK_LENGTH / 2 - 0.004],
        friction=[friction, 0.005, 0.0005], rgba=[0.9, 0.9, 0.95, 1],
    )  # fmt: skip
    body.add_site(name=f"{name}-neck", pos=[0, 0, half + NECK_LENGTH])
    # The person's hold: a weld to a mocap body the person moves, which starts at the bottle's
    # pose (so the weld's relative pose, taken at the start, is none). Stiff (4 ms), so that a
    # full bottle does not sag onto the fingers before it is let go.
    person = spec.worldbody.add_body(name=f"{name}-person", mocap=True, pos=at, quat=[w, x, y, z])
    person.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.005], contype=0, conaffinity=0,
                    rgba=[0, 0, 0, 0])  # fmt: skip
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name=f"{name}-held", name1=name,
                      name2=f"{name}-person", objtype=mujoco.mjtObj.mjOBJ_BODY,
                      solref=[0.004, 1.0], data=[0.0] * 10 + [1.0, 0.0])  # fmt: skip


@dataclass
class _Handled:
    """One bottle as the person handles it: handed over, let go, taken back if full."""

    name: str
    full: bool
    mass: float
    at: tuple[float, float]  # where it is handed over (x, y; m)
    release: float = np.inf  # when it is let go (s)
    handed: float = np.inf  # when it was put in the hand-over place (s)
    taken: float = np.inf  # when the person took a poured bottle back (s)
    tipped: bool = False  # it was tipped POUR_TILT neck down since it was let go
    _still_since: float = np.inf


def _tilt_deg(quat: np.ndarray) -> float:
    """How far a bottle's neck points below level (degrees), from its quaternion (w, x, y, z)."""
    x, y = float(quat[1]), float(quat[2])
    # the body's z axis (toward the neck) in the world: its world z component
    axis_z = 1 - 2 * (x * x + y * y)
    return float(np.degrees(np.arcsin(np.clip(-axis_z, -1.0, 1.0))))


class _Person:
    """Puts the hand where the arm holds it at the start; hands over the first bottle and lets
    go at its release time; takes a poured full bottle back once the hand holds it level and
    still near the hand-over point; and, once the hand is empty and still where it took the
    first, hands over the second :data:`SECOND_WAIT` s later and lets go after its delay."""

    def __init__(self, first: _Handled, second: _Handled, delay: float) -> None:
        self.bottles = (first, second)
        self.delay = delay
        self.started = False
        self._ids: dict[str, tuple[int, int, int]] = {}
        self._hold: np.ndarray | None = None  # the flange's position at the start
        self._flange = -1
        self._empty_still = np.inf  # since when the hand has been empty and still at the start
        self._steps = 0

    def __call__(self, data: mujoco.MjData) -> None:
        model = data.model
        if not self.started:
            start_on_arm(data)  # the free flange starts where the runner put the arm, at rest
            self.started = True
            self._flange = int(model.body("flange").id)
            self._hold = data.xpos[self._flange].copy()
            for b in self.bottles:
                self._ids[b.name] = (int(model.body(b.name).id),
                                     int(model.body(f"{b.name}-person").mocapid[0]),
                                     int(model.equality(f"{b.name}-held").id))  # fmt: skip
        now = float(data.time)
        for b in self.bottles:
            weld = self._ids[b.name][2]
            if now >= b.release and b.taken == np.inf and data.eq_active[weld]:
                data.eq_active[weld] = 0
        self._steps += 1
        if self._steps % CHECK_EVERY:
            return  # the person looks every few milliseconds, not every step
        first, second = self.bottles
        for b in self.bottles:
            if b.release <= now < b.taken and b.full:
                self._take_back(data, b, now)
        if second.handed == np.inf and self._first_gone(data, first):
            self._hand_over_when_ready(data, second, now)

    def _take_back(self, data: mujoco.MjData, b: _Handled, now: float) -> None:
        body, _, weld = self._ids[b.name]
        tilt = _tilt_deg(data.xquat[body])
        b.tipped = b.tipped or tilt >= POUR_TILT
        speed = float(np.linalg.norm(data.cvel[body][3:]))
        near = float(np.hypot(*(data.xpos[body][:2] - np.array(b.at)))) < TAKE_NEAR
        if not (b.tipped and abs(tilt) < TAKE_LEVEL_DEG and speed < STILL and near):
            b._still_since = np.inf
            return
        b._still_since = min(b._still_since, now)
        if now - b._still_since < TAKE_STILL_S:
            return
        # Taken: held where it is, then put aside (out of the scene's way).
        self._place(data, b.name, np.array(ASIDE), data.xquat[body].copy())
        data.eq_active[weld] = 1
        b.taken = now

    def _first_gone(self, data: mujoco.MjData, first: _Handled) -> bool:
        if first.taken < np.inf:
            return True
        body = self._ids[first.name][0]
        return first.release < np.inf and bool(data.xpos[body][2] < GONE_BELOW)

    def _hand_over_when_ready(self, data: mujoco.MjData, b: _Handled, now: float) -> None:
        assert self._hold is not None
        flange = self._flange
        still = float(np.linalg.norm(data.cvel[flange][3:])) < STILL
        home = float(np.linalg.norm(data.xpos[flange] - self._hold)) < HOME_NEAR
        if not (still and home):
            self._empty_still = np.inf
            return
        self._empty_still = min(self._empty_still, now)
        if now - self._empty_still < SECOND_WAIT:
            return
        x, y, z, w = Rotation.from_euler("y", -90, degrees=True).as_quat()
        self._place(data, b.name, np.array([b.at[0], b.at[1], 0.0]), np.array([w, x, y, z]))
        b.handed, b.release = now, now + self.delay

    def _place(self, data: mujoco.MjData, name: str, position: np.ndarray,
               quat: np.ndarray) -> None:  # fmt: skip
        """Put bottle ``name`` and the person's hand on it at a pose, at rest."""
        model = data.model
        joint = model.joint(name)
        q, v = int(joint.qposadr[0]), int(joint.dofadr[0])
        data.qpos[q : q + 3], data.qpos[q + 3 : q + 7] = position, quat
        data.qvel[v : v + 6] = 0.0
        mocap = self._ids[name][1]
        data.mocap_pos[mocap], data.mocap_quat[mocap] = position, quat


def _neck_down_deg(poses: np.ndarray) -> np.ndarray:
    """Per frame, how far the bottle's neck points below level (degrees; negative: above)."""
    turn = Rotation.from_quat(poses[:, [4, 5, 6, 3]])
    axis = turn.apply(np.array([0.0, 0.0, 1.0]))  # toward the neck
    result: np.ndarray = np.degrees(np.arcsin(np.clip(-axis[:, 2], -1.0, 1.0)))
    return result


def _judge_bottle(b: _Handled, times: np.ndarray, poses: np.ndarray, flange: np.ndarray,
                  floor: float) -> tuple[bool, str]:  # fmt: skip
    """Whether this bottle was sorted, and what happened to it, in words."""
    kind = f"the {'full' if b.full else 'empty'} bottle ({b.mass * 1000:.0f} g)"
    if b.handed == np.inf:
        return False, f"{kind} was never handed over: the hand still held the first"
    after = (times >= b.release + 0.5) & (times < b.taken)
    if not after.any():
        return False, f"the trial ended before {kind} was let go"
    end = poses[-1, :3]
    cx, cy = BIN_CENTRE
    in_bin = (abs(end[0] - cx) < BIN_INSIDE / 2 and abs(end[1] - cy) < BIN_INSIDE / 2
              and end[2] < floor + BIN_WALL)  # fmt: skip
    # Where the bottle sits in the flange's frame, from when it has settled on the fingers.
    turn = Rotation.from_quat(flange[after][:, [4, 5, 6, 3]])
    held = turn.inv().apply(poses[after, :3] - flange[after, :3])
    moved = np.linalg.norm(held - held[0], axis=1)
    on_hand = moved <= HELD
    kept = bool(on_hand.all())
    if not b.full:
        if in_bin:
            return True, f"{kind} is in the bin"
        if kept:
            return False, f"{kind} was kept in the hand, taken for full"
        return False, (f"{kind} fell outside the bin, at ({end[0]:.2f}, {end[1]:.2f}, "
                       f"{end[2]:.2f}) m")  # fmt: skip
    if in_bin:
        return False, f"{kind} was thrown in the bin, taken for empty"
    if not kept:
        lost = float(times[after][int(np.argmax(~on_hand))])
        return False, (f"{kind} left the hand at {lost:.1f} s (moved {moved.max() * 1000:.0f} mm "
                       "in it)")  # fmt: skip
    tilt = float(_neck_down_deg(poses[after]).max())
    if tilt < POUR_TILT:
        return False, f"{kind} was tipped only {tilt:.0f}° neck down (pouring needs {POUR_TILT:g}°)"
    back = " and handed back" if b.taken < np.inf else ""
    return True, (f"{kind} was poured, tipped {tilt:.0f}° neck down, kept within "
                  f"{moved.max() * 1000:.0f} mm{back}")  # fmt: skip


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator,
          ranges: Ranges | None = None) -> Scene:  # fmt: skip
    """The scene for one trial, its random values drawn from ``ranges`` (the machine file's
    ``[scene]`` table; None: the shipped one)."""
    ranges = scene_ranges("water_bottle", ranges)
    full = bool(rng.random() < 0.5)  # the first bottle's; the second is the other kind
    mass = draw(rng, ranges, "full_mass_kg" if full else "empty_mass_kg")
    dx = draw(rng, ranges, "bottle_dx_m")
    dy = draw(rng, ranges, "bottle_dy_m")
    release = draw(rng, ranges, "release_s")
    friction = draw(rng, ranges, "friction")
    noise = draw(rng, ranges, "noise_scale")
    mass2 = draw(rng, ranges, "empty_mass_kg" if full else "full_mass_kg")
    dx2, dy2 = draw(rng, ranges, "bottle_dx_m"), draw(rng, ranges, "bottle_dy_m")
    delay2 = draw(rng, ranges, "second_release_s")
    floor = -DROP_HEIGHT
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.0, 1.0, 0.01],
        pos=[0, 0, floor], rgba=[0.55, 0.5, 0.45, 1],
    )  # fmt: skip
    hang_on_weld(spec)
    _bin(spec, floor)
    _bottle(spec, "bottle", [dx, dy, 0.0], mass, full, friction)
    _bottle(spec, "bottle2", list(WAITING), mass2, not full, friction)
    first = _Handled("bottle", full, mass, (dx, dy), release=release, handed=0.0)
    second = _Handled("bottle2", not full, mass2, (dx2, dy2))
    person = _Person(first, second, delay2)

    def judge(record: TrialRecord) -> Verdict:
        results = [_judge_bottle(b, record.times, poses, record.flange, floor)
                   for b, poses in ((first, record.object_pose),
                                    (second, record.others["bottle2"]))]  # fmt: skip
        by_kind = {("full_bottle" if b.full else "empty_bottle"): ok
                   for b, (ok, _) in zip((first, second), results, strict=True)}  # fmt: skip
        ok = all(good for good, _ in results)
        said = (
            [why for good, why in results if good or ok]
            if ok
            else [why for good, why in results if not good]
        )
        return Verdict(ok, "; ".join(said), parts=by_kind)

    return Scene(
        origin=np.zeros(3),
        turn=Rotation.identity(),
        object_body="bottle",
        also_logged=("bottle2",),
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
            "bottle2_mass_kg": mass2,
            "bottle2_dx_m": dx2,
            "bottle2_dy_m": dy2,
            "second_release_s": delay2,
        },
    )
