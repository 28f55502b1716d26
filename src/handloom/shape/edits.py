"""The shape of a hand: its cage control points, the edits a designer makes to them, and the
checks that keep every edit manufacturable.

An edit proposes new control points; joints are then projected back onto what keeps their pins
round (a rigid motion, a uniform scale, and a scale along the pin axis: a joint's neighbours,
which share its vertices, follow); then the result is checked. A refused edit raises
:class:`ShapeRefused` with the reason and leaves the shape as it was.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handloom.assembly import Assembly
from handloom.cage_map import jacobian_bounds
from handloom.dimensions import DIMENSIONS
from handloom.errors import HandloomError
from handloom.frames import apply_direction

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
    from handloom.cage import CELL_FACES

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


class ShapeRefused(HandloomError):
    """An edit would make the hand unprintable or break a joint; the message says why."""


@dataclass(frozen=True)
class Shape:
    """Control point positions, indexed like ``assembly.cage.points``."""

    points: Array

    def moved(self, assembly: Assembly) -> list[int]:
        """The nodes whose cage differs from rest."""
        out = []
        for node_id, index in assembly.cage.index.items():
            if not np.allclose(self.points[index], assembly.cage.points[index], rtol=0, atol=1e-9):
                out.append(node_id)
        return out


def rest_shape(assembly: Assembly) -> Shape:
    return Shape(assembly.cage.points.copy())


# -- joints keep round pins -----------------------------------------------------------------------


def _fit_joint(rest: Array, target: Array, axis: Array) -> Array:
    """The positions closest to ``target`` that ``rest`` takes under a rotation, a uniform scale,
    a scale along ``axis`` and a translation (alternating Procrustes and least squares)."""
    rest_c, target_c = rest - rest.mean(axis=0), target - target.mean(axis=0)
    along = np.outer(rest_c @ axis, axis)
    across = rest_c - along
    s_across, s_along = 1.0, 1.0
    rotation = np.eye(3)
    for _ in range(30):
        before = (s_across, s_along)
        model = s_across * across + s_along * along
        u, _, vt = np.linalg.svd(target_c.T @ model)
        d = np.sign(np.linalg.det(u @ vt))
        rotation = u @ np.diag([1.0, 1.0, d]) @ vt
        back = target_c @ rotation  # target in the rest orientation
        s_across = float(np.sum(back * across) / max(np.sum(across * across), 1e-12))
        s_along = float(np.sum(back * along) / max(np.sum(along * along), 1e-12))
        if abs(s_across - before[0]) + abs(s_along - before[1]) < 1e-13:
            break
    fitted = (s_across * across + s_along * along) @ rotation.T
    return np.asarray(fitted + target.mean(axis=0), dtype=np.float64)


SETTLED = 1e-7  # mm: joints move less than this in a round of projections


def settle_joints(assembly: Assembly, points: Array, rounds: int = 500) -> Array:
    """Project every moving joint's cage onto the shapes that keep its pin round. Neighbours
    share the joint's vertices, so they follow. Joints that share vertices (the two joints on a
    fork's branches share an edge) are settled by alternating projections."""
    points = points.copy()
    joints = []
    for node_id, placed in assembly.placed.items():
        if placed.model.kinematics is not None:
            axis = apply_direction(placed.placement, placed.model.kinematics.axis[None, :])[0]
            joints.append((assembly.cage.index[node_id], axis))
    for _ in range(rounds):
        change = 0.0
        for index, axis in joints:
            fitted = _fit_joint(assembly.cage.points[index], points[index], axis)
            moved = float(np.abs(fitted - points[index]).max())
            if moved >= SETTLED:  # a settled joint keeps its points exactly: nothing redraws
                points[index] = fitted
            change = max(change, moved)
        if change < SETTLED:
            return points
    raise ShapeRefused("the joints' shapes conflict: no shape keeps every pin round")


def pin_roundness(assembly: Assembly, points: Array, node_id: int) -> float:
    """How far from round a joint's pin is after the shape: 1 - (smallest / largest) singular
    value of the map across the pin axis (0 for a round pin)."""
    placed = assembly.placed[node_id]
    assert placed.model.kinematics is not None
    index = assembly.cage.index[node_id]
    rest, now = assembly.cage.points[index], points[index]
    # The best affine fit of the joint's cage: now ≈ rest @ gradient (rows are points).
    gradient, *_ = np.linalg.lstsq(rest - rest.mean(0), now - now.mean(0), rcond=None)
    axis = apply_direction(placed.placement, placed.model.kinematics.axis[None, :])[0]
    basis = np.linalg.svd(np.eye(3) - np.outer(axis, axis))[0][:, :2]  # two directions across
    across = gradient.T @ basis
    values = np.linalg.svd(across, compute_uv=False)
    return float(1 - values.min() / values.max())


# -- the checks -----------------------------------------------------------------------------------


_LEAST_STRETCH: list[tuple[Assembly, dict[int, float]]] = []  # the last assembly's, by identity


def _least_stretch(assembly: Assembly) -> dict[int, float]:
    """How far each component may be squeezed in any direction: a wall w mm thick at rest becomes
    at least σ_min × w, so σ_min must stay ≥ min_wall / (its thinnest wall, channels included)."""
    from handloom.cables import route_cables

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
    from handloom.collisions import cage_collisions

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

    from handloom.dimensions import DEFAULT_PRINTER, PRINTERS
    from handloom.part_checks import lay_flat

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


# -- edits a designer thinks in -------------------------------------------------------------------


def _frame(
    assembly: Assembly, points: Array, node_id: int
) -> tuple[Array, Array, Array, Array, float]:
    """A component's current (origin, along, across, through, length) from its cage: the
    proximal face's centre, the direction to its distal face's centre, its width direction."""
    placed = assembly.placed[node_id]
    index = assembly.cage.index[node_id]
    entry = placed.entry or "proximal"
    model = placed.model
    proximal = points[index[list(model.ports[entry].cage_face)]] if entry in model.ports else None
    cage = points[index]
    origin = cage.mean(axis=0) if proximal is None else proximal.mean(axis=0)
    distal_ports = [p for name, p in model.ports.items() if name != entry]
    if distal_ports:
        ends = [points[index[list(p.cage_face)]].mean(axis=0) for p in distal_ports]
        tip = np.mean(ends, axis=0)
    else:
        far = (cage - origin) @ apply_direction(placed.placement, np.array([[0.0, 1.0, 0.0]]))[0]
        tip = origin + apply_direction(placed.placement, np.array([[0.0, 1.0, 0.0]]))[0] * far.max()
    along = tip - origin
    length = float(np.linalg.norm(along))
    along /= length
    palm_normal = np.array([0.0, 0.0, 1.0])
    across = np.cross(palm_normal, along)
    if np.linalg.norm(across) < 1e-6:  # a finger pointing out of the palm
        across = apply_direction(placed.placement, np.array([[1.0, 0.0, 0.0]]))[0]
    across /= np.linalg.norm(across)
    through = np.cross(along, across)
    return origin, along, across, through, length


def finger_nodes(assembly: Assembly, finger: int) -> list[int]:
    """The components of finger number ``finger`` (1, 2, … by knuckle), root first."""
    design = assembly.design
    knuckles = [n for n in design.palm_slots() if design.children.get(n.id)]
    if not 1 <= finger <= len(knuckles):
        raise ShapeRefused(f"there is no finger {finger}: the hand has {len(knuckles)} finger(s)")
    root = design.nodes[design.children[knuckles[finger - 1].id]["finger"]]
    order, queue = [], [root]
    while queue:
        node = queue.pop(0)
        if assembly.placed[node.id].model.hollow:
            continue
        order.append(node.id)
        queue.extend(child for _, child in design.ordered_children(node))
    return order


def _descendants(assembly: Assembly, node_id: int) -> list[int]:
    out, stack = [], [assembly.design.nodes[node_id]]
    while stack:
        node = stack.pop()
        for _, child in assembly.design.ordered_children(node):
            out.append(child.id)
            stack.append(child)
    return out


def _points_of(assembly: Assembly, nodes: Iterable[int]) -> NDArray[np.int64]:
    return np.unique(np.concatenate([assembly.cage.index[n] for n in nodes]))


def _entry_points(assembly: Assembly, node_id: int) -> NDArray[np.int64]:
    """The control points of the face a component mates with its parent by (edits keep them)."""
    placed = assembly.placed[node_id]
    if placed.entry is None or placed.entry not in placed.model.ports:
        return np.array([], dtype=np.int64)
    index = assembly.cage.index[node_id]
    return np.asarray(index[list(placed.model.ports[placed.entry].cage_face)], dtype=np.int64)


def lengthen(assembly: Assembly, points: Array, nodes: list[int], factor: float) -> Array:
    """Each component grows along itself by ``factor``; what comes after it moves with it."""
    points = points.copy()
    for node_id in nodes:
        origin, along, _, _, length = _frame(assembly, points, node_id)
        own = np.setdiff1d(assembly.cage.index[node_id], _entry_points(assembly, node_id))
        beyond = np.setdiff1d(
            _points_of(assembly, _descendants(assembly, node_id))
            if _descendants(assembly, node_id)
            else np.array([], dtype=np.int64),
            own,
        )
        offsets = (points[own] - origin) @ along
        points[own] += np.outer((factor - 1) * np.maximum(offsets, 0.0), along)
        if len(beyond):
            points[beyond] += (factor - 1) * length * along
    return points


def scale_across(
    assembly: Assembly,
    points: Array,
    nodes: list[int],
    width: float,
    thickness: float,
    taper: float = 1.0,
) -> Array:
    """Scale the section of each component about its axis: ``width`` across, ``thickness``
    through; ``taper`` scales more toward the tip (1 at the first component's base, ``taper`` at
    the last one's tip). A point shared by two components moves once."""
    start = points.copy()
    out = points.copy()
    done: set[int] = set()
    spans = _chain_positions(assembly, start, nodes)
    for node_id in nodes:
        origin, along, across, through, length = _frame(assembly, start, node_id)
        t0, t1 = spans[node_id]
        for i in assembly.cage.index[node_id]:
            if int(i) in done:
                continue
            done.add(int(i))
            rel = start[i] - origin
            y = float(rel @ along)
            t = t0 + (t1 - t0) * np.clip(y / length, 0.0, 1.0)
            grow = 1 + (taper - 1) * t
            out[i] = (
                origin
                + y * along
                + (rel @ across) * width * grow * across
                + (rel @ through) * thickness * grow * through
            )
    return out


def _chain_positions(
    assembly: Assembly, points: Array, nodes: list[int]
) -> dict[int, tuple[float, float]]:
    """Where each component starts and ends along the chain, as a fraction of the longest path."""
    start: dict[int, float] = {}
    spans: dict[int, tuple[float, float]] = {}
    for node_id in nodes:
        parent = assembly.design.nodes[node_id].parent
        begin = spans[parent][1] if parent in spans else 0.0
        length = _frame(assembly, points, node_id)[4]
        spans[node_id] = (begin, begin + length)
        start[node_id] = begin
    total = max(end for _, end in spans.values())
    return {n: (a / total, b / total) for n, (a, b) in spans.items()}


def shear(
    assembly: Assembly,
    points: Array,
    nodes: list[int],
    offset: float,
    direction: str,
    bend: bool = False,
) -> Array:
    """Offset the chain sideways by ``offset`` mm at its tip (``direction`` across or through),
    each component taking its share; with ``bend``, the share grows along the chain (successive
    shears), so the finger curves instead of leaning."""
    points = points.copy()
    weights = np.arange(1, len(nodes) + 1, dtype=float) if bend else np.ones(len(nodes))
    lengths = np.array([_frame(assembly, points, n)[4] for n in nodes])
    shares = weights * lengths / np.sum(weights * lengths) * offset
    for node_id, share in zip(nodes, shares, strict=True):
        origin, along, across, through, length = _frame(assembly, points, node_id)
        side = across if direction == "across" else through
        own = np.setdiff1d(assembly.cage.index[node_id], _entry_points(assembly, node_id))
        descendants = _descendants(assembly, node_id)
        beyond = (
            np.setdiff1d(_points_of(assembly, descendants), own)
            if descendants
            else np.array([], dtype=np.int64)
        )
        y = np.clip((points[own] - origin) @ along / length, 0.0, 1.0)
        points[own] += np.outer(share * y, side)
        if len(beyond):
            points[beyond] += share * side
    return points


EDITS = ("lengthen", "widen", "thicken", "taper", "shear", "bend", "move")


@dataclass(frozen=True)
class Edit:
    """One named edit: ``op`` on a finger (1, 2, …) or a component (its node name), by ``by``
    (a factor for lengthen, widen, thicken, taper; mm at the tip for shear and bend, ``across`` or
    ``through`` as given by ``direction``). ``move`` sets control point ``vertex`` to ``to``."""

    op: str
    finger: int | None = None
    part: str | None = None
    by: float | None = None
    direction: str = "across"
    vertex: int | None = None
    to: tuple[float, float, float] | None = None


def edit_targets(assembly: Assembly, edit: Edit) -> list[int]:
    if (edit.finger is None) == (edit.part is None):
        raise ShapeRefused(f"{edit.op}: say which finger (--finger N) or which part (--part NODE)")
    if edit.finger is not None:
        return finger_nodes(assembly, edit.finger)
    assert edit.part is not None
    node = assembly.design.node(edit.part)
    if assembly.placed[node.id].model.hollow:
        raise ShapeRefused(f"{edit.op}: {node.name} is a palm cell; move its cage vertices instead")
    return [node.id]


def propose(assembly: Assembly, points: Array, edit: Edit) -> Array:
    """The control points an edit asks for, before joints settle and checks run."""
    if edit.by is not None and not np.isfinite(edit.by):
        raise ShapeRefused(f"{edit.op}: --by must be a finite number, not {edit.by}")
    if edit.to is not None and not np.all(np.isfinite(edit.to)):
        raise ShapeRefused(f"{edit.op}: --to must be finite numbers (mm)")
    if edit.op not in EDITS:
        raise ShapeRefused(f"unknown edit '{edit.op}': one of {', '.join(EDITS)}")
    if edit.op == "move":
        if edit.vertex is None or edit.to is None:
            raise ShapeRefused("move: give the control point (--vertex N) and where (--to x,y,z)")
        if not 0 <= edit.vertex < len(points):
            raise ShapeRefused(
                f"move: there is no control point {edit.vertex} (0 to {len(points) - 1})"
            )
        out = points.copy()
        out[edit.vertex] = edit.to
        return out
    if edit.by is None:
        raise ShapeRefused(f"{edit.op}: say by how much (--by)")
    nodes = edit_targets(assembly, edit)
    factor = float(edit.by)
    if edit.op in ("lengthen", "widen", "thicken", "taper") and not 0.2 <= factor <= 5.0:
        raise ShapeRefused(f"{edit.op}: --by {factor:g} is a factor: between 0.2 and 5")
    if edit.op == "lengthen":
        return lengthen(assembly, points, nodes, factor)
    if edit.op == "widen":
        return scale_across(assembly, points, nodes, factor, 1.0)
    if edit.op == "thicken":
        return scale_across(assembly, points, nodes, 1.0, factor)
    if edit.op == "taper":
        return scale_across(assembly, points, nodes, 1.0, 1.0, taper=factor)
    if edit.direction not in ("across", "through"):
        raise ShapeRefused(f"{edit.op}: direction is across or through, not {edit.direction}")
    return shear(assembly, points, nodes, factor, edit.direction, bend=edit.op == "bend")


def apply_edit(
    assembly: Assembly, shape: Shape, edit: Edit, *, shape_checked: bool = False
) -> Shape:
    """The shape after ``edit``, joints settled and checked; :class:`ShapeRefused` otherwise.
    ``shape_checked`` says ``shape`` passed the checks, so only what the edit moves is checked."""
    settled = settle_joints(assembly, propose(assembly, shape.points, edit))
    check_shape(assembly, settled, shape.points if shape_checked else None)
    return Shape(settled)
