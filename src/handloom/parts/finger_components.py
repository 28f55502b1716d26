"""The finger components: shafts (phalanx, solid, adapter, body, empty, fingertips), the pin
joint between two shafts, and the fork that splits a finger into branches."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from handloom.parts import solids
from handloom.parts.cage import box_cell
from handloom.parts.component_geometry import (
    CAGE_HALF,
    HALF,
    PIN_HOLE_R,
    PIN_R,
    START,
    WALL_AT_LANES,
    WALL_AT_PIN,
    as_point,
    cut_channels,
    face_vertices,
    lane_route,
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

# -- finger shafts: phalanx, solid, adapter, body, empty, tips ------------------------------------


def _shaft_cells(
    length: float,
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    cage = box_cell((-CAGE_HALF, 0.0, -CAGE_HALF), (CAGE_HALF, length, CAGE_HALF))
    knit = box_cell((-HALF, 0.0, -HALF), (HALF, length, HALF))
    return cage, np.arange(8)[None, :], knit


def _finger_ports(length: float, cells: NDArray[np.int64], distal: bool) -> dict[str, Port]:
    ports = {
        "proximal": make_port(
            np.zeros(3),
            np.array([0.0, -1.0, 0.0]),
            face_vertices(0, "-y", cells),
            face_vertices(0, "-y", cells),
        )
    }
    if distal:
        ports["distal"] = make_port(
            np.array([0.0, length, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            face_vertices(0, "+y", cells),
            face_vertices(0, "+y", cells),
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
        return [Piece("body", cut_channels(solid, channels))]

    return ComponentModel(
        component=component,
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=_finger_ports(length, cells, distal=tip is None),
        build_pieces=pieces,
        route=lane_route(length),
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
            return [Piece("body", cut_channels(solids.rounded_bar(START, length, HALF), channels))]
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
            Piece("proximal", cut_channels(solids.subtract(proximal, [hole]), channels)),
            Piece("pin", pin_solid(PIN_R, 0.0)),
            Piece("distal", cut_channels(solids.subtract(distal, [hole]), channels)),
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
        route=lane_route(length, anchor_at=length - D.anchor_depth),
        thinnest_wall=(HALF if locked else D.clevis_plate, WALL_AT_PIN),
        kinematics=None
        if locked
        else Kinematics(
            "pin flexion", np.array([0.0, pivot, 0.0]), np.array([1.0, 0.0, 0.0]), D.joint_range
        ),
    )


# -- the fork ------------------------------------------------------------------------------------


# A channel cut runs this far past the faces it opens on (for a clean boolean). In the fork, one
# end opens into the hollow beside the side skin: a longer overshoot would gouge that skin where
# it slants toward a turned joint's outer lane.
HOLLOW_OVERSHOOT = 0.2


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
        "proximal": make_port(
            np.zeros(3),
            np.array([0.0, -1.0, 0.0]),
            face_vertices(middle, "-y", cells),
            face_vertices(0, "-y", kcells),
        )
    }
    for i, centre in enumerate(centres):
        d = _direction(angles[i])
        ports[f"branch{i}"] = make_port(
            np.array([centre[0], centre[1], 0.0]),
            np.array([d[0], d[1], 0.0]),
            face_vertices(i, "+y", cells),
            face_vertices(i, "+y", kcells),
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
                as_point(branch_point(i, sx * HALF, sz * HALF, inset))
                for sx in (-1, 1)
                for sz in (-1, 1)
                for inset in (0.0, D.fork_wall)
            ]
            d = _direction(angles[i])
            ends.append(np.array([d[0], d[1], 0.0]))
        outer = solids.hull(outer_points)
        if not channels:  # no cable crosses it: a hollow would be a sealed void, so it is solid
            return [Piece("body", outer)]
        hollow = _inset_hull(np.array(outer_points), ends, D.fork_wall, D.fork_skin)
        shell = solids.subtract(outer, [solids.hull(hollow)])
        return [Piece("body", cut_channels(shell, channels, extend=HOLLOW_OVERSHOOT))]

    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        """Through the proximal wall, across the hollow, through the branch's wall."""
        assert lane is not None and exit is not None
        x, z = lane
        i = int(exit.removeprefix("branch"))
        points = (
            (x, 0.0, z),
            (x, D.fork_wall, z),
            as_point(branch_point(i, x, z, D.fork_wall)),
            as_point(branch_point(i, x, z)),
        )
        return Route(
            points, (make_channel(points[0], points[1]), make_channel(points[2], points[3]))
        )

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
