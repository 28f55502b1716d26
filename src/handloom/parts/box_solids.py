"""The motor box's printed parts as solids (manifold3d), in the wrist's frame: the box (floor,
rim, tracks, the wrist plate with its cable guide, the back plate for the arm's flange), one
strap per servo and one spool per servo; and the envelopes of the servos over their travel,
which no part may enter."""

from __future__ import annotations

import math
from dataclasses import dataclass

import manifold3d
import numpy as np

from handloom.parts import solids
from handloom.parts.box_layout import (
    FACE_Y,
    FLOOR_TOP,
    GROOVE_RADIUS,
    HORN_FACE,
    M2_CLEARANCE,
    PLATE_BOTTOM,
    BoxLayout,
    MotorPlace,
    cable_path,
    footprint,
    screw_points,
    screw_turn,
    strap_span,
)
from handloom.parts.component_geometry import PALM_Z
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.motor_specs import BOX, INSERT_DEPTH, INSERT_HOLE, SERVO, Flange
from handloom.parts.solids import Solid

FLOOR_BOTTOM = FLOOR_TOP - BOX.floor
RIM_TOP = PALM_Z
PLATE_HALF = 26.0  # the wrist plate's half width, past the palm's 40 mm face
SLOT_HALF_Z = D.mount_cable_hole / 2 - 0.4
M3_CLEARANCE = 3.4


@dataclass(frozen=True)
class BoxSolids:
    box: Solid
    straps: tuple[Solid, ...]  # one per servo, in the layout's order
    spools: tuple[Solid, ...]
    screw_circle_turns: tuple[float, ...]  # each spool's horn screws, turned (degrees)


def _placed(solid: Solid, frame: np.ndarray) -> Solid:
    return solid.transform(np.asarray(frame)[:3, :].tolist())


def _motor_box(lo: tuple[float, float, float], hi: tuple[float, float, float], m: MotorPlace,
               slid: float = 0.0) -> Solid:  # fmt: skip
    return _placed(solids.box(lo, hi), m.frame(slid))


def _near_far(m: MotorPlace) -> tuple[float, float]:
    return -SERVO.horn_from_end, SERVO.length - SERVO.horn_from_end


def _servo_pieces(m: MotorPlace, layout: BoxLayout, slid: float) -> tuple[Solid, Solid]:
    """The servo's case, and its horn with the spool, at one point of its travel."""
    near, far = _near_far(m)
    half = SERVO.width / 2
    case = solids.box((near, -half, 0.0), (far, half, SERVO.depth))
    spool = solids.cylinder(
        (0.0, 0.0, SERVO.depth - 0.01),
        (0.0, 0.0, layout.spool_top(m) - FLOOR_TOP),
        BOX.spool_flange,
    )
    frame = m.frame(slid)
    return _placed(case, frame), _placed(spool, frame)


def servo_envelope(m: MotorPlace, layout: BoxLayout, slid: float) -> Solid:
    """The servo, its horn and its spool at one point of its travel."""
    return solids.union(_servo_pieces(m, layout, slid))


def swept_envelope(m: MotorPlace, layout: BoxLayout) -> Solid:
    """Everything the servo fills anywhere on its track."""
    ends = [_servo_pieces(m, layout, s) for s in (0.0, m.travel)]
    return solids.union(solids.hull(np.vstack([_vertices(end[k]) for end in ends])) for k in (0, 1))


def _vertices(solid: Solid) -> np.ndarray:
    return np.asarray(solid.to_mesh().vert_properties)[:, :3]


def back_plate_y(layout: BoxLayout) -> float:
    """The back plate's inner face: behind every track, with room for its screws' heads."""
    lowest = min((float(footprint(m)[:, 1].min()) for m in layout.motors), default=PLATE_BOTTOM)
    return min(lowest, PLATE_BOTTOM - 10.0) - BOX.screw_head_room


def flange_centre_z(flange: Flange) -> float:
    return max((FLOOR_BOTTOM + RIM_TOP) / 2, FLOOR_BOTTOM + flange.outer / 2 + 4.0)


def _outline(layout: BoxLayout, flange: Flange) -> manifold3d.CrossSection:
    back = back_plate_y(layout)
    plate_half = max(flange.outer / 2 + 4.0, PLATE_HALF)
    points = [p for m in layout.motors for p in footprint(m)]
    # The outline's top runs square across the wrist plate's face, so the rim meets it square.
    wide = max([PLATE_HALF, *(abs(float(p[0])) for p in points)])
    points += [(-wide, FACE_Y + 10.0), (wide, FACE_Y + 10.0)]
    points += [(-PLATE_HALF, PLATE_BOTTOM - 3.0), (PLATE_HALF, PLATE_BOTTOM - 3.0),
               (-plate_half, back), (plate_half, back)]  # fmt: skip
    hull = manifold3d.CrossSection.hull_points(np.asarray(points, dtype=float))
    # A little outside every track and plate corner, so none touches the rim along an edge
    # (a solid that touches itself along an edge does not survive an STL file whole).
    return hull.offset(1.0, manifold3d.JoinType.Round)


def _guide_cutter() -> Solid:
    """The slot under the palm's cable hole, its long edges rounded on the servos' side."""
    s, r = BOX.guide_slot, BOX.guide_radius
    slot = solids.box((-s, PLATE_BOTTOM - 1.0, -SLOT_HALF_Z), (s, FACE_Y + 1.0, SLOT_HALF_Z))
    flare = solids.box(
        (-(s + r), PLATE_BOTTOM - 1.0, -SLOT_HALF_Z), (s + r, PLATE_BOTTOM + r, SLOT_HALF_Z)
    )
    edges = [
        solids.cylinder(
            (side * (s + r), PLATE_BOTTOM + r, -SLOT_HALF_Z - 1.0),
            (side * (s + r), PLATE_BOTTOM + r, SLOT_HALF_Z + 1.0),
            r,
            96,
        )
        for side in (-1, 1)
    ]
    return solids.union([slot, solids.subtract(flare, edges)])


def wrist_holes() -> list[tuple[float, float]]:
    """(x, z) of the four screws through the wrist plate into the palm's inserts."""
    across, through = D.mount_hole_spacing
    return [(sx * across / 2, sz * through / 2) for sx in (-1, 1) for sz in (-1, 1)]


def _flange_features(flange: Flange, back: float) -> tuple[list[Solid], list[Solid]]:
    """(added, cut) for the arm's flange on the back plate's outer face at y = back - plate."""
    outer = back - BOX.back_plate
    zc = flange_centre_z(flange)
    cut, added = [], []
    for k in range(flange.screws):
        a = math.radians(45.0 + 360.0 * k / flange.screws)
        x, z = flange.pitch_circle / 2 * math.cos(a), zc + flange.pitch_circle / 2 * math.sin(a)
        cut.append(solids.cylinder((x, outer - 5.0, z), (x, back + 1.0, z), flange.clearance / 2))
    if flange.pin:
        x, z = flange.pitch_circle / 2, zc
        cut.append(solids.cylinder((x, outer - 5.0, z), (x, outer + 6.0, z), flange.pin / 2 + 0.05))
    if flange.spigot:
        added.append(
            solids.cylinder(
                (0.0, outer - flange.spigot_height, zc), (0.0, outer + 0.01, zc), flange.spigot / 2
            )
        )
    return added, cut


def box_solid(layout: BoxLayout, flange: Flange) -> Solid:
    outline = _outline(layout, flange)
    # The floor and rim as one block with its inside cut out: no two faces that only touch.
    outer = outline.offset(BOX.wall, manifold3d.JoinType.Round)
    block = outer.extrude(RIM_TOP - FLOOR_BOTTOM).translate([0.0, 0.0, FLOOR_BOTTOM])
    inside = outline.extrude(RIM_TOP - FLOOR_TOP + 1.0).translate([0.0, 0.0, FLOOR_TOP])
    shell = block - inside
    back = back_plate_y(layout)
    zc = flange_centre_z(flange)
    half = max(flange.outer / 2 + 4.0, PLATE_HALF)
    back_plate = solids.box(
        (-half, back - BOX.back_plate, min(FLOOR_BOTTOM, zc - half)),
        (half, back + 0.01, max(RIM_TOP, zc + half)),
    )
    wrist = solids.box((-PLATE_HALF, PLATE_BOTTOM, FLOOR_BOTTOM), (PLATE_HALF, FACE_Y, RIM_TOP))
    pieces = [shell, back_plate, wrist]
    cuts = [_guide_cutter()]
    for x, z in wrist_holes():
        cuts.append(solids.cylinder((x, PLATE_BOTTOM - 1, z), (x, FACE_Y + 1, z), M3_CLEARANCE / 2))
    rail_in = SERVO.width / 2 + BOX.slide_clearance
    for m in layout.motors:
        near, far = _near_far(m)
        near, far = near - 1.0, far + m.travel + 1.0
        lo, hi = strap_span(m.travel)
        for sign in (-1, 1):
            w0, w1 = sorted((sign * rail_in, sign * (rail_in + BOX.rail_width)))
            pieces.append(_motor_box((near, w0, -0.01), (far, w1, BOX.rail_height), m))
            p0, p1 = sorted((sign * rail_in, sign * (rail_in + BOX.post)))
            top = SERVO.depth - BOX.strap_gap
            pieces.append(_motor_box((lo, p0, -0.01), (hi, p1, top), m))
            centre = _placed(solids.cylinder(((lo + hi) / 2, (p0 + p1) / 2, top - INSERT_DEPTH),
                                             ((lo + hi) / 2, (p0 + p1) / 2, top + 1.0),
                                             INSERT_HOLE / 2), m.frame())  # fmt: skip
            cuts.append(centre)
    added, flange_cuts = _flange_features(flange, back)
    body = solids.union([*pieces, *added])
    keep = solids.box((-1000.0, -1000.0, -1000.0), (1000.0, FACE_Y, 1000.0))
    return solids.subtract(body ^ keep, [*cuts, *flange_cuts])


def strap_solid(m: MotorPlace) -> Solid:
    lo, hi = strap_span(m.travel)
    half = SERVO.width / 2 + BOX.slide_clearance + BOX.post
    bar = solids.box((lo, -half, SERVO.depth), (hi, half, SERVO.depth + BOX.strap_bar))
    centre = SERVO.width / 2 + BOX.slide_clearance + BOX.post / 2
    holes = [
        solids.cylinder(
            ((lo + hi) / 2, s * centre, SERVO.depth - 1.0),
            ((lo + hi) / 2, s * centre, SERVO.depth + BOX.strap_bar + 1.0),
            M3_CLEARANCE / 2,
        )
        for s in (-1, 1)
    ]
    return _placed(solids.subtract(bar, holes), m.frame())


def spool_solid(m: MotorPlace, layout: BoxLayout) -> tuple[Solid, float]:
    """The spool on the servo's horn, in the wrist frame at rest: a groove per cable, each
    with its anchor channel and knot pocket, and the horn's screw holes."""
    cables = [cable_path(m, side) for side in ("flexor", "extensor")]
    turn = screw_turn(m)
    centre = m.spool_at(0.0)
    top = layout.spool_top(m)
    body = solids.cylinder((*centre, HORN_FACE), (*centre, top), BOX.spool_flange, 96)
    cuts = []
    for cable in cables:
        z = float(cable.path[0, 2])
        half = BOX.groove_width / 2
        ring = solids.subtract(
            solids.cylinder((*centre, z - half), (*centre, z + half), BOX.spool_flange + 1.0, 96),
            [solids.cylinder((*centre, z - 1.0), (*centre, z + 1.0), GROOVE_RADIUS, 96)],
        )  # fmt: skip
        cuts.append(ring)
        pocket_lead = cable.path[:2]
        cuts.append(solids.cylinder(pocket_lead[0], pocket_lead[1], BOX.anchor_channel / 2, 16))
        channel = cable.path[1 : cable.anchor_points + 2]
        # An open slot from the groove down to the channel: the cable is laid in from the
        # groove, and no knife edge is left where the channel leaves the groove.
        reach = GROOVE_RADIUS + 0.5
        outward = [centre + (p[:2] - centre) * reach / np.linalg.norm(p[:2] - centre)
                   for p in channel]  # fmt: skip
        cuts += [
            solids.hull(np.vstack([_post(q, z) for q in (channel[i][:2], channel[i + 1][:2],
                                                        outward[i], outward[i + 1])]))
            for i in range(len(channel) - 1)
        ]  # fmt: skip
        knot = cable.path[0]
        cuts.append(solids.cylinder((knot[0], knot[1], z - 1.0), (knot[0], knot[1], top + 1.0),
                                    BOX.knot_pocket / 2, 24))  # fmt: skip
    for x, y in screw_points(turn) + centre:
        cuts.append(
            solids.cylinder((x, y, HORN_FACE - 1.0), (x, y, top + 1.0), M2_CLEARANCE / 2, 16)
        )
    return solids.subtract(body, cuts), turn


def _post(at: np.ndarray, z: float) -> np.ndarray:
    """The points of a short upright cylinder as tall as a cable's groove, a little wider than
    its anchor channel."""
    half = BOX.groove_width / 2 - 0.1  # inside the groove's faces, never flush with them
    # Wider than the channel, so the slot's and the channel's surfaces never run tangent: where
    # they did, the spool kept a wall of no thickness (an edge in four faces once written).
    radius = BOX.anchor_channel / 2 + 0.05
    x, y = float(at[0]), float(at[1])
    post = solids.cylinder((x, y, z - half), (x, y, z + half), radius, 12)
    return _vertices(post)


def box_solids(layout: BoxLayout, flange: Flange) -> BoxSolids:
    spools = [spool_solid(m, layout) for m in layout.motors]
    return BoxSolids(
        box_solid(layout, flange),
        tuple(strap_solid(m) for m in layout.motors),
        tuple(s for s, _ in spools),
        tuple(t for _, t in spools),
    )
