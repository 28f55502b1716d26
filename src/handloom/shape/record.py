"""Shape ↔ design file: the cage vertices of the components that moved, by node name.

On load, a component the file lists takes its vertices from the file; one it does not list
follows its parent: it moves rigidly with the face it mates with (so parts added after shaping
attach where their parent now is). Vertices two components share must agree. The shape is then
checked like any edit.
"""

from __future__ import annotations

import numpy as np

from handloom.design_file import EditRecord, ShapeRecord
from handloom.discrete import to_decimals
from handloom.errors import DesignFileError
from handloom.grammar.design import ROOT
from handloom.parts.assembly import Assembly
from handloom.shape.checks import check_shape
from handloom.shape.control_points import Shape, ShapeRefused, rest_shape
from handloom.shape.edits import Edit

AGREE = 1e-5  # mm: shared vertices listed twice must agree this well


def _rigid(rest: np.ndarray, moved: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rotation and translation taking ``rest`` points closest to ``moved`` (Kabsch)."""
    a, b = rest - rest.mean(0), moved - moved.mean(0)
    u, _, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt))
    rotation = u @ np.diag([1.0, 1.0, d]) @ vt
    return rotation, moved.mean(0) - rest.mean(0) @ rotation.T


def shape_from_record(assembly: Assembly, record: ShapeRecord | None, source: str) -> Shape:
    if record is None:
        return rest_shape(assembly)
    design = assembly.design
    listed: dict[int, np.ndarray] = {}
    for name, vertices in record.cage.items():
        where = f"{source}: $.shape.cage.{name}"
        digits = "".join(ch for ch in name if ch.isdigit())
        node = design.nodes.get(int(digits)) if digits else None
        if node is None or node.name.lower() != name.lower():
            raise DesignFileError(f"{where}: the design has no node {name}")
        if not np.all(np.isfinite(np.array(vertices, dtype=float))):
            raise DesignFileError(f"{where}: vertices must be finite numbers (mm)")
        expected = len(assembly.cage.index[node.id])
        if len(vertices) != expected:
            raise DesignFileError(
                f"{where}: {len(vertices)} vertices, {node.name}'s cage has {expected}"
            )
        listed[node.id] = np.array(vertices, dtype=float)
    points = assembly.cage.points.copy()
    fixed = np.zeros(len(points), dtype=bool)
    order = [design.nodes[ROOT]]
    while order:
        node = order.pop(0)
        index = assembly.cage.index[node.id]
        if node.id in listed:
            values = listed[node.id]
            clash = fixed[index] & (np.linalg.norm(points[index] - values, axis=1) > AGREE)
            if clash.any():
                raise DesignFileError(
                    f"{source}: $.shape.cage.{node.name}: vertex {int(np.flatnonzero(clash)[0])} "
                    "differs from the same vertex of the part it mates with"
                )
            points[index] = values
        elif node.parent is not None and fixed[index].any():
            # Follow the parent: move rigidly with the shared face's new position.
            shared = index[fixed[index]]
            rest = assembly.cage.points
            if len(shared) >= 3:
                rotation, offset = _rigid(rest[shared], points[shared])
                free = index[~fixed[index]]
                points[free] = rest[free] @ rotation.T + offset
        fixed[index] = True
        order.extend(child for _, child in design.ordered_children(node))
    try:
        check_shape(assembly, points)
    except ShapeRefused as error:
        raise DesignFileError(f"{source}: $.shape: {error}") from None
    return Shape(points)


def record_from_shape(
    assembly: Assembly, shape: Shape, edits: tuple[Edit, ...] = ()
) -> ShapeRecord | None:
    cage = {}
    for node_id in shape.moved(assembly):
        index = assembly.cage.index[node_id]
        name = assembly.placed[node_id].name

        def what(i: int, name: str = name) -> str:
            return f"$.shape.cage.{name}: vertex {i // 3}, {'xyz'[i % 3]}"

        written = to_decimals(shape.points[index], 6, what)
        cage[name] = tuple((float(x), float(y), float(z)) for x, y, z in written)
    records = tuple(
        EditRecord(
            op=e.op,
            finger=e.finger,
            part=e.part,
            by=e.by,
            direction=(e.direction or "across") if e.op in ("shear", "bend") else None,  # type: ignore[arg-type]
            vertex=e.vertex,
            to=e.to,
        )
        for e in edits
    )
    if not cage and not records:
        return None
    return ShapeRecord(cage=cage, edits=records)


def edits_from_record(record: ShapeRecord | None) -> tuple[Edit, ...]:
    if record is None:
        return ()
    return tuple(
        Edit(
            op=e.op,
            finger=e.finger,
            part=e.part,
            by=e.by,
            direction=e.direction,
            vertex=e.vertex,
            to=e.to,
        )
        for e in record.edits
    )
