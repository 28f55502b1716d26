"""The 13 built-in components: cages, ports, knitting cells, print pieces and kinematics.

Each builder returns a :class:`ComponentModel` in the component's own frame; sizes come from
``dimensions.py``. Upper- and lower-case symbols share a model (a non-terminal renders as the part
it will become), so a partial design can be shown.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
from numpy.typing import NDArray

from handloom import solids
from handloom.cage import CELL_FACES, box_cell
from handloom.component_model import Channel, ComponentModel, Kinematics, Lane, Piece, Port, Route
from handloom.dimensions import DIMENSIONS as D
from handloom.frames import frame
from handloom.grid import DIRECTION, Side

Point = tuple[float, float, float]
Z = np.array([0.0, 0.0, 1.0])
HALF = D.finger_width / 2  # printed half-section of a finger
CAGE_HALF = D.cage_width / 2
PALM_HALF = D.palm_pitch / 2
PALM_Z = D.palm_thickness / 2
CHANNEL_R = D.channel_diameter / 2
START = -D.mating_overlap  # where a finger piece begins: just inside the part before it
PIN_HOLE_R = D.pin_hole_diameter / 2
PIN_R = D.pin_diameter / 2
# The designed walls around cable lanes: from a lane's channel to the surface, and to a pin hole.
WALL_AT_LANES = HALF - D.lane_offsets[1] - CHANNEL_R
WALL_AT_PIN = D.lane_offsets[0] - CHANNEL_R - PIN_HOLE_R


def _face(cell: int, name: str, cells: NDArray[np.int64]) -> tuple[int, int, int, int]:
    a, b, c, d = (int(cells[cell][i]) for i in CELL_FACES[name])
    return (a, b, c, d)


def _port(
    origin: NDArray[np.float64],
    y_axis: NDArray[np.float64],
    cage_face: tuple[int, int, int, int],
    knit_face: tuple[int, int, int, int],
) -> Port:
    return Port(frame(origin, y_axis, Z), cage_face, knit_face)


def _point(v: NDArray[np.float64]) -> Point:
    return (float(v[0]), float(v[1]), float(v[2]))


def _channel(start: Point, end: Point, anchor: bool = False) -> Channel:
    return Channel(start, end, anchor)


def _cut(solid: solids.Solid, channels: tuple[Channel, ...], extend: float = 1.0) -> solids.Solid:
    cutters = []
    for ch in channels:
        a, b = np.array(ch.start), np.array(ch.end)
        direction = (b - a) / np.linalg.norm(b - a)
        start = a - extend * direction
        end = b if ch.anchor else b + extend * direction
        cutters.append(solids.cylinder(start, end, CHANNEL_R, 12))
    return solids.subtract(solid, cutters)


# -- finger shafts: phalanx, solid, adapter, body, empty, tips ------------------------------------


def _shaft_cells(
    length: float,
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    cage = box_cell((-CAGE_HALF, 0.0, -CAGE_HALF), (CAGE_HALF, length, CAGE_HALF))
    knit = box_cell((-HALF, 0.0, -HALF), (HALF, length, HALF))
    return cage, np.arange(8)[None, :], knit


def _lane_route(
    length: float, anchor_at: float | None = None
) -> Callable[[str, str | None, Lane | None], Route]:
    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        assert lane is not None
        x, z = lane
        end_y = length if exit is not None else (anchor_at if anchor_at is not None else length)
        points: tuple[Point, ...] = ((x, 0.0, z), (x, end_y, z))
        return Route(points, (_channel(points[0], points[1], anchor=exit is None),))

    return route


def _finger_ports(length: float, cells: NDArray[np.int64], distal: bool) -> dict[str, Port]:
    ports = {
        "proximal": _port(
            np.zeros(3), np.array([0.0, -1.0, 0.0]), _face(0, "-y", cells), _face(0, "-y", cells)
        )
    }
    if distal:
        ports["distal"] = _port(
            np.array([0.0, length, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            _face(0, "+y", cells),
            _face(0, "+y", cells),
        )
    return ports


def shaft(component: str, length: float, tip: str | None = None) -> ComponentModel:
    """A straight finger part; ``tip`` ends it ("round", "square") or None leaves a distal port."""
    cage, cells, knit = _shaft_cells(length)

    def pieces(channels: tuple[Channel, ...]) -> list[Piece]:
        if tip == "round":
            neck = min(length / 2, 8.0)
            solid = solids.Manifold.batch_hull(
                [
                    solids.rounded_bar(START, neck, HALF),
                    solids.sphere((0.0, length - HALF, 0.0), HALF, D.circle_segments),
                ]
            )
        else:
            solid = solids.rounded_bar(START, length, HALF)
        return [Piece("body", _cut(solid, channels))]

    return ComponentModel(
        component=component,
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=_finger_ports(length, cells, distal=tip is None),
        build_pieces=pieces,
        route=_lane_route(length),
        thinnest_wall=(HALF, WALL_AT_LANES),
    )


# -- the pin joint -------------------------------------------------------------------------------


def joint_reach() -> float:
    """How far from the pin a square end's corner reaches, plus the print clearance: the
    moving part's nearest full section starts this far from the pin, so it can turn freely."""
    return float(np.hypot(D.joint_end, HALF)) + D.print_clearance


def _clevis(
    length: float, pivot: float, axis: str, locked: bool
) -> Callable[[tuple[Channel, ...]], list[Piece]]:
    """Pieces of a pin joint whose pin runs along ``axis`` ("x" flexes, "z" ab/adducts) at
    y = ``pivot``. The part before it holds two outer plates; the part after it a tongue
    between them; the pin goes through both with clearance. Plate and tongue ends are square,
    and the full sections on either side stay out of the corners' reach."""
    plate, gap, end = D.clevis_plate, D.print_clearance, D.joint_end
    inner = HALF - plate  # the plates' inner faces
    tongue = inner - gap
    reach = joint_reach()

    def across(lo: float, hi: float, y_lo: float, y_hi: float) -> solids.Solid:
        """A slab between lo and hi across the pin axis direction, full section otherwise."""
        if axis == "x":
            return solids.box((lo, max(y_lo, START), -HALF), (hi, y_hi, HALF))
        return solids.box((-HALF, max(y_lo, START), lo), (HALF, y_hi, hi))

    def pin_solid(radius: float, extra: float) -> solids.Solid:
        if axis == "x":
            return solids.cylinder((-HALF - extra, pivot, 0.0), (HALF + extra, pivot, 0.0), radius)
        return solids.cylinder((0.0, pivot, -HALF - extra), (0.0, pivot, HALF + extra), radius)

    def pieces(channels: tuple[Channel, ...]) -> list[Piece]:
        if locked:
            return [Piece("body", _cut(solids.rounded_bar(START, length, HALF), channels))]
        plates = [across(lo, hi, START, pivot + end) for lo, hi in ((-HALF, -inner), (inner, HALF))]
        proximal = solids.union([solids.rounded_bar(START, pivot - reach, HALF), *plates])
        distal = solids.union(
            [
                across(-tongue, tongue, pivot - end, length),
                solids.rounded_bar(pivot + reach, length, HALF),
            ]
        )
        hole = pin_solid(PIN_HOLE_R, 1.0)
        return [
            Piece("proximal", _cut(solids.subtract(proximal, [hole]), channels)),
            Piece("pin", pin_solid(PIN_R, 0.0)),
            Piece("distal", _cut(solids.subtract(distal, [hole]), channels)),
        ]

    return pieces


def finger_joint(locked: bool) -> ComponentModel:
    length, pivot = D.joint_length, D.joint_pivot
    cage, cells, knit = _shaft_cells(length)
    return ComponentModel(
        component="finger_joint",
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=_finger_ports(length, cells, distal=True),
        build_pieces=_clevis(length, pivot, "x", locked),
        route=_lane_route(length, anchor_at=length - D.anchor_depth),
        thinnest_wall=(HALF if locked else D.clevis_plate, WALL_AT_PIN),
        kinematics=None
        if locked
        else Kinematics(
            "pin flexion", np.array([0.0, pivot, 0.0]), np.array([1.0, 0.0, 0.0]), D.joint_range
        ),
    )


# -- the fork ------------------------------------------------------------------------------------


def _inset_hull(
    points: NDArray[np.float64], ends: list[NDArray[np.float64]], wall: float, skin: float
) -> NDArray[np.float64]:
    """The corners of the convex hull of ``points`` moved inward: faces facing one of ``ends``
    by ``wall``, every other face by ``skin`` (an exact inward offset of a convex solid)."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    equations = ConvexHull(points).equations.copy()  # n·x + d <= 0 inside
    for row in equations:
        facing_end = any(float(np.dot(row[:3], e)) > 0.999 for e in ends)
        row[3] += wall if facing_end else skin
    interior = points.mean(axis=0)
    return np.asarray(HalfspaceIntersection(equations, interior).intersections)


def _direction(alpha: float) -> NDArray[np.float64]:
    a = np.radians(alpha)
    return np.array([np.sin(a), np.cos(a)])


def _along(alpha: float) -> NDArray[np.float64]:
    a = np.radians(alpha)
    return np.array([np.cos(a), -np.sin(a)])


def fork_plan(
    branches: int, half: float = CAGE_HALF
) -> tuple[
    list[NDArray[np.float64]], list[tuple[int, int, int, int]], list[tuple[int, int]], list[float]
]:
    """The fork's cells in plan: points, cells as (u0v0, u1v0, u0v1, u1v1) point indices, each
    branch's distal edge (left point, right point) and each branch's angle (degrees, + right).

    One cell per branch: the middle branch's cell holds the proximal face; the others chain off its
    sides, each sharing a whole face with its neighbour, so no mating face meets a T-junction.
    """
    angles = [(i - (branches - 1) / 2) * D.fork_splay for i in range(branches)]
    middle = (branches - 1) // 2
    points: list[NDArray[np.float64]] = [np.array([-half, 0.0]), np.array([half, 0.0])]
    centre = D.fork_length * _direction(angles[middle])
    points += [centre - half * _along(angles[middle]), centre + half * _along(angles[middle])]
    cells: dict[int, tuple[int, int, int, int]] = {middle: (0, 1, 2, 3)}
    edges: dict[int, tuple[int, int]] = {middle: (2, 3)}
    inner_bottom, inner_top = 1, 3
    for i in range(middle + 1, branches):  # chain to the right
        top = points[inner_top] + 2 * half * _along(angles[i])
        points += [np.array([top[0], 0.0]), top]
        s, r = len(points) - 2, len(points) - 1
        cells[i] = (inner_bottom, s, inner_top, r)
        edges[i] = (inner_top, r)
        inner_bottom, inner_top = s, r
    inner_bottom, inner_top = 0, 2
    for i in range(middle - 1, -1, -1):  # chain to the left
        top = points[inner_top] - 2 * half * _along(angles[i])
        points += [np.array([top[0], 0.0]), top]
        s, r = len(points) - 2, len(points) - 1
        cells[i] = (s, inner_bottom, r, inner_top)
        edges[i] = (r, inner_top)
        inner_bottom, inner_top = s, r
    order = sorted(cells)
    return points, [cells[i] for i in order], [edges[i] for i in order], angles


def finger_fork(branches: int) -> ComponentModel:
    plan, plan_cells, edges, angles = fork_plan(branches)
    cage = np.array([[p[0], p[1], z] for z in (-CAGE_HALF, CAGE_HALF) for p in plan])
    n = len(plan)
    cells = np.array([[a, b, c, d, a + n, b + n, c + n, d + n] for a, b, c, d in plan_cells])
    middle = (branches - 1) // 2
    centres = [(plan[left] + plan[right]) / 2 for left, right in edges]
    # Knitting: one sleeve per branch, from the proximal section to the branch's section.
    knit_points = [np.array([-HALF, 0.0]), np.array([HALF, 0.0])]
    knit_cells = []
    for i, centre in enumerate(centres):
        a = len(knit_points)
        knit_points += [centre - HALF * _along(angles[i]), centre + HALF * _along(angles[i])]
        knit_cells.append((0, 1, a, a + 1))
    m = len(knit_points)
    knit = np.array([[p[0], p[1], z] for z in (-HALF, HALF) for p in knit_points])
    kcells = np.array([[a, b, c, d, a + m, b + m, c + m, d + m] for a, b, c, d in knit_cells])
    ports = {
        "proximal": _port(
            np.zeros(3),
            np.array([0.0, -1.0, 0.0]),
            _face(middle, "-y", cells),
            _face(0, "-y", kcells),
        )
    }
    for i, centre in enumerate(centres):
        d = _direction(angles[i])
        ports[f"branch{i}"] = _port(
            np.array([centre[0], centre[1], 0.0]),
            np.array([d[0], d[1], 0.0]),
            _face(i, "+y", cells),
            _face(i, "+y", kcells),
        )

    def branch_point(i: int, x: float, z: float, inset: float = 0.0) -> NDArray[np.float64]:
        c, e, d = centres[i], _along(angles[i]), _direction(angles[i])
        p = c + x * e - inset * d
        return np.array([p[0], p[1], z])

    def pieces(channels: tuple[Channel, ...]) -> list[Piece]:
        # Each end is a straight prism as deep as its wall, so lanes there keep their walls.
        outer_points = [
            (sx * HALF, y, sz * HALF)
            for sx in (-1, 1)
            for sz in (-1, 1)
            for y in (START, D.fork_wall)
        ]
        ends = [np.array([0.0, -1.0, 0.0])]
        for i in range(branches):
            outer_points += [
                _point(branch_point(i, sx * HALF, sz * HALF, inset))
                for sx in (-1, 1)
                for sz in (-1, 1)
                for inset in (0.0, D.fork_wall)
            ]
            d = _direction(angles[i])
            ends.append(np.array([d[0], d[1], 0.0]))
        hollow = _inset_hull(np.array(outer_points), ends, D.fork_wall, D.fork_skin)
        shell = solids.subtract(solids.hull(outer_points), [solids.hull(hollow)])
        return [Piece("body", _cut(shell, channels))]

    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        """Through the proximal wall, across the hollow, through the branch's wall."""
        assert lane is not None and exit is not None
        x, z = lane
        i = int(exit.removeprefix("branch"))
        points = (
            (x, 0.0, z),
            (x, D.fork_wall, z),
            _point(branch_point(i, x, z, D.fork_wall)),
            _point(branch_point(i, x, z)),
        )
        return Route(points, (_channel(points[0], points[1]), _channel(points[2], points[3])))

    return ComponentModel(
        component="finger_fork",
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=kcells,
        ports=ports,
        build_pieces=pieces,
        route=route,
        branch_order={f"branch{i}": i for i in range(branches)},
        thinnest_wall=(D.fork_skin, D.fork_skin),
    )


# -- palm cells ----------------------------------------------------------------------------------

SIDE_NORMAL: dict[Side, NDArray[np.float64]] = {
    side: np.array([dx, dy, 0.0]) for side, (dx, dy) in DIRECTION.items()
}
PALM_SIDES: tuple[Side, ...] = ("up", "down", "left", "right")


def _palm_cell_ports(cells: NDArray[np.int64], sides: dict[Side, str]) -> dict[str, Port]:
    face_of = {"up": "+y", "down": "-y", "left": "-x", "right": "+x"}
    return {
        name: _port(
            SIDE_NORMAL[side] * PALM_HALF,
            SIDE_NORMAL[side],
            _face(0, face_of[side], cells),
            _face(0, face_of[side], cells),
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
        walls[names[side]] = (_point(outer), _point(inner))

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
        "palm": _port(
            np.zeros(3), np.array([0.0, -1.0, 0.0]), _face(0, "-y", cells), _face(0, "-y", cells)
        ),
        "finger": _port(
            np.array([0.0, length, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            _face(0, "+y", cells),
            _face(0, "+y", cells),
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
            return [Piece("body", _cut(socket, channels))]
        parts = {p.label: p.solid for p in _clevis(length, pivot, "z", False)(())}
        # The joint's plates above the socket instead of its bar.
        plates = solids.subtract(
            parts["proximal"],
            [solids.box((-HALF - 1, -1.0, -HALF - 1), (HALF + 1, shell_end - 0.5, HALF + 1))],
        )
        proximal = solids.union([socket, plates])
        return [
            Piece("proximal", _cut(proximal, channels)),
            Piece("pin", parts["pin"]),
            Piece("distal", _cut(parts["distal"], channels)),
        ]

    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        start: tuple[Point, Point] = ((0.0, 0.0, 0.0), (0.0, skin, 0.0))
        if exit is None:  # the knuckle's own cable: anchored in the rotor, beside the pin
            assert lane is not None
            x, z = lane
            a: Point = (x, far_wall[0], z)
            b: Point = (x, anchor_y, z)
            return Route((*start, a, b), (_channel(a, b, anchor=True),))
        assert lane is not None
        x, z = lane
        a = (x, far_wall[0], z)
        b = (x, length, z)
        return Route((*start, a, b), (_channel(a, b),))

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


# -- the table -----------------------------------------------------------------------------------


@cache
def builtin_model(
    component: str, branches: int | None = None, locked: bool = False
) -> ComponentModel | None:
    """The model of a built-in component, or None if ``component`` is not one."""
    builders: dict[str, Callable[[], ComponentModel]] = {
        "wrist": lambda: palm_cell("wrist", mount=True),
        "palm_connector": lambda: palm_cell("palm_connector", mount=False),
        "adduction_knuckle": lambda: knuckle("adduction_knuckle", adduction=True, locked=locked),
        "no_adduction_knuckle": lambda: knuckle(
            "no_adduction_knuckle", adduction=False, locked=False
        ),
        "finger_body": lambda: shaft("finger_body", D.body_length),
        "finger_fork": lambda: finger_fork(branches or 2),
        "finger_joint": lambda: finger_joint(locked),
        "finger_phalanx": lambda: shaft("finger_phalanx", D.phalanx_length),
        "empty": lambda: shaft("empty", D.empty_length, tip="square"),
        "square_fingertip": lambda: shaft("square_fingertip", D.square_tip_length, tip="square"),
        "solid_finger": lambda: shaft("solid_finger", D.solid_length),
        "finger_adapter": lambda: shaft("finger_adapter", D.adapter_length),
        "rounded_fingertip": lambda: shaft("rounded_fingertip", D.tip_length, tip="round"),
    }
    build = builders.get(component)
    return build() if build else None
