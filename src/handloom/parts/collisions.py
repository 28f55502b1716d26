"""Do components collide? Their cages (which enclose their print meshes) tell, before any
print mesh is built: two components that are not mated must not share cage volume."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from handloom.grammar.design import Design
from handloom.parts import solids
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.frames import apply

CAGE_TOLERANCE = 1e-3  # mm³
MATED_TOLERANCE = 0.02  # of the smaller cage's volume, for two cages that share a face


def cage_collisions(
    assembly: Assembly,
    only: frozenset[int] | None = None,
    points: NDArray[np.float64] | None = None,
) -> list[tuple[str, str, float]]:
    """(component, component, overlap volume in mm³) for cages that overlap (with ``only``:
    pairs that involve one of these node ids). Cages that only touch (neighbouring palm cells,
    mated components, a fork's branches) do not count; mated ones may overlap by a sliver
    where their shared face bends, but a child folding into its parent does count."""
    cells_of = {}
    boxes = {}
    for node_id, placed in assembly.placed.items():
        if points is None:
            cells = [
                apply(placed.placement, placed.model.cage_vertices[c])
                for c in placed.model.cage_cells
            ]
        else:  # a deformed cage, from its control points, cell by cell
            index = assembly.cage.index[node_id]
            cells = [points[index[c]] for c in placed.model.cage_cells]
        cells_of[node_id] = cells
        corners = np.vstack(cells)
        boxes[node_id] = (corners.min(axis=0), corners.max(axis=0))
    hulls: dict[int, solids.Solid] = {}

    def hull(node_id: int) -> solids.Solid:  # only for pairs whose boxes overlap
        if node_id not in hulls:
            hulls[node_id] = solids.union(solids.hull(c) for c in cells_of[node_id])
        return hulls[node_id]

    found = []
    ids = list(assembly.placed)
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            pa, pb = assembly.placed[a].node, assembly.placed[b].node
            if only is not None and a not in only and b not in only:
                continue
            lo = np.maximum(boxes[a][0], boxes[b][0])
            hi = np.minimum(boxes[a][1], boxes[b][1])
            if np.any(lo >= hi - 1e-9):
                continue
            volume = float((hull(a) ^ hull(b)).volume())
            mated = pa.parent == b or pb.parent == a
            # Mated cages share a face; once it bends, their hulls overlap a little there.
            allowed = MATED_TOLERANCE * min(hull(a).volume(), hull(b).volume()) if mated else 0.0
            if volume > max(CAGE_TOLERANCE, allowed):
                found.append((assembly.placed[a].name, assembly.placed[b].name, volume))
    return found


def change_collides(
    design: Design, added: tuple[int, ...], assembly: Assembly | None = None
) -> str | None:
    """Why the parts just added make the hand collide with itself, or None if they fit
    (``assembly``: the design's, if it is already assembled)."""
    if not added:
        return None
    found = cage_collisions(assembly or assemble(design), frozenset(added))
    if not found:
        return None
    a, b, volume = found[0]
    more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
    return (
        f"{a} would overlap {b} by {volume:.0f} mm³ of cage{more}: "
        "the hand would collide with itself"
    )
