"""The palm components: grid cells (the wrist, which mounts on the motor box, and connectors)
and the knuckles, with or without adduction, that fingers grow from."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from handloom.grammar.palm_grid import DIRECTION, Side
from handloom.parts import solids
from handloom.parts.cage import box_cell
from handloom.parts.component_geometry import (
    CAGE_HALF,
    HALF,
    PALM_HALF,
    PALM_Z,
    WALL_AT_PIN,
    Point,
    as_point,
    cut_channels,
    face_vertices,
    make_channel,
    make_port,
)
from handloom.parts.component_model import (
    Channel,
    ComponentModel,
    Kinematics,
    Lane,
    Piece,
    Port,
    Route,
)
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.finger_components import _clevis, joint_reach

# -- palm cells ----------------------------------------------------------------------------------

SIDE_NORMAL: dict[Side, NDArray[np.float64]] = {
    side: np.array([dx, dy, 0.0]) for side, (dx, dy) in DIRECTION.items()
}
PALM_SIDES: tuple[Side, ...] = ("up", "down", "left", "right")


def _palm_cell_ports(cells: NDArray[np.int64], sides: dict[Side, str]) -> dict[str, Port]:
    face_of = {"up": "+y", "down": "-y", "left": "-x", "right": "+x"}
    return {
        name: make_port(
            SIDE_NORMAL[side] * PALM_HALF,
            SIDE_NORMAL[side],
            face_vertices(0, face_of[side], cells),
            face_vertices(0, face_of[side], cells),
        )
        for side, name in sides.items()
    }


def _hollow_route(
    walls: dict[str, tuple[Point, Point]],
) -> Callable[[str, str | None, Lane | None], Route]:
    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        assert exit is not None
        outer_in, inner_in = walls[entry]
        outer_out, inner_out = walls[exit]
        return Route((outer_in, inner_in, inner_out, outer_out))

    return route


def palm_cell(component: str, mount: bool) -> ComponentModel:
    """A palm connector, or with ``mount`` the wrist: a hollow box with a bushing hole in each
    wall (the wrist's down wall is its mounting face instead)."""
    cage = box_cell((-PALM_HALF, -PALM_HALF, -CAGE_HALF), (PALM_HALF, PALM_HALF, CAGE_HALF))
    knit = box_cell((-PALM_HALF, -PALM_HALF, -PALM_Z), (PALM_HALF, PALM_HALF, PALM_Z))
    cells = np.arange(8)[None, :]
    names: dict[Side, str] = {s: s for s in PALM_SIDES}
    is_mount = {s: mount and s == "down" for s in PALM_SIDES}
    walls: dict[str, tuple[Point, Point]] = {}
    for side in PALM_SIDES:
        n = SIDE_NORMAL[side]
        thickness = D.mount_wall if is_mount[side] else D.palm_wall
        outer, inner = n * PALM_HALF, n * (PALM_HALF - thickness)
        walls[names[side]] = (as_point(outer), as_point(inner))

    def pieces(channels: tuple[Channel, ...]) -> list[Piece]:
        w, skin = D.palm_wall, D.palm_skin
        lo_y = -PALM_HALF + (D.mount_wall if mount else w)
        cavity = solids.box(
            (-PALM_HALF + w, lo_y, -PALM_Z + skin), (PALM_HALF - w, PALM_HALF - w, PALM_Z - skin)
        )
        holes = []
        for side in PALM_SIDES:
            n = SIDE_NORMAL[side]
            radius = (D.mount_cable_hole if is_mount[side] else D.bushing_hole) / 2
            holes.append(solids.cylinder(n * (PALM_HALF - 8), n * (PALM_HALF + 1), radius))
        if mount:
            across, through = D.mount_hole_spacing
            for sx in (-1, 1):
                for sz in (-1, 1):
                    p = (sx * across / 2, 0.0, sz * through / 2)
                    holes.append(
                        solids.cylinder(
                            (p[0], -PALM_HALF - 1, p[2]),
                            (p[0], -PALM_HALF + 8, p[2]),
                            D.mount_hole / 2,
                        )
                    )
        shell = solids.box((-PALM_HALF, -PALM_HALF, -PALM_Z), (PALM_HALF, PALM_HALF, PALM_Z))
        return [Piece("body", solids.subtract(shell, [cavity, *holes]))]

    return ComponentModel(
        component=component,
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=_palm_cell_ports(cells, names),
        build_pieces=pieces,
        route=_hollow_route(walls),
        hollow=True,
        thinnest_wall=(D.palm_skin, D.palm_skin),
    )


# -- knuckles ------------------------------------------------------------------------------------

KNUCKLE_LENGTH = D.palm_pitch


def _frustum(
    palm_half: float, finger_half: float, z_half: float, length: float
) -> NDArray[np.float64]:
    return np.array(
        [
            [(palm_half, finger_half)[v] * (1 if u else -1), v * length, z_half * (1 if w else -1)]
            for w in (0, 1)
            for v in (0, 1)
            for u in (0, 1)
        ]
    )


def _half_width(y: float) -> float:
    """The printed knuckle's half width at distance y from the palm face."""
    return PALM_HALF + (HALF - PALM_HALF) * y / KNUCKLE_LENGTH


def _section(y: float, inset: float = 0.0, z_inset: float = 0.0) -> list[Point]:
    hw, hz = _half_width(y) - inset, PALM_Z - z_inset
    return [(sx * hw, y, sz * hz) for sx in (-1, 1) for sz in (-1, 1)]


def knuckle(component: str, adduction: bool, locked: bool) -> ComponentModel:
    """A finger socket on a palm cell: a tapered hollow shell from the palm cell's face (40 mm wide)
    to the finger's section (20 mm). The adduction knuckle adds a pin about the palm normal."""
    length = KNUCKLE_LENGTH
    cage = _frustum(PALM_HALF, CAGE_HALF, CAGE_HALF, length)
    knit = _frustum(PALM_HALF, HALF, PALM_Z, length)
    cells = np.arange(8)[None, :]
    ports = {
        "palm": make_port(
            np.zeros(3),
            np.array([0.0, -1.0, 0.0]),
            face_vertices(0, "-y", cells),
            face_vertices(0, "-y", cells),
        ),
        "finger": make_port(
            np.array([0.0, length, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            face_vertices(0, "+y", cells),
            face_vertices(0, "+y", cells),
        ),
    }
    skin = D.palm_skin
    moving = adduction and not locked
    pivot = D.knuckle_pivot
    if moving:  # the socket's far wall stays out of reach of the turning tongue
        far_wall = (pivot - joint_reach() - 3.0, pivot - joint_reach())
    else:
        far_wall = (length - D.knuckle_wall, length)
    anchor_y = length - D.anchor_depth

    def pieces(channels: tuple[Channel, ...]) -> list[Piece]:
        shell_end = far_wall[1]
        outer = solids.hull(_section(0.0) + _section(shell_end))
        # The hollow rises toward its far end, where the cables reach their lanes.
        far_skin = D.knuckle_skin
        cavity = solids.hull(
            _section(skin, skin, skin) + _section(far_wall[0], far_skin + 1.0, far_skin)
        )
        hole = solids.cylinder((0.0, -1.0, 0.0), (0.0, skin + 1.0, 0.0), D.bushing_hole / 2)
        socket = solids.subtract(outer, [cavity, hole])
        if not moving:
            return [Piece("body", cut_channels(socket, channels))]
        parts = {p.label: p.solid for p in _clevis(length, pivot, "z", False)(())}
        # The joint's plates above the socket instead of its bar.
        plates = solids.subtract(
            parts["proximal"],
            [solids.box((-HALF - 1, -1.0, -HALF - 1), (HALF + 1, shell_end - 0.5, HALF + 1))],
        )
        proximal = solids.union([socket, plates])
        return [
            Piece("proximal", cut_channels(proximal, channels)),
            Piece("pin", parts["pin"]),
            Piece("distal", cut_channels(parts["distal"], channels)),
        ]

    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        start: tuple[Point, Point] = ((0.0, 0.0, 0.0), (0.0, skin, 0.0))
        if exit is None:  # the knuckle's own cable: anchored in the rotor, beside the pin
            assert lane is not None
            x, z = lane
            a: Point = (x, far_wall[0], z)
            b: Point = (x, anchor_y, z)
            return Route((*start, a, b), (make_channel(a, b, anchor=True),))
        assert lane is not None
        x, z = lane
        a = (x, far_wall[0], z)
        b = (x, length, z)
        return Route((*start, a, b), (make_channel(a, b),))

    return ComponentModel(
        component=component,
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=ports,
        build_pieces=pieces,
        route=route,
        thinnest_wall=(D.knuckle_skin, WALL_AT_PIN if moving else D.knuckle_skin),
        kinematics=Kinematics(
            "knuckle adduction",
            np.array([0.0, pivot, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            D.knuckle_range,
        )
        if moving
        else None,
    )
