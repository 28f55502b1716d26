"""The edits a designer thinks in: lengthen, widen, thicken, taper, shear, bend and move, each a
proposal of new control points that :func:`apply_edit` settles and checks.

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

from handloom.errors import HandloomError
from handloom.parts.assembly import Assembly
from handloom.parts.frames import apply_direction
from handloom.shape.checks import check_shape
from handloom.shape.control_points import Shape, ShapeRefused
from handloom.shape.joints import settle_joints

Array = NDArray[np.float64]


def component_frame(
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
        origin, along, _, _, length = component_frame(assembly, points, node_id)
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
        origin, along, across, through, length = component_frame(assembly, start, node_id)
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
        length = component_frame(assembly, points, node_id)[4]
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
    lengths = np.array([component_frame(assembly, points, n)[4] for n in nodes])
    shares = weights * lengths / np.sum(weights * lengths) * offset
    for node_id, share in zip(nodes, shares, strict=True):
        origin, along, across, through, length = component_frame(assembly, points, node_id)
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
    direction: str | None = None  # shear and bend only; across if not given
    vertex: int | None = None
    to: tuple[float, float, float] | None = None


# What each edit takes besides the finger or part it acts on (move takes a point instead).
OPTIONS: dict[str, frozenset[str]] = {
    **{op: frozenset({"by"}) for op in ("lengthen", "widen", "thicken", "taper")},
    "shear": frozenset({"by", "direction"}),
    "bend": frozenset({"by", "direction"}),
    "move": frozenset({"vertex", "to"}),
}


def _refuse_other_options(edit: Edit) -> None:
    """An option the edit does not take is a mistake to say, not to ignore."""
    given = {
        name
        for name in ("finger", "part", "by", "direction", "vertex", "to")
        if getattr(edit, name) is not None
    }
    takes = OPTIONS[edit.op] | (frozenset() if edit.op == "move" else {"finger", "part"})
    other = sorted(given - takes)
    if other:
        flags = ", ".join(f"--{name}" for name in other)
        raise ShapeRefused(f"{edit.op} takes no {flags}; it takes {', '.join(sorted(takes))}")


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
    _refuse_other_options(edit)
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
    direction = edit.direction or "across"
    if direction not in ("across", "through"):
        raise ShapeRefused(f"{edit.op}: direction is across or through, not {direction}")
    return shear(assembly, points, nodes, factor, direction, bend=edit.op == "bend")


def apply_edit(
    assembly: Assembly, shape: Shape, edit: Edit, *, shape_checked: bool = False
) -> Shape:
    """The shape after ``edit``, joints settled and checked; :class:`ShapeRefused` otherwise.
    ``shape_checked`` says ``shape`` passed the checks, so only what the edit moves is checked."""
    settled = settle_joints(assembly, propose(assembly, shape.points, edit))
    check_shape(assembly, settled, shape.points if shape_checked else None)
    return Shape(settled)


def reset_nodes(assembly: Assembly, shape: Shape, nodes: list[int]) -> Shape:
    """The shape with these components back at rest (their shared points too, so the parts
    they mate with follow), joints settled and checked; :class:`ShapeRefused` otherwise."""
    points = shape.points.copy()
    index = np.unique(np.concatenate([assembly.cage.index[n] for n in nodes]))
    points[index] = assembly.cage.points[index]
    settled = settle_joints(assembly, points)
    check_shape(assembly, settled, shape.points)
    return Shape(settled)


def edit_touches(assembly: Assembly, edit: Edit, nodes: list[int]) -> bool:
    """Whether an edit of the history acts on one of these components."""
    if edit.op == "move":
        return edit.vertex is not None and any(edit.vertex in assembly.cage.index[n] for n in nodes)
    try:
        return bool(set(edit_targets(assembly, edit)) & set(nodes))
    except HandloomError:
        return False  # an edit of a finger or part that is gone touches nothing here
