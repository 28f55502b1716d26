"""Where the motor box sits against the hand.

The fan (``box_layout``) is laid out in the box's own frame, its wrist plate under the palm's
wrist face. Where nothing of the hand reaches below the wrist face within the box's reach, the
box's frame is the wrist's (the paper's hands). Where the hand does (palm cells beside and below
the wrist, fingers pointing down), the box moves into a **tier behind the palm**: shifted back
(-z) until it clears the whole hand at rest, and down (-y) by a short **neck**. The neck's top
plate screws to the wrist face with the palm's four screws; inside it every cable takes the same
S-bend in the (y, z) plane (two concentric quarter turns about x, never tighter than the guide's
radius) from its plane in the palm's cable hole to the same plane in the box behind.

Everything of the neck stays inside the wrist's own column (|x| < 19.5 mm, the cell under the
wrist that the grammar keeps clear for the mount), within ``NECK_DROP`` below the wrist face.
:func:`neck_blocked_by` says which part of a design reaches into it: the one physical limit of
the tier, refused before any build (``parts/fitting_steps``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import manifold3d
import numpy as np
from numpy.typing import NDArray

from handloom.parts import solids
from handloom.parts.box_layout import FACE_Y, LOWEST_PLANE
from handloom.parts.component_geometry import PALM_Z
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.motor_specs import BOX
from handloom.parts.solids import Solid

Vec = NDArray[np.float64]
NECK_PLATE = 8.0  # the neck's top plate, which the palm's wrist face screws to
NECK_HALF_X = 19.5  # the top plate's half width: inside the wrist's own 40 mm face
NECK_BODY_HALF_X = 8.0  # the neck below its plate, narrow so the screws' heads stay clear
TIER_GAP = 3.0  # between the hand at rest and the box behind it
JOG_RADIUS = BOX.guide_radius  # the innermost cable's bend in the neck
TOP_PLANE, BOTTOM_PLANE = -LOWEST_PLANE, LOWEST_PLANE  # the widest bundle any layout makes
JOG_SPREAD = TOP_PLANE - BOTTOM_PLANE
JOG_LEAD = 1.0  # straight from the box's wrist plate into the first bend
# From the box's wrist face to the palm's: the lead, the two bends, 1 mm straight, the plate.
NECK_DROP = JOG_LEAD + 2 * JOG_RADIUS + JOG_SPREAD + 1.0 + NECK_PLATE
CHANNEL_MARGIN = BOX.cable_radius + 0.4  # the channel's walls from the outermost cables
ARC_STEP = 0.5


@dataclass(frozen=True)
class BoxMount:
    """The box's frame in the wrist's: moved ``drop`` mm down (-y) and ``depth`` mm back (-z);
    both 0 for a box right under the wrist face, in the palm's plane."""

    drop: float = 0.0
    depth: float = 0.0

    @property
    def tiered(self) -> bool:
        return self.depth > 0.0

    def matrix(self) -> Vec:
        """Box frame → wrist frame."""
        out = np.eye(4)
        out[1, 3], out[2, 3] = -self.drop, -self.depth
        return out


IN_PLANE = BoxMount()


def _quarter(centre: tuple[float, float], radius: float, start: float, turn: float) -> list[Vec]:
    steps = max(2, math.ceil(abs(turn) * radius / ARC_STEP) + 1)
    angles = start + np.linspace(0.0, turn, steps)
    return [np.array(centre) + radius * np.array([math.cos(a), math.sin(a)]) for a in angles]


def _jog_yz(z: float, depth: float, start: float, end: float) -> list[Vec]:
    """(y, z) of a cable in plane ``z`` from y = ``start`` (in the box, at z - depth) through
    the neck's S-bend to y = ``end`` (at z). Every cable bends about the same two centres, so
    the bundle keeps its spacing; the plane at the bundle's top (bottom) bends at
    ``JOG_RADIUS`` in the first (second) turn, the others wider."""
    y0 = FACE_Y - NECK_DROP + JOG_LEAD
    low = TOP_PLANE - depth + JOG_RADIUS  # the first turn's centre (z)
    high = BOTTOM_PLANE - JOG_RADIUS  # the second turn's
    r1, r2 = low - (z - depth), z - high
    points = [np.array([start, z - depth])]
    points += _quarter((y0, low), r1, -math.pi / 2, math.pi / 2)
    points += _quarter((y0 + r1 + r2, high), r2, math.pi, -math.pi / 2)
    points.append(np.array([end, z]))
    return points


def jog_path(x: float, z: float, mount: BoxMount) -> Vec:
    """The cable at ``x`` in plane ``z`` through the neck, from the box's wrist face to the
    palm's (wrist frame), or nothing for a box in the palm's plane."""
    if not mount.tiered:
        return np.zeros((0, 3))
    yz = _jog_yz(z, mount.depth, FACE_Y - mount.drop, FACE_Y)
    return np.array([[x, y, zz] for y, zz in yz])


def min_depth() -> float:
    """The least tier depth the neck's two bends need."""
    return 2 * JOG_RADIUS + JOG_SPREAD + 1.0


def _channel(mount: BoxMount) -> Solid:
    """The neck's cable channel: the band between the bundle's outermost planes, widened by
    the margin, swept through the S-bend, as wide across (x) as the guide's slot."""
    m = CHANNEL_MARGIN
    # Past the neck's bottom face (FACE_Y - drop - 1), never flush with it: a cut that ends in
    # a face of the solid leaves that face touching itself.
    below = FACE_Y - mount.drop - 2.0
    upper = _jog_yz(TOP_PLANE + m, mount.depth, below, FACE_Y + 1.0)
    lower = _jog_yz(BOTTOM_PLANE - m, mount.depth, below, FACE_Y + 1.0)
    outline = np.array([*upper, *lower[::-1]])
    section = manifold3d.CrossSection([outline.tolist()], manifold3d.FillRule.NonZero)
    half = BOX.guide_slot + 0.1
    band = manifold3d.Manifold.extrude(section, 2 * half).translate([0.0, 0.0, -half])
    # (y, z, x) → (x, y, z)
    return band.transform([[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


def neck_solid(mount: BoxMount, screw_holes: list[tuple[float, float]]) -> Solid:
    """The neck in the wrist frame: its top plate (with the palm's screw holes at (x, z)) and
    the narrow body down to the box's wrist plate, the cable channel cut through both."""
    plate = solids.box((-NECK_HALF_X, FACE_Y - NECK_PLATE, -PALM_Z), (NECK_HALF_X, FACE_Y, PALM_Z))
    bottom = BOTTOM_PLANE - mount.depth - CHANNEL_MARGIN - D.min_wall - 2.0
    body = solids.box(
        (-NECK_BODY_HALF_X, FACE_Y - mount.drop - 1.0, bottom),
        (NECK_BODY_HALF_X, FACE_Y - NECK_PLATE + 0.01, TOP_PLANE + CHANNEL_MARGIN + 3.0),
    )
    holes = [
        solids.cylinder((x, FACE_Y - NECK_PLATE - 1.0, z), (x, FACE_Y + 1.0, z), 3.4 / 2)
        for x, z in screw_holes
    ]
    return solids.subtract(solids.union([plate, body]), [_channel(mount), *holes])


# What of the hand the neck needs clear, in the wrist frame: (lo, hi) of x and y.
NECK_KEEP = ((-NECK_HALF_X, FACE_Y - NECK_DROP - 1.0), (NECK_HALF_X, FACE_Y))


def neck_blocked_by(boxes: dict[str, tuple[Vec, Vec]]) -> str | None:
    """The first part (by name, with its cage's bounds in the wrist frame) that reaches into
    the column under the wrist face the neck needs, or None."""
    (x0, y0), (x1, y1) = NECK_KEEP
    for name, (lo, hi) in boxes.items():
        if lo[0] < x1 - 1e-6 and hi[0] > x0 + 1e-6 and lo[1] < y1 - 1e-6 and hi[1] > y0 + 1e-6:
            return name
    return None
