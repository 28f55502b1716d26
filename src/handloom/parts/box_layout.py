"""Where each servo of the motor box goes, and the way each cable takes from its spool to the
palm's wrist face.

Frame: the wrist's own (x across the palm, y toward the fingers, z through the palm's
thickness); the wrist face is the plane y = -PALM_HALF, its cable hole centred on the y axis.
The box hangs below it. All servos lie on one floor with their horns up and each cable in a
plane z = constant of its own. A cable leaves its spool tangentially, runs straight to the
wrist plate, wraps one rounded edge of the guide slot under the palm's cable hole (left-hand
servos the left edge, right-hand the right) and leaves it straight up into the palm. Each servo
sits on a track pointing at its guide edge, so sliding it back pulls both its cables straight:
the servos fan out round the guide, the fan as tight as their tracks and cables allow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.parts.cables import Cable
from handloom.parts.component_geometry import PALM_HALF
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.motor_specs import BOX, SERVO

Vec = NDArray[np.float64]
FACE_Y = -PALM_HALF  # the wrist face
PLATE_BOTTOM = FACE_Y - BOX.wrist_plate  # the wrist plate's face toward the servos
ARC_STEP = 0.5  # mm between the points of a sampled arc
GROOVE_RADIUS = D.spool_diameter / 2
WRAP_RADIUS = GROOVE_RADIUS + BOX.cable_radius  # the cable's centre line on its spool
LIP_WRAP = BOX.guide_radius + BOX.cable_radius  # and round a guide edge
HOLE_RADIUS = D.mount_cable_hole / 2


class BoxLayoutError(HandloomError):
    """The servos or their cables do not fit a motor box round the wrist's cable hole."""


@dataclass(frozen=True)
class MotorPlace:
    """One servo: its loop's joint, its side of the guide (-1 left, +1 right), its track's
    angle from straight down (degrees), its spool's centre at rest (x, y), the unit vector
    along its track toward the palm, how far it slides back, and its two cables' planes."""

    joint: str
    side: int
    angle: float
    spool: Vec
    toward: Vec
    travel: float
    planes: tuple[float, float]  # z of the flexor's groove, of the extensor's
    wraps: tuple[float, float] = (BOX.wrap_degrees, BOX.wrap_degrees)  # each cable's, degrees

    def spool_at(self, slid: float) -> Vec:
        """The spool's centre with the servo slid back ``slid`` mm along its track."""
        return np.asarray(self.spool - slid * self.toward, dtype=np.float64)

    def frame(self, slid: float = 0.0) -> NDArray[np.float64]:
        """Servo frame → wrist frame: x along the track away from the palm, y across, z up,
        origin on the horn's axis on the floor."""
        back = -self.toward
        across = np.array([-back[1], back[0]])
        out = np.eye(4)
        out[:2, 0], out[:2, 1] = back, across
        out[:2, 3] = self.spool_at(slid)
        out[2, 3] = FLOOR_TOP
        return out


@dataclass(frozen=True)
class BoxCable:
    """A cable's way through the box: ``path`` from its knot on the spool to the wrist face."""

    joint: str
    side: str
    path: Vec  # (n, 3)
    anchor_points: int  # the first this many points run in the spool's anchor channel

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())


@dataclass(frozen=True)
class BoxLayout:
    motors: tuple[MotorPlace, ...]
    radius: float  # from a guide edge's centre to every spool's centre at rest
    pitch: float  # between neighbouring cable planes

    @property
    def spool_bottom(self) -> float:
        return HORN_FACE

    def spool_top(self, motor: MotorPlace) -> float:
        return max(motor.planes) + BOX.groove_width / 2 + BOX.spool_lip


def lip_centre(side: int) -> Vec:
    """The centre of the rounded guide edge a servo on ``side`` wraps its cables round."""
    return np.array([side * (BOX.guide_slot + BOX.guide_radius), PLATE_BOTTOM + BOX.guide_radius])


# The servos' height: every cable plane lies within the palm's cable hole (|z| < 4.4); the
# spools stand on the horns, the servos on the floor below.
LOWEST_PLANE = -(HOLE_RADIUS - BOX.cable_radius - 0.2)
HORN_FACE = LOWEST_PLANE - BOX.groove_width / 2 - BOX.spool_lip - 0.5
FLOOR_TOP = HORN_FACE - SERVO.horn_height - SERVO.depth


def _planes(per_side: int) -> tuple[list[float], float]:
    """The z of each cable plane on one guide edge (two per servo), and their pitch."""
    count = 2 * per_side
    exit_x = BOX.guide_slot - BOX.cable_radius
    reach = math.sqrt((HOLE_RADIUS - BOX.cable_radius - 0.2) ** 2 - exit_x**2)
    # A servo's two grooves are ``per_side`` planes apart: far enough for a printable flange.
    spread = (BOX.groove_width + D.min_wall + 0.2) / per_side
    pitch = min(max(BOX.cable_pitch, spread), 2 * reach / (count - 1))
    if pitch < BOX.cable_pitch_min:
        most = 2 * (int(2 * reach / BOX.cable_pitch_min) + 1) // 2
        raise BoxLayoutError(
            f"{count} cables on one side of the wrist's {D.mount_cable_hole:g} mm cable "
            f"hole: at most {most} fit side by side on each of its two guide edges "
            f"({BOX.cable_pitch_min:g} mm apart), so the box drives at most {most} joints; "
            "lock some joints"
        )
    return [(k - (count - 1) / 2) * pitch for k in range(count)], pitch


def most_servos() -> int:
    """The most servos a box drives: as many per side as the guide edges pass cables."""
    per_side = 1
    while True:
        try:
            _planes(per_side + 1)
        except BoxLayoutError:
            return 2 * per_side
        per_side += 1


def travel_for(loop_length: float) -> float:
    """How far a servo slides back to take up its loop: both cables lengthen by the slide,
    so half the loop's stretch at full tension, its two knots settling and its bedding-in."""
    stretch = loop_length * BOX.tension / BOX.cable_stiffness
    take_up = stretch + 2 * BOX.knot_take_up + BOX.bedding_in * loop_length
    return float(max(BOX.min_travel, math.ceil(take_up / 2)))


def tangent(c1: Vec, r1: float, s1: int, c2: Vec, r2: float, s2: int) -> tuple[Vec, Vec]:
    """The straight line leaving circle 1 and touching circle 2, travelling from 1 to 2 with
    circle k's centre on its left (sk = +1) or right (-1): its two points of contact."""
    d = c2 - c1
    length = float(np.linalg.norm(d))
    k = s2 * r2 - s1 * r1
    if abs(k) >= length:
        raise BoxLayoutError("a spool and its guide edge overlap: no straight cable between")
    beta = math.atan2(d[1], d[0])
    for sign in (1, -1):
        gamma = beta + sign * math.acos(k / length)
        n = np.array([math.cos(gamma), math.sin(gamma)])  # the line's left normal
        t = np.array([n[1], -n[0]])
        p1, p2 = c1 - s1 * r1 * n, c2 - s2 * r2 * n
        if float((p2 - p1) @ t) > 0:
            return p1, p2
    raise BoxLayoutError("no tangent line from a spool to its guide edge")


def _arc(centre: Vec, radius: float, start: float, turn: float) -> list[Vec]:
    """Points on a circle from angle ``start`` through ``turn`` radians (sign: the sense)."""
    steps = max(2, math.ceil(abs(turn) * radius / ARC_STEP) + 1)
    angles = start + np.linspace(0.0, turn, steps)
    return [centre + radius * np.array([math.cos(a), math.sin(a)]) for a in angles]


def cable_path(motor: MotorPlace, side: str, slid: float = 0.0) -> BoxCable:
    """The cable's way from its knot through the spool's anchor channel, round the spool, to
    the guide edge, round it and up to the wrist face (in the cable's own plane)."""
    spin = 1 if side == "flexor" else -1  # the spool's centre on the cable's left, or right
    z = motor.planes[0 if side == "flexor" else 1]
    centre = motor.spool_at(slid)
    lip = lip_centre(motor.side)
    lip_spin = -motor.side
    p1, p2 = tangent(centre, WRAP_RADIUS, spin, lip, LIP_WRAP, lip_spin)
    leave = math.atan2(*(p1 - centre)[::-1])
    wrap = math.radians(motor.wraps[0 if side == "flexor" else 1])
    start = leave - spin * wrap
    # The anchor: from the groove the channel carries on bending the same way, tighter but
    # never under the minimum radius, then runs straight into the knot pocket.
    groove_start = centre + WRAP_RADIUS * np.array([math.cos(start), math.sin(start)])
    inner = centre + (groove_start - centre) * (WRAP_RADIUS - BOX.min_bend_radius) / WRAP_RADIUS
    channel = _arc(inner, BOX.min_bend_radius, start, -spin * math.radians(BOX.anchor_turn))[::-1]
    heading = channel[1] - channel[0]
    lead = 2.5  # straight on into the knot pocket, far enough in that it leaves every groove whole
    inside = GROOVE_RADIUS - BOX.knot_pocket / 2 - D.min_wall - 0.4
    while (
        lead < 8.0
        and np.linalg.norm(channel[0] - lead * heading / np.linalg.norm(heading) - centre) > inside
    ):
        lead += 0.5
    pocket = channel[0] - lead * heading / np.linalg.norm(heading)
    points: list[Vec] = [pocket, *channel[:-1]]
    anchor_points = len(points)
    points += _arc(centre, WRAP_RADIUS, start, spin * wrap)
    arrive = math.atan2(*(p2 - lip)[::-1])
    top = 0.0 if motor.side < 0 else math.pi  # the edge's point facing the slot
    turn = (top - arrive) % (2 * math.pi)
    if lip_spin < 0:
        turn -= 2 * math.pi
    points += _arc(lip, LIP_WRAP, arrive, turn)
    points.append(np.array([points[-1][0], FACE_Y]))
    path = np.array([[p[0], p[1], z] for p in points])
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-6
    return BoxCable(motor.joint, side, path[keep], anchor_points)


def bend_radii(path: Vec) -> Vec:
    """The radius the cable bends at each inner point of ``path``: the circle through the
    point and its neighbours (infinite where it runs straight)."""
    a, b, c = path[:-2], path[1:-1], path[2:]
    ab, bc, ca = (np.linalg.norm(v, axis=1) for v in (b - a, c - b, a - c))
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    with np.errstate(divide="ignore"):
        return np.where(area2 > 1e-9, ab * bc * ca / np.maximum(area2, 1e-300) / 2, np.inf)


# -- layout ----------------------------------------------------------------------------------


def strap_span(travel: float) -> tuple[float, float]:
    """Where along the track (from the spool's centre at rest) the strap crosses the servo:
    over the case at every point of the travel, and clear of the spool."""
    return travel + BOX.spool_flange + 1.0, SERVO.length - SERVO.horn_from_end - 1.0


def footprint(motor: MotorPlace) -> Vec:
    """The track's outline on the floor (rails and the strap's posts) over the servo's whole
    travel, convex."""
    rails = SERVO.width / 2 + BOX.slide_clearance + BOX.rail_width
    posts = SERVO.width / 2 + BOX.slide_clearance + BOX.post
    near = -SERVO.horn_from_end - 1.0
    far = SERVO.length - SERVO.horn_from_end + motor.travel + 1.0
    lo, hi = strap_span(motor.travel)
    lo, hi = lo - 0.5, hi + 0.5
    corners = np.array(
        [[near, -rails], [lo, -posts], [hi, -posts], [far, -rails],
         [far, rails], [hi, posts], [lo, posts], [near, rails]]
    )  # fmt: skip
    frame = motor.frame()
    return np.asarray(corners @ frame[:2, :2].T + frame[:2, 3], dtype=np.float64)


def _overlap(a: Vec, b: Vec, gap: float) -> bool:
    """Do two convex outlines come closer than ``gap`` (separating-axis test)?"""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for edge in edges:
            n = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            pa, pb = a @ n, b @ n
            if pa.max() + gap <= pb.min() or pb.max() + gap <= pa.min():
                return False
    return True


def _segment_hits(p: Vec, q: Vec, poly: Vec, margin: float) -> bool:
    """Does the segment pq come within ``margin`` of the convex outline ``poly``?"""
    return _overlap(np.array([p, q, q + 1e-6, p + 1e-6]), poly, margin)


PLATE_KEEP = np.array([[-26.0, PLATE_BOTTOM - 3.0], [26.0, PLATE_BOTTOM - 3.0],
                       [26.0, FACE_Y], [-26.0, FACE_Y]])  # fmt: skip


def _fits(motors: list[MotorPlace]) -> bool:
    prints = [footprint(m) for m in motors]
    for i, a in enumerate(prints):
        # Below the wrist plate everywhere, so the rim meets the plate square.
        if _overlap(a, PLATE_KEEP, 0.0) or a[:, 1].max() > PLATE_BOTTOM - 3.0:
            return False
        for b in prints[i + 1 :]:
            if _overlap(a, b, BOX.motor_gap):
                return False
    for i, motor in enumerate(motors):
        for side in ("flexor", "extensor"):
            for slid in (0.0, motor.travel):
                path = cable_path(motor, side, slid).path
                straight = _longest_straight(path)
                for j, other in enumerate(prints):
                    if j != i and _segment_hits(*straight, other, 1.0):
                        return False
    return True


def _longest_straight(path: Vec) -> tuple[Vec, Vec]:
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    k = int(np.argmax(steps))
    return path[k, :2], path[k + 1, :2]


M2_CLEARANCE = 2.4


def screw_points(turn: float) -> Vec:
    """The spool's horn screws (x, y) about its centre, turned ``turn`` degrees."""
    r = SERVO.horn_screw_circle / 2
    count = BOX.spool_screws
    angles = np.radians(turn + 360.0 * np.arange(count) / count)
    return np.column_stack([r * np.cos(angles), r * np.sin(angles)])


def _anchors(motor: MotorPlace) -> tuple[Vec, Vec]:
    """The knot pockets' centres, and points all over the anchor slots, about the spool."""
    centre = motor.spool_at(0.0)
    cables = [cable_path(motor, side) for side in ("flexor", "extensor")]
    pockets = np.array([c.path[0, :2] for c in cables]) - centre
    channels = np.vstack([c.path[1 : c.anchor_points + 2, :2] for c in cables]) - centre
    tips = channels * (GROOVE_RADIUS / np.linalg.norm(channels, axis=1))[:, None]
    leads = np.vstack([np.linspace(c.path[0, :2], c.path[1, :2], 6) for c in cables]) - centre
    return pockets, np.vstack([channels, tips, (channels + tips) / 2, leads])


def _screw_rooms(motor: MotorPlace, turns: Vec) -> Vec:
    """For each turn of the horn screws, how much more than a printable wall stands between
    them and the anchors."""
    pockets, slot = _anchors(motor)
    hole = M2_CLEARANCE / 2 + D.min_wall + 0.2
    rooms = []
    for turn in turns:
        holes = screw_points(float(turn))
        near_pocket = np.linalg.norm(pockets[:, None] - holes[None], axis=2).min()
        near_slot = np.linalg.norm(slot[:, None] - holes[None], axis=2).min()
        rooms.append(min(near_pocket - hole - BOX.knot_pocket / 2,
                         near_slot - hole - BOX.anchor_channel / 2))  # fmt: skip
    return np.array(rooms)


SCREW_TURNS = np.arange(0.0, 180.0, 2.0)


def screw_turn(motor: MotorPlace) -> float:
    """The horn screws' turn (degrees) that keeps them furthest from the anchors."""
    return float(SCREW_TURNS[int(np.argmax(_screw_rooms(motor, SCREW_TURNS)))])


def _apart(motor: MotorPlace) -> MotorPlace:
    """The servo with its extensor wound more or less far round (never under the joint's
    travel), if need be, so that its two knot pockets stand apart."""
    room = BOX.knot_pocket / 2 + BOX.anchor_channel / 2 + D.min_wall + 0.5
    for extra in sorted(range(-60, 135, 15), key=abs):
        wraps = (BOX.wrap_degrees, BOX.wrap_degrees + extra)
        trial = replace(motor, wraps=wraps)
        a, b = (cable_path(trial, side) for side in ("flexor", "extensor"))
        gaps = [
            np.linalg.norm(other.path[: other.anchor_points + 1, :2] - one.path[0, :2], axis=1)
            for one, other in ((a, b), (b, a))
        ]
        apart = (
            min(float(g.min()) for g in gaps) >= room + BOX.knot_pocket / 2 - BOX.anchor_channel / 2
        )
        if apart and _screw_rooms(trial, SCREW_TURNS).max() >= 0:
            return trial
    return motor


def layout_box(
    joints: list[str],
    cables: tuple[Cable, ...],
    max_radius: float = 400.0,
    extra_length: float = 0.0,
) -> BoxLayout:
    """The tightest fan of one servo per driven joint (``joints`` in order, alternately left
    and right of the guide) whose tracks clear each other and the wrist plate and whose
    cables clear every other track, over every servo's whole travel. ``extra_length``: what
    each loop runs outside the box and the hand (both ways through a neck)."""
    if not joints:
        return BoxLayout((), 0.0, BOX.cable_pitch)
    sides = [-1 if i % 2 == 0 else 1 for i in range(len(joints))]
    per_side = max(sides.count(-1), sides.count(1))
    planes, pitch = _planes(per_side)
    routed: dict[str, float] = {}
    for cable in cables:
        routed[cable.joint] = routed.get(cable.joint, 0.0) + cable.length

    def place(joint: str, side: int, angle: float, k: int, radius: float) -> MotorPlace:
        theta = math.radians(angle)
        spool = lip_centre(side) + radius * np.array([side * math.sin(theta), -math.cos(theta)])
        toward = (lip_centre(side) - spool) / radius
        # The loop: both routed cables, both ways through the box, the wrap on the spool.
        through_box = 2 * (radius + GROOVE_RADIUS * math.radians(BOX.wrap_degrees))
        travel = travel_for(routed.get(joint, 0.0) + through_box + extra_length)
        return MotorPlace(
            joint, side, angle, spool, toward, travel, (planes[k], planes[k + per_side])
        )

    radius = SERVO.horn_from_end + 20.0
    while radius <= max_radius:
        # The angle between neighbouring tracks on one side, and the first track's angle.
        a = place(joints[0], -1, 0.0, 0, radius)
        lo, hi = 0.0, 90.0
        while hi - lo > 0.1:
            mid = (lo + hi) / 2
            b = place(joints[0], -1, mid, 0, radius)
            lo, hi = (
                (mid, hi)
                if _overlap(footprint(a), footprint(b), BOX.motor_gap + 0.2)
                else (lo, mid)
            )
        step = hi
        first = BOX.min_angle
        while first <= BOX.max_angle and not _fits(
            [place(joints[0], -1, first, 0, radius), place(joints[0], 1, first, 0, radius)]
        ):
            first += 1.0
        motors: list[MotorPlace] = []
        rank = {-1: 0, 1: 0}
        for joint, side in zip(joints, sides, strict=True):
            k = rank[side]
            rank[side] += 1
            motors.append(place(joint, side, first + k * step, k, radius))
        # The fit does not depend on how far round the spools the cables are wound, so the
        # knot pockets are set apart only once the fan fits.
        if max(m.angle for m in motors) <= BOX.max_angle and _fits(motors):
            return BoxLayout(tuple(_apart(m) for m in motors), radius, pitch)
        radius += 2.0
    raise BoxLayoutError(
        f"{len(joints)} servos do not fan out round the wrist's cable guide within "
        f"{max_radius:g} mm with their cables bending at most {BOX.max_angle:g}°"
    )
