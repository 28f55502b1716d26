"""The scissors task's objects: office scissors lying open on a stand, a sheet of paper and a
sheet of acrylic held upright, added to the hand's ``mujoco.MjSpec``.

The scissors are two halves on a pivot. The lower half carries the large handle hole (a ring
the pointer and middle finger go through, with room for them to spread) and the lower blade;
the upper half carries the upper blade and the thumb's handle, a box closed round the thumb
(floor, roof and walls: the scissors are put on the hand, not the hand lowered into them). The
scissors are drawn in the scene's frame for a hand held fingers down, thumb level, palm and
blades forward (-x: the blades hang on the side the distal joints flex to, so the flexed
fingertips carry them), and placed open: the hinge's zero is the open pose (the thumb
straight), it closes toward ``-OPEN_ANGLE`` and opens up to ``OPEN_BEYOND`` more. The handles
fit the paper hand as simulated, with :data:`FIT` of play at the least. The blades and sheets do
not collide (a cut is not a contact): the cut is modelled on the hinge
(:mod:`~handloom.tasks.scissors_cut`).

Each trial draws one pair (:class:`Pair`) from a range of office scissors, the ``[scene]`` table
of tasks/data/scissors.toml: blade length, the large hole's length (the spread way), the play of
the fingers and of the thumb in their holes, where the pivot sits from the handles, mass, the
handles' friction and the pivot's. The ranges are those of 17-21 cm office scissors (blades
9-12 cm from the pivot; a large loop 64-70 mm long inside): **assumed**, from common retail
sizes (no survey of office scissors' dimensions is cited); the play's range is the handles'
fit on the paper hand's fingers (0.3-0.8 mm a side: a loop much looser than the fingers lets
the pair yaw on them, above), and the pivot's offsets are a manufacturing spread, assumed.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

# The scissors (m, kg). A 20 cm office pair: 11 cm blades, a large handle hole ~66 × 22 mm
# inside, 40-90 g (steel blades, plastic handles; the halves' mass sits by the blades).
# The handles are sized to the paper hand as simulated: its collision pieces, not its cage (the
# cage is 23.6 mm across a finger, the printed finger 19.6 mm). A handle sized to the cage left
# 4 mm of play on each side of the fingers and 2.4 + 3.4 mm across the thumb, so the pair
# yawed on the fingers, its pivot left the thumb's joint axis, and the thumb's first 0.13 rad
# (and more, pushing) turned the whole pair instead of the blade.
OPEN_ANGLE = 0.35  # rad between the blades as placed, 20°
# How much further they open (to 26°): beyond the thumb's reach, so that the thumb opening them
# stops at its own joint's stop, not by pushing the hinge's (a thumb pushing the hinge's stop
# turns the whole pair on the fingers).
OPEN_BEYOND = 0.1
BLADE_LENGTH = 0.118  # from the pivot to the tip (the pair the paper hand was first fitted to)
FINGER_HALF = 0.0098  # the pointer's and middle finger's half thickness (palmar to dorsal)
# Play on each side of a finger in the large hole and of the thumb in its handle (palmar to
# dorsal). Every millimetre of it at the fingers lets the pair yaw 0.025 rad on them, which moves
# the pivot 2.3 mm off the thumb's joint axis.
FIT = 0.0003
# The large hole's centre from the pivot and its inner half sizes (x: across the fingers, y:
# the spread way): 1 mm from the middle finger's outer side, 5 mm from the pointer's, the gap
# the pointer's spread fills.
RING_CENTRE = (0.0, 0.0916)
RING_INNER = (FINGER_HALF + FIT, 0.0330)
RING_FAR_END = RING_CENTRE[1] + RING_INNER[1]  # the middle finger's end; a longer hole is
# longer on the pointer's side, toward the pivot, where the spread takes up the gap
BAR = 0.005  # handle bar width
BAR_HALF_HEIGHT = 0.004
RING_HALF_HEIGHT = 0.008  # the large handle is deeper, so it cannot tilt on the fingers
THUMB_SLOT_Y = (-0.048, -0.026)  # the thumb's slot along the thumb, from the pivot: short of j8
THUMB_HALF = 0.0099  # the thumb's half thickness, palmar to dorsal
# The handle's floor and roof above the scissors' plane, 0.2 mm under and 1.5 mm over the
# thumb (18 mm high there) as the hand stands in the scissors: the floor carries the upper
# half, the roof takes the scissors' turn about the fingers.
THUMB_SLOT_Z = (0.0908, 0.1105)
# The thumb's middle sensing points are 45.5 mm out from its first joint (the sensor map's, as
# the paper hand stands in the scissors). The bosses bear on them when the thumb presses the
# shut or stopped blades, which turns the pair a little on the fingers and brings the bosses
# about 2.5 mm further out along the thumb (measured on the paper hand), so they sit that much
# nearer the pivot. The sites are 5.5 mm square.
THUMB_PAD_Y = -0.0430
THUMB_PAD_Z = (0.0955, 0.1045)
THUMB_PAD_RADIUS = 0.003
BOSS_PROUD = 0.001  # how far a boss stands out of the palmar wall
THUMB_REST_END = -0.100  # the handle's end under the thumb's tip, from the pivot
THUMB_REST_WIDTH = 0.045  # how far it reaches on the thumb's palmar side
LOWER_SHARE = 0.55  # of the mass, the half with the large handle
FRICTION = 0.8  # knitted cover on the printed handle (assumed; MuJoCo takes the larger)

# The sheets, upright (in the x-z plane), their cut edge facing the hand (-x).
SHEET_HEIGHT = 0.16
SHEET_LENGTH = 0.20
PAPER_THICKNESS = 0.0001  # 80 g/m² copy paper
ACRYLIC_THICKNESS = 0.002  # a 2 mm acrylic (PMMA) sheet


@dataclass(frozen=True)
class Pair:
    """One pair of office scissors (m, kg; the defaults: the pair the paper hand was fitted to).

    ``pivot_dx`` and ``pivot_dy`` are where the pivot sits from the handles (along the blades and
    along the handles): the handles stay on the hand and the pivot, with the blades, moves."""

    blade_length: float = BLADE_LENGTH
    ring_length: float = 2 * RING_INNER[1]  # the large hole inside, the spread way
    finger_play: float = FIT  # each side of the fingers in the large hole, across them
    thumb_play: float = FIT  # each side of the thumb in its handle
    pivot_dx: float = 0.0
    pivot_dy: float = 0.0
    mass: float = 0.07
    friction: float = FRICTION  # the handles'
    pivot_friction: float = 0.002  # N·m, the blades rubbing at the pivot (frictionloss)


FIRST_PAIR = Pair()  # the pair the paper hand was fitted to


@dataclass(frozen=True)
class Sheet:
    """A sheet's cut edge (x; it runs on toward -x), its face toward the lower blade (y; its
    thickness lies toward -y, the upper blade's side) and its vertical extent (z)."""

    name: str
    edge_x: float
    face_y: float
    z: tuple[float, float]
    thickness: float


def _box(body: mujoco.MjsBody, name: str, centre: tuple[float, float, float],
         half: tuple[float, float, float], rgba: list[float], touches: bool,
         yaw: float = 0.0, friction: float = FRICTION) -> None:  # fmt: skip
    c, s = np.cos(yaw / 2), np.sin(yaw / 2)
    geom = body.add_geom(
        name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(centre), size=list(half),
        quat=[c, 0, 0, s], rgba=rgba, friction=[friction, 0.005, 0.0001],
    )  # fmt: skip
    if not touches:
        geom.contype, geom.conaffinity = 0, 0


def _inertia(body: mujoco.MjsBody, mass: float, centre: tuple[float, float, float],
             size: tuple[float, float, float]) -> None:  # fmt: skip
    """A box's inertia about ``centre``: the hand's MJCF takes no inertia from geoms."""
    a, b, c = size
    body.mass = mass
    body.ipos, body.iquat = list(centre), [1, 0, 0, 0]
    body.inertia = [mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12,
                    mass * (a * a + b * b) / 12]  # fmt: skip
    body.explicitinertial = True


def add_scissors(spec: mujoco.MjSpec, pivot: NDArray[np.float64], pair: Pair = FIRST_PAIR) -> None:
    """The scissors, open, the handles where the paper pair's are for its pivot at ``pivot``
    (the scene's frame); this pair's own pivot lies ``pair.pivot_dx``, ``pair.pivot_dy`` from
    there."""
    steel, plastic = [0.75, 0.75, 0.78, 1], [0.15, 0.3, 0.75, 1]
    ox, oy = pair.pivot_dx, pair.pivot_dy
    mu, length = pair.friction, pair.blade_length
    lower = spec.worldbody.add_body(name="scissors", pos=(pivot + np.array([ox, oy, 0.0])).tolist())
    lower.add_freejoint()
    _inertia(lower, pair.mass * LOWER_SHARE, (-0.04, 0.01, 0.0), (0.15, 0.06, 0.008))
    # The large hole: its far end (the middle finger's) where the paper pair's is, its length
    # toward the pivot; the handles drawn from the handles' place (the body's frame less the
    # pivot's offset).
    iy = pair.ring_length / 2
    ix, h = FINGER_HALF + pair.finger_play, BAR_HALF_HEIGHT
    cx, cy = RING_CENTRE[0] - ox, RING_FAR_END - iy - oy
    rise, rh = RING_HALF_HEIGHT - h, RING_HALF_HEIGHT  # level with the arm underneath
    for sign in (-1, 1):
        _box(lower, f"ring_side{sign:+d}", (cx + sign * (ix + BAR / 2), cy, rise),
             (BAR / 2, iy + BAR, rh), plastic, True, friction=mu)  # fmt: skip
        _box(lower, f"ring_end{sign:+d}", (cx, cy + sign * (iy + BAR / 2), rise),
             (ix, BAR / 2, rh), plastic, True, friction=mu)  # fmt: skip
    near_end = cy - iy - BAR
    _box(lower, "lower_arm", (cx / 2, near_end / 2, 0), (0.004 + abs(cx) / 2, near_end / 2, h),
         plastic, True, friction=mu)  # fmt: skip
    _box(lower, "lower_blade", (-(0.008 + length / 2 - 0.004), 0.0015, -0.002),
         (length / 2 - 0.004, 0.0015, 0.002), steel, True)  # fmt: skip
    lower.add_geom(name="pivot", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.008, 0.004],
                   rgba=steel, contype=0, conaffinity=0)  # fmt: skip

    upper = lower.add_body(name="scissors_upper")
    upper.add_joint(name="scissors_hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                    range=[-OPEN_ANGLE, OPEN_BEYOND], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                    damping=0.002, frictionloss=pair.pivot_friction, armature=1e-5,
                    solref_limit=[0.002, 1.0],
                    solimp_limit=[0.95, 0.99, 0.001, 0.5, 2.0])  # fmt: skip
    _inertia(upper, pair.mass * (1 - LOWER_SHARE), (-0.03, 0.0, 0.01), (0.12, 0.06, 0.02))
    reach = 0.008 + length / 2 - 0.004
    a = OPEN_ANGLE
    _box(upper, "upper_blade",
         (-reach * np.cos(a) + 0.0015 * np.sin(a), -reach * np.sin(a) - 0.0015 * np.cos(a), 0.002),
         (length / 2 - 0.004, 0.0015, 0.002), steel, False, yaw=a)  # fmt: skip
    # The thumb's handle: an arm back from the pivot, a post up to the thumb, and a slot.
    y0, y1 = THUMB_SLOT_Y[0] - oy, THUMB_SLOT_Y[1] - oy
    ymid, yhalf = (y0 + y1) / 2, (y1 - y0) / 2
    z0, z1 = THUMB_SLOT_Z
    _box(upper, "upper_arm", (-ox / 2, ymid / 2, h), (0.004 + abs(ox) / 2, abs(ymid) / 2, h),
         plastic, False)  # fmt: skip
    _box(upper, "thumb_post", (-ox, ymid, z0 / 2), (0.004, 0.004, z0 / 2), plastic, False)
    g, wall = THUMB_HALF + pair.thumb_play, 0.0015
    inner = g + BOSS_PROUD  # the palmar wall's face, behind its bosses
    _box(upper, "thumb_floor", (-ox, ymid, z0 - 0.002), (inner + 2 * wall, yhalf, 0.002),
         plastic, True, friction=mu)  # fmt: skip
    # The handle runs on under the rest of the thumb, wide enough for its tip to flex over it.
    x0, x1, ya = -THUMB_REST_WIDTH - ox, g + 2 * wall - ox, THUMB_REST_END - oy
    _box(upper, "thumb_rest", ((x0 + x1) / 2, (y0 + ya) / 2, z0 - 0.002),
         ((x1 - x0) / 2, (y0 - ya) / 2, 0.002), plastic, True, friction=mu)  # fmt: skip
    _box(upper, "thumb_palmar", (-(inner + wall) - ox, ymid, (z0 + z1) / 2),
         (wall, yhalf, (z1 - z0) / 2), plastic, False)  # fmt: skip
    _box(upper, "thumb_dorsal", (g + wall - ox, ymid, (z0 + z1) / 2),
         (wall, yhalf, (z1 - z0) / 2), plastic, True, friction=mu)  # fmt: skip
    _box(upper, "thumb_roof", (-ox, ymid, z1 + 0.0015), (inner + 2 * wall, yhalf, 0.0015),
         plastic, True, friction=mu)  # fmt: skip
    # The palmar wall bears on the thumb's pad through two bosses over its middle sensing
    # points, where a handle's rim would press (a flat wall touches a convex piece at corners).
    for k, z in enumerate(THUMB_PAD_Z):
        upper.add_geom(name=f"thumb_pad{k}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                       size=[THUMB_PAD_RADIUS],
                       pos=[-(g + THUMB_PAD_RADIUS) - ox, THUMB_PAD_Y - oy, z],
                       rgba=plastic, friction=[mu, 0.005, 0.0001])  # fmt: skip


def add_stand(spec: mujoco.MjSpec, pivot: NDArray[np.float64]) -> None:
    """A table the scissors lie on, blades and pivot on it, the large handle over its edge so
    the fingers can go through the hole."""
    top = pivot[2] - BAR_HALF_HEIGHT
    edge = pivot[1] + 0.03  # clear of the fingers as they spread
    far = pivot[1] - 0.09
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.6, 0.6, 0.01],
        pos=[-0.2, 0.0, top - 0.25], rgba=[0.5, 0.5, 0.5, 1],
    )  # fmt: skip
    spec.worldbody.add_geom(
        name="stand", type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[pivot[0] - 0.05, (edge + far) / 2, top - 0.005],
        size=[0.09, (edge - far) / 2, 0.005], rgba=[0.55, 0.45, 0.35, 1],
        friction=[0.5, 0.005, 0.0001],
    )  # fmt: skip


def add_sheet(spec: mujoco.MjSpec, sheet: Sheet, rgba: list[float]) -> None:
    z0, z1 = sheet.z
    spec.worldbody.add_geom(
        name=sheet.name, type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[sheet.edge_x - SHEET_LENGTH / 2, sheet.face_y - sheet.thickness / 2, (z0 + z1) / 2],
        size=[SHEET_LENGTH / 2, max(sheet.thickness / 2, 0.0002), (z1 - z0) / 2],
        rgba=rgba, contype=0, conaffinity=0,
    )  # fmt: skip
