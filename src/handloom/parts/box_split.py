"""A motor box too large for the printer, cut into pieces that each fit, pinned together.

The first cut is at x = 0, through the middle of the wrist plate and the back plate, with two
dowel pins across it in each plate (the palm's four screws and the arm's flange screws then
hold the two middle pieces). A box that still does not fit is cut again on each side
**between two neighbouring tracks**: from the rim along the line halfway between them, toward
the guide, to just short of the tracks' near ends, then round them (an arc about the guide's
edge) and straight out of the box's open top beside the wrist plate. Such a cut crosses only
the floor, never a rail, a post or a plate, and so leaves no sliver where a wall meets it at a
slant. Each cut is pinned through **feet** under the floor: blocks that straddle the cut, as
thick as a pin needs, two on its straight part and one on its arc; the outer pieces are held by
their pins and a drop of epoxy in each hole.

A box behind the palm stands on a neck that reaches forward (+z in the box's frame) to the
palm's wrist face; behind a tall hand the neck is longer than the printer (``random --size 40
--seed 21``: 252 mm, the box 316 mm deep with it). Its straight part is then cut **across**,
at planes z = constant, as few as fit: the lowest just above the box's rim, so the box's pieces
keep their height, the others evenly up the neck. Each such cut is pinned through two **lugs**,
blocks on the neck's two sides (inside the wrist's column the hand keeps clear) with a dowel
pin along the neck in each.
"""

from __future__ import annotations

import math
from itertools import combinations, pairwise

import manifold3d
import numpy as np

from handloom.errors import HandloomError
from handloom.parts import solids
from handloom.parts.box_layout import FACE_Y, PLATE_BOTTOM, BoxLayout, footprint, lip_centre
from handloom.parts.box_mount import (
    IN_PLANE,
    NECK_BODY_HALF_X,
    NECK_HALF_X,
    NECK_PLATE,
    BoxMount,
)
from handloom.parts.box_solids import (
    FLOOR_BOTTOM,
    PLATE_HALF,
    RIM_TOP,
    SLOT_HALF_Z,
    back_plate_y,
    flange_centre_z,
)
from handloom.parts.checks import lay_flat
from handloom.parts.component_geometry import PALM_Z
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.dimensions import Printer
from handloom.parts.motor_specs import BOX, SERVO, Flange
from handloom.parts.print_parts import to_trimesh
from handloom.parts.solids import Solid

Vec = np.ndarray
FOOT_HEIGHT = 6.0  # below the floor: a pin's hole with a wall above and below it
FOOT_WIDTH = 10.0  # along the cut
TRACK_CLEARANCE = 1.0  # the cut from any track's outline, at the least
BIG = 1000.0
# A lug beside the neck: from inside its body's side out to the wrist column's edge, 1 mm in.
LUG_X = (NECK_BODY_HALF_X - 0.5, NECK_HALF_X - 1.0)
LUG_HALF = D.split_pin_length / 2 + D.split_pin_hole_extra + 3.0  # along the neck, each way
LUG_GAP = 2.0  # from the box's rim and from the neck's top plate
MOST_NECK_CUTS = 4


class BoxSplitError(HandloomError):
    """The motor box does not fit the printer even cut into pieces."""


def split_points(layout: BoxLayout, flange: Flange) -> list[tuple[float, float]]:
    """(y, z) of the dowel pins across the cut at x = 0: two in the back plate beyond the
    flange's screws, two in the wrist plate below its cable slot."""
    back = back_plate_y(layout) - BOX.back_plate / 2
    zc = flange_centre_z(flange)
    reach = max(flange.pitch_circle / 2 + 6.0, 14.0)
    wrist = PLATE_BOTTOM + BOX.wrist_plate / 2
    return [(back, zc - reach), (back, zc + reach), (wrist, FLOOR_BOTTOM + 8.0),
            (wrist, (FLOOR_BOTTOM - SLOT_HALF_Z) / 2)]  # fmt: skip


def _pin_across(at: Vec, normal: Vec, z: float) -> tuple[Solid, Solid]:
    """A dowel pin across a cut at ``at`` (x, y), along the cut's ``normal``, and its hole."""
    depth = D.split_pin_length / 2 + D.split_pin_hole_extra
    half = D.split_pin_length / 2
    a, b = (np.array([*(at + s * normal), z]) for s in (-1, 1))
    c = np.array([*at, z])
    hole = solids.cylinder(c + (a - c) * depth / 1.0, c + (b - c) * depth / 1.0,
                           D.split_pin_hole_diameter / 2)  # fmt: skip
    pin = solids.cylinder(c + (a - c) * half, c + (b - c) * half, D.split_pin_diameter / 2)
    return pin, hole


def _pin_along(centre: Vec, axis: Vec) -> tuple[Solid, Solid]:
    """A dowel pin centred on ``centre`` along the unit ``axis``, and its hole."""
    depth = D.split_pin_length / 2 + D.split_pin_hole_extra
    half = D.split_pin_length / 2
    hole = solids.cylinder(centre - depth * axis, centre + depth * axis,
                           D.split_pin_hole_diameter / 2)  # fmt: skip
    pin = solids.cylinder(centre - half * axis, centre + half * axis, D.split_pin_diameter / 2)
    return pin, hole


def neck_lugs(mount: BoxMount, z: float) -> list[tuple[Solid, Solid, Solid]]:
    """The two lugs, one each side of the neck, straddling its cut at ``z`` (box frame): the
    block, its pin along the neck, the pin's hole. They stay in the y span of the neck's body,
    clear of the wrist plate below and the neck's top plate above."""
    y0, y1 = FACE_Y + 0.5, FACE_Y + mount.drop - NECK_PLATE - 1.0
    found = []
    for side in (-1, 1):
        x0, x1 = sorted(side * x for x in LUG_X)
        block = solids.box((x0, y0, z - LUG_HALF), (x1, y1, z + LUG_HALF))
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2, z])
        found.append((block, *_pin_along(centre, np.array([0.0, 0.0, 1.0]))))
    return found


def neck_cuts(mount: BoxMount, count: int) -> tuple[float, ...] | None:
    """Where ``count`` cuts across a tiered box's neck go (z in the box's frame): the first
    just above the rim, the rest evenly up to the top plate; None where its straight part has
    no room for them (a lug's length from the rim and from the plate)."""
    lowest = RIM_TOP + LUG_HALF + LUG_GAP
    highest = mount.depth - PALM_Z - LUG_HALF - LUG_GAP  # the top plate's back face is at -PALM_Z
    if not mount.tiered or count < 1 or highest < lowest:
        return None
    step = (mount.depth + PALM_Z - lowest) / count
    cuts = tuple(lowest + k * step for k in range(count))
    return cuts if cuts[-1] <= highest else None


def _foot(at: Vec, normal: Vec) -> tuple[Solid, Solid, Solid]:
    """A foot under the floor straddling a cut at ``at``: the block, its pin, the pin's hole."""
    along = np.array([-normal[1], normal[0]])
    half = D.split_pin_length / 2 + D.split_pin_hole_extra + 3.0
    corners = [at + sn * half * normal + sa * FOOT_WIDTH / 2 * along
               for sn in (-1, 1) for sa in (-1, 1)]  # fmt: skip
    points = [[*c, z] for c in corners for z in (FLOOR_BOTTOM - FOOT_HEIGHT, FLOOR_BOTTOM + 0.01)]
    pin, hole = _pin_across(at, normal, FLOOR_BOTTOM - FOOT_HEIGHT / 2 + 1.0)
    return solids.hull(np.array(points)), pin, hole


def _sector(
    side: int, angle: float, inner: float
) -> tuple[manifold3d.CrossSection, list[tuple[Vec, Vec]]]:
    """The floor beyond the cut between two tracks of ``side``: the region past the line at
    ``angle`` (degrees from straight down, about the guide's edge), outside the arc of radius
    ``inner`` and on out of the box's top; and where its feet go ((x, y), normal)."""
    lip = lip_centre(side)

    def at(a: float, r: float) -> Vec:
        t = math.radians(a)
        return np.asarray(lip + r * np.array([side * math.sin(t), -math.cos(t)]))

    arc = [at(a, inner) for a in np.linspace(angle, 95.0, 12)]
    top = FACE_Y + 50.0
    outline = [at(angle, BIG), *arc, np.array([arc[-1][0], top]), np.array([side * BIG, top]),
               np.array([side * BIG, -BIG])]  # fmt: skip
    if side > 0:
        outline = outline[::-1]
    region = manifold3d.CrossSection([np.array(outline).tolist()], manifold3d.FillRule.NonZero)
    t = math.radians(angle)
    radial = np.array([side * math.sin(t), -math.cos(t)])
    normal = np.array([-radial[1], radial[0]]) * side
    middle = math.radians((angle + 95.0) / 2)
    feet = [(at(angle, inner + f), normal) for f in (12.0, 45.0)]
    feet.append((at((angle + 95.0) / 2, inner), np.array([side * math.sin(middle),
                                                         -math.cos(middle)])))  # fmt: skip
    return region, feet


def _cut_angles(layout: BoxLayout, side: int) -> list[float]:
    """The angles halfway between neighbouring tracks of ``side``, from the guide outward."""
    angles = sorted(m.angle for m in layout.motors if m.side == side)
    return [(a + b) / 2 for a, b in pairwise(angles)]


def _inner_radius(layout: BoxLayout) -> float:
    """Just short of the tracks' near ends."""
    return layout.radius - SERVO.horn_from_end - 1.0 - 2.0


def _clear(region: manifold3d.CrossSection, layout: BoxLayout, flange: Flange) -> bool:
    """Does the cut's region keep off every track but those wholly inside it, and off both
    plates?"""
    grown = region.offset(TRACK_CLEARANCE, manifold3d.JoinType.Round)
    shrunk = region.offset(-TRACK_CLEARANCE, manifold3d.JoinType.Round)
    for motor in layout.motors:
        track = manifold3d.CrossSection([footprint(motor).tolist()], manifold3d.FillRule.NonZero)
        area = track.area()
        inside = (track ^ shrunk).area()
        touches = (track ^ grown).area()
        if touches > 1e-6 and abs(inside - area) > 1e-6:
            return False
    half = max(flange.outer / 2 + 4.0, PLATE_HALF)
    back = back_plate_y(layout) - BOX.back_plate - 20.0
    plates = manifold3d.CrossSection.square([2 * half, FACE_Y - back]).translate([-half, back])
    return bool((plates ^ grown).area() < 1e-6)


Pieces = tuple[list[tuple[str, Solid]], list[Solid]]


def _pieces(
    box: Solid,
    layout: BoxLayout,
    flange: Flange,
    cuts: dict[int, tuple[float, ...]],
    mount: BoxMount = IN_PLANE,
    across: tuple[float, ...] = (),
) -> Pieces:
    """The box cut at x = 0, on each side between the tracks at ``cuts[side]``'s angles
    (ascending), and across its neck at the heights ``across`` (ascending): named pieces from -x
    to +x, each side's neck pieces after it from the box up, and the pins."""
    feet, holes, pins = [], [], []
    for z in across:
        for block, pin, hole in neck_lugs(mount, z):
            feet.append(block)
            pins.append(pin)
            holes.append(hole)
    for y, z in split_points(layout, flange):
        pin, hole = _pin_across(np.array([0.0, y]), np.array([1.0, 0.0]), z)
        pins.append(pin)
        holes.append(hole)
    inner = _inner_radius(layout)
    regions: dict[int, list[manifold3d.CrossSection]] = {}
    for side, angles in cuts.items():
        regions[side] = []
        for angle in angles:
            region, spots = _sector(side, angle, inner)
            regions[side].append(region)
            for at, normal in spots:
                block, pin, hole = _foot(at, normal)
                feet.append(block)
                pins.append(pin)
                holes.append(hole)
    drilled = solids.subtract(solids.union([box, *feet]), holes)
    height = (FLOOR_BOTTOM - 100.0, 400.0)

    def prism(region: manifold3d.CrossSection) -> Solid:
        return manifold3d.Manifold.extrude(region, height[1] - height[0]).translate(
            [0.0, 0.0, height[0]]
        )

    named: dict[int, list[tuple[str, Solid]]] = {}
    for side, name in ((-1, "left"), (1, "right")):
        half = drilled ^ solids.box(
            (min(0, side) * BIG, -BIG, -BIG), (max(0, side) * BIG, BIG, BIG)
        )
        bands = [prism(r) for r in regions.get(side, [])]
        outward = []
        rest = half
        for k, band in enumerate(bands):
            piece = rest - band
            outward.append((name if k == 0 else f"{name}-{k + 1}", piece))
            rest = rest ^ band
        outward.append((name if not bands else f"{name}-{len(bands) + 1}", rest))
        named[side] = outward
    ordered = named[-1][::-1] + named[1]
    if not across:
        return ordered, pins
    cut_up: list[tuple[str, Solid]] = []
    necks: list[tuple[str, Solid]] = []
    for name, piece in ordered:
        bounds = [-BIG, *across, BIG]
        for k, (lo, hi) in enumerate(pairwise(bounds)):
            slab = piece ^ solids.box((-BIG, -BIG, lo), (BIG, BIG, hi))
            if slab.is_empty() or slab.volume() < 1.0:  # the outer pieces have no neck
                continue
            if k == 0:
                cut_up.append((name, slab))
            else:
                necks.append((f"{name}-neck" + (f"-{k}" if k > 1 else ""), slab))
    return cut_up + necks, pins


def split_box(
    box: Solid, layout: BoxLayout, flange: Flange, printer: Printer, mount: BoxMount = IN_PLANE
) -> tuple[list[tuple[str, Solid]], list[Solid]]:
    """The box cut into as few pieces as fit ``printer`` (two halves at x = 0 first; then
    between its tracks; then, on a neck too long for the printer, across the neck too), with
    the dowel pins that line them up: the named pieces from -x to +x, and the pins."""
    acrosses = [()] + [c for n in range(1, MOST_NECK_CUTS + 1) if (c := neck_cuts(mount, n))]
    inner = _inner_radius(layout)
    usable = {
        side: [
            a
            for a in _cut_angles(layout, side)
            if _clear(_sector(side, a, inner)[0], layout, flange)
        ]
        for side in (-1, 1)
    }
    tried = []
    for across in acrosses:
        for count in range(max(len(v) for v in usable.values()) + 1):
            for side_cuts in _choices(usable, count):
                pieces, pins = _pieces(box, layout, flange, side_cuts, mount, across)
                if all(lay_flat(to_trimesh(p), printer) is not None for _, p in pieces):
                    return pieces, pins
                tried.append(len(pieces))
    size = np.ptp(np.asarray(box.bounding_box()).reshape(2, 3), axis=0)
    where = "between its tracks" + (" and across its neck" if len(acrosses) > 1 else "")
    raise BoxSplitError(
        f"the motor box ({' × '.join(f'{v:.0f}' for v in size)} mm) does not fit the "
        f"{printer.name} even cut into {max(tried, default=2)} pieces {where}: "
        "choose a larger printer"
    )


def _choices(usable: dict[int, list[float]], count: int) -> list[dict[int, tuple[float, ...]]]:
    """Up to ``count`` cuts on each side, of those usable, the most even first."""
    found = []
    for left in combinations(usable[-1], min(count, len(usable[-1]))):
        for right in combinations(usable[1], min(count, len(usable[1]))):
            found.append({-1: left, 1: right})
    return found


__all__ = ["BoxSplitError", "neck_cuts", "neck_lugs", "split_box"]
