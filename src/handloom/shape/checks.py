"""The checks that keep every shape manufacturable: no folded or flattened cell, no knife-edged
corner, walls no thinner than the minimum, no collisions, and every part on the printer."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from handloom.parts.assembly import Assembly
from handloom.parts.dimensions import DIMENSIONS
from handloom.shape.cage_map import jacobian_bounds
from handloom.shape.control_points import ShapeRefused

Array = NDArray[np.float64]

MIN_VOLUME = 0.05  # nowhere may a cell keep less than 5% of its rest volume (flattened)
MIN_CORNER = 60.0  # degrees: a sharper cage corner makes a knife-edged part (and its two faces
# would face apart by more than the wall check counts as a wall)


def _face_normal(points: Array) -> Array:
    """The outward-ish normal of a (possibly bent) quad: the cross product of its diagonals."""
    normal = np.cross(points[2] - points[0], points[3] - points[1])
    return np.asarray(normal / np.linalg.norm(normal), dtype=np.float64)


def _sharpest_exposed_edge(
    assembly: Assembly, points: Array, cells: Iterable[int] | None = None
) -> tuple[float, str]:
    """The smallest angle (degrees) between two outer cage faces that meet at an edge, and the
    component it is on (over the cells numbered in ``cells``, or all). Faces mated with another
    component, or shared by two cells, are inside the part, so their edges make no knife edge."""
    from handloom.parts.cage import CELL_FACES

    count: dict[frozenset[int], int] = {}
    for _, cell in assembly.cage.cells:
        for face in CELL_FACES.values():
            key = frozenset(int(cell[i]) for i in face)
            count[key] = count.get(key, 0) + 1
    sharpest, where = 180.0, ""
    chosen = range(len(assembly.cage.cells)) if cells is None else cells
    for number in chosen:
        node_id, cell = assembly.cage.cells[number]
        centre = points[list(cell)].mean(axis=0)
        outer = {}
        for name, face in CELL_FACES.items():
            ids = [int(cell[i]) for i in face]
            if count[frozenset(ids)] == 1:
                normal = _face_normal(points[ids])
                if np.dot(normal, points[ids].mean(axis=0) - centre) < 0:
                    normal = -normal
                outer[name] = (set(ids), normal)
        names = list(outer)
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                ids_a, n_a = outer[names[a]]
                ids_b, n_b = outer[names[b]]
                if len(ids_a & ids_b) != 2:
                    continue  # opposite faces
                angle = 180.0 - float(np.degrees(np.arccos(np.clip(np.dot(n_a, n_b), -1, 1))))
                if angle < sharpest:
                    sharpest, where = angle, assembly.placed[node_id].name
    return sharpest, where


_LEAST_STRETCH: list[tuple[Assembly, dict[int, float]]] = []  # the last assembly's, by identity


def _least_stretch(assembly: Assembly) -> dict[int, float]:
    """How far each component may be squeezed in any direction: a wall w mm thick at rest becomes
    at least σ_min × w, so σ_min must stay ≥ min_wall / (its thinnest wall, channels included)."""
    from handloom.parts.cables import route_cables

    for known, least in _LEAST_STRETCH:
        if known is assembly:  # a drag checks the same assembly over and over
            return least
    channels = route_cables(assembly).channels
    out = {}
    for node_id, placed in assembly.placed.items():
        plain, with_lanes = placed.model.thinnest_wall
        thinnest = with_lanes if channels.get(node_id) else plain
        out[node_id] = DIMENSIONS.min_wall / thinnest
    _LEAST_STRETCH[:] = [(assembly, out)]
    return out


def moved_nodes(assembly: Assembly, points: Array, before: Array) -> frozenset[int]:
    """The components with a control point that differs between two shapes."""
    return frozenset(
        node_id
        for node_id, index in assembly.cage.index.items()
        if not np.array_equal(points[index], before[index])
    )


def check_shape(assembly: Assembly, points: Array, accepted: Array | None = None) -> None:
    """Refuse a shape that folds or flattens a cell, thins walls, or makes parts collide.

    With ``accepted`` (control points that passed these checks), only what moved since is
    checked again: a cell, a part or a pair of components none of whose control points moved
    keeps its verdict, which makes a drag of one vertex cheap. The verdict is the same as a full
    check's."""
    rest = assembly.cage.points
    names = {node_id: p.name for node_id, p in assembly.placed.items()}
    least = _least_stretch(assembly)
    cells = [
        number
        for number, (_, cell) in enumerate(assembly.cage.cells)
        if accepted is None or not np.array_equal(points[list(cell)], accepted[list(cell)])
    ]
    for number in cells:
        node_id, cell = assembly.cage.cells[number]
        index = list(cell)
        volume, stretch = jacobian_bounds(points[index], rest[index])
        if volume <= 0:
            raise ShapeRefused(
                f"{names[node_id]}'s cage would fold over (its Jacobian turns negative)"
            )
        if volume < MIN_VOLUME:
            raise ShapeRefused(
                f"{names[node_id]}'s cage would be flattened to {volume:.0%} of its volume"
            )
        if stretch < least[node_id] - 1e-9:
            raise ShapeRefused(
                f"{names[node_id]} would be squeezed to {stretch:.2f} × its size in one direction: "
                f"its walls would thin below the printable {DIMENSIONS.min_wall:g} mm "
                f"(it may shrink to {least[node_id]:.2f} ×)"
            )
    # Refused below min(MIN_CORNER, the rest cage's sharpest); cells that kept their points
    # passed that before, so only the moved cells can fail it now.
    sharpest, where = _sharpest_exposed_edge(assembly, points, cells)
    if sharpest < MIN_CORNER - 1e-9:
        rest_sharpest, _ = _sharpest_exposed_edge(assembly, rest)
        if sharpest < rest_sharpest - 1e-9:
            raise ShapeRefused(
                f"{where} would be sheared too far: two of its outer faces would meet at "
                f"{sharpest:.0f}°, a knife edge (at least {MIN_CORNER:g}°)"
            )
    from handloom.parts.collisions import cage_collisions

    moved = None if accepted is None else moved_nodes(assembly, points, accepted)
    found = cage_collisions(assembly, only=moved, points=points)
    if found:
        a, b, volume = found[0]
        raise ShapeRefused(
            f"{a} would overlap {b} by {volume:.0f} mm³ of cage: the hand would collide"
        )
    _check_printer(assembly, points, moved)


def _check_printer(assembly: Assembly, points: Array, moved: frozenset[int] | None = None) -> None:
    """Refuse a shape that makes a part too big for the printer (its cage, which encloses it,
    no longer fits in any flat pose) when it fitted at rest. With ``moved``, only the parts
    made of those components."""
    import trimesh
    from scipy.spatial.distance import pdist

    from handloom.parts.checks import lay_flat
    from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS

    printer = PRINTERS[DEFAULT_PRINTER]
    for body in assembly.bodies:
        nodes = {node_id for node_id, _ in body.pieces}
        if moved is not None and not nodes & moved:
            continue
        index = np.unique(np.concatenate([assembly.cage.index[n] for n in nodes]))
        if np.allclose(points[index], assembly.cage.points[index]):
            continue
        if pdist(points[index]).max() <= min(printer.build_volume):
            continue  # no wider than the printer's smallest side: it fits however it lies
        now = trimesh.convex.convex_hull(points[index])
        if lay_flat(now, printer) is None:
            before = trimesh.convex.convex_hull(assembly.cage.points[index])
            if lay_flat(before, printer) is not None:
                size = " × ".join(f"{v:g}" for v in printer.build_volume)
                raise ShapeRefused(
                    f"the part {body.name} would no longer fit the {printer.name} ({size} mm)"
                )
