"""The egg task's scene: a hen's egg lying on a table; picked up, shaken, put back; it breaks if
any contact force on it passes :data:`BREAKING_FORCE`, or if the hand's whole squeeze on it
passes :data:`CRUSHING_LOAD`.

Numbers and their sources:

- size 45 × 60 mm and mass about 60 g: the issue's; a large hen's egg (EU class L is 63–73 g,
  M 53–63 g), so the mass is drawn from 55–65 g;
- breaking force: the static force that cracks a hen's egg between flat plates is mostly
  30–50 N in the poultry literature; a hand's contact is more of a point load, so the limit is
  set lower, at 25 N on any one contact;
- crushing load: the hand's squeeze is the load through the egg, half the sum of the normal
  forces of every contact the hand makes on it at one instant (two pads pressing F each load
  the egg with F, however many contacts each pad's force is split over). Eggshells of hen eggs
  crush at 30-50 N in quasi-static compression (breaking-strength tests between flat plates,
  e.g. the ~35-40 N means reported for brown and white shells in the poultry literature); the
  limit is the low end, :data:`CRUSHING_LOAD` = 30 N;
- friction 0.6 between shell and the knitted cover (assumed: no value is published; the hand's
  Onyx has 0.5 and MuJoCo takes the larger of the two).

The judge reads only the egg's path, not the state names: lifted at least
:data:`LIFT` above its rest, held still in the hand while up (moved at most :data:`SLIP`
relative to the flange) and not turned in it by more than :data:`TURN_DEG` (a pinch the egg
rolls in is not a hold), back on the table within :data:`PLACED` of where it was, unbroken.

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

RADIUS = 0.0225  # m, the egg's half width
HALF_LENGTH = 0.030  # m
BREAKING_FORCE = 25.0  # N on one contact
CRUSHING_LOAD = 30.0  # N: half the sum of the hand's normal forces on the egg at one instant
TURN_DEG = 20.0  # the most the egg may turn in the hand while lifted
LIFT = 0.03  # m
SLIP = 0.010  # m
PLACED = 0.02  # m
TABLE_TOP = 0.0
YAW_DEG = 0.0  # the egg's long axis, turned from the scene's x about z
NOSLIP_ITERATIONS = 10


class _Watch:
    """The largest normal force of one contact on the egg over the trial, and when; and the
    largest squeeze of the hand's contacts together (half their sum), and when."""

    def __init__(self) -> None:
        self.started = False
        self.egg_geom = -1
        self.table_geom = -1
        self.peak = 0.0
        self.peak_time = 0.0
        self.squeeze = 0.0
        self.squeeze_time = 0.0
        self._force = np.zeros(6)

    def __call__(self, data: mujoco.MjData) -> None:
        if not self.started:
            start_on_arm(data)  # the free flange starts where the runner put the arm, at rest
            self.started = True
        if self.egg_geom < 0:
            self.egg_geom = int(data.model.geom("egg").id)
            self.table_geom = int(data.model.geom("table").id)
        n = data.ncon
        if n == 0:
            return
        geoms = data.contact.geom[:n]
        total = 0.0
        for i in np.flatnonzero((geoms == self.egg_geom).any(axis=1)):
            mujoco.mj_contactForce(data.model, data, int(i), self._force)
            normal = float(self._force[0])
            if normal > self.peak:
                self.peak, self.peak_time = normal, float(data.time)
            if self.table_geom not in geoms[i]:
                total += normal
        if total / 2 > self.squeeze:
            self.squeeze, self.squeeze_time = total / 2, float(data.time)


def build(spec: mujoco.MjSpec, hand: HandInfo, rng: np.random.Generator,
          ranges: Ranges | None = None) -> Scene:  # fmt: skip
    """The scene for one trial, its random values drawn from ``ranges`` (the machine file's
    ``[scene]`` table; None: the shipped one)."""
    ranges = scene_ranges("egg", ranges)
    mass = draw(rng, ranges, "egg_mass_kg")
    # A hand fixed to the moved (mocap) body has no velocity in MuJoCo, so its pads' friction
    # never acts on the egg: a pinch slid up the shell and left it on the table, whatever the
    # friction. Hung from the arm on a weld, the pads carry the egg (tasks/arm_weld.py).
    hang_on_weld(spec)
    # Friction as a cone, not MuJoCo's default pyramid, with its no-slip pass: a light egg in a
    # soft-contact pinch otherwise creeps out under its own weight (egg scene only).
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = NOSLIP_ITERATIONS
    dx, dy = draw(rng, ranges, "egg_dx_m"), draw(rng, ranges, "egg_dy_m")
    friction = draw(rng, ranges, "friction")
    noise = draw(rng, ranges, "noise_scale")
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.3, 0.3, 0.01],
        pos=[0, 0, TABLE_TOP], rgba=[0.55, 0.45, 0.35, 1],
    )  # fmt: skip
    egg = spec.worldbody.add_body(name="egg", pos=[dx, dy, TABLE_TOP + RADIUS])
    # Lying on its side, its long axis along x (turned by YAW_DEG).
    lying = Rotation.from_euler("z", YAW_DEG, degrees=True) * Rotation.from_euler(
        "y", 90, degrees=True
    )
    x, y, z, w = lying.as_quat()
    egg.quat = [w, x, y, z]
    # The hand's MJCF gives every body its inertia (no inertia from geoms): so does the egg.
    egg.mass = mass
    side = mass / 5 * (RADIUS**2 + HALF_LENGTH**2)
    egg.inertia = [side, side, mass / 5 * 2 * RADIUS**2]
    egg.ipos, egg.iquat = [0, 0, 0], [1, 0, 0, 0]
    egg.explicitinertial = True
    egg.add_freejoint()
    egg.add_geom(
        name="egg", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, size=[RADIUS, RADIUS, HALF_LENGTH],
        friction=[friction, 0.005, 0.0005], condim=6, rgba=[0.95, 0.9, 0.8, 1],
    )  # fmt: skip
    watch = _Watch()
    rest = TABLE_TOP + RADIUS

    def judge(record: TrialRecord) -> Verdict:
        if watch.peak > BREAKING_FORCE:
            return Verdict(False, f"the egg broke: {watch.peak:.1f} N at {watch.peak_time:.2f} s "
                                  f"(limit {BREAKING_FORCE:g} N)")  # fmt: skip
        if watch.squeeze > CRUSHING_LOAD:
            return Verdict(False, f"the egg was crushed: squeezed with {watch.squeeze:.1f} N at "
                                  f"{watch.squeeze_time:.2f} s (limit {CRUSHING_LOAD:g} N)"
                           )  # fmt: skip
        z = record.object_pose[:, 2]
        up = z > rest + LIFT
        if not up.any():
            return Verdict(False, f"the egg was never lifted {LIFT * 100:g} cm (highest "
                                  f"{(z.max() - rest) * 1000:.0f} mm)")  # fmt: skip
        # While up, the egg's place in the flange's frame must not change (no slip, no drop).
        flange = record.flange[up]
        turn = Rotation.from_quat(flange[:, [4, 5, 6, 3]])
        held = turn.inv().apply(record.object_pose[up, :3] - flange[:, :3])
        slip = float(np.linalg.norm(held - held[0], axis=1).max())
        if slip > SLIP:
            return Verdict(False, f"the egg moved {slip * 1000:.0f} mm in the hand while lifted")
        egg_turn = Rotation.from_quat(record.object_pose[up][:, [4, 5, 6, 3]])
        in_hand = turn.inv() * egg_turn
        turned = float(np.degrees((in_hand * in_hand[0].inv()).magnitude()).max())
        if turned > TURN_DEG:
            return Verdict(False, f"the egg turned {turned:.0f}° in the hand while lifted "
                                  f"(at most {TURN_DEG:g}°)")  # fmt: skip
        end = record.object_pose[-1, :3]
        if abs(end[2] - rest) > 0.005:
            return Verdict(False, f"the egg is not back on the table (z {end[2] * 1000:.0f} mm)")
        moved = float(np.hypot(end[0] - dx, end[1] - dy))
        if moved > PLACED:
            return Verdict(False, f"the egg was put back {moved * 1000:.0f} mm from its place")
        return Verdict(True, f"picked up, shaken and put back; peak force {watch.peak:.1f} N, "
                             f"squeeze {watch.squeeze:.1f} N, turned {turned:.0f}° in the hand"
                       )  # fmt: skip

    return Scene(
        origin=np.array([0.0, 0.0, TABLE_TOP + RADIUS]),
        turn=Rotation.identity(),
        object_body="egg",
        judge=judge,
        monitor=watch,
        values={
            "egg_mass_kg": mass,
            "egg_dx_m": dx,
            "egg_dy_m": dy,
            "friction": friction,
            "noise_scale": noise,
        },
    )
