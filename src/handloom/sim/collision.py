"""Convex pieces for collision: each printed part cut by the cage cells of its components, and
the convex hull of the part's surface inside each cell.

A cell is the unit a designer deforms, so its piece follows the part as it is shaped; a joint's
cell holds only this part's side of the joint (the plates, or the tongue), so the hinge turns
between pieces of two bodies. Pieces are cached by content: an unchanged part (same surface, same
cells) is read back instead of computed again.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import Delaunay, QhullError

from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import PartsResult
from handloom.sim.model import SimModelError

CELL_GROWTH = 1.05  # a vertex on a cell's (curved) face still counts as inside it
CACHE_VERSION = b"cells-v1"

Points = NDArray[np.float64]


def default_cache() -> Path:
    """Where convex pieces are kept between runs (``$XDG_CACHE_HOME/handloom/collision``)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "handloom" / "collision"


def _hull(points: Points) -> Points | None:
    if len(points) < 4:
        return None
    try:
        hull = trimesh.convex.convex_hull(points)
    except QhullError:  # flat: all on one plane
        return None
    if hull.volume <= 1e-9:
        return None
    return np.asarray(hull.vertices, dtype=np.float64)


def _pieces(vertices: Points, cells: list[Points]) -> list[Points]:
    centres = np.array([c.mean(axis=0) for c in cells])
    owner = np.full(len(vertices), -1)
    inside_any = np.zeros(len(vertices), dtype=bool)
    members: list[NDArray[np.bool_]] = []
    for cell, centre in zip(cells, centres, strict=True):
        grown = centre + (cell - centre) * CELL_GROWTH
        try:
            inside = Delaunay(grown).find_simplex(vertices) >= 0
        except QhullError:
            inside = np.zeros(len(vertices), dtype=bool)
        members.append(inside)
        inside_any |= inside
    # A vertex no cell holds (a surface bulging past its cage) joins the nearest cell's piece.
    lost = np.flatnonzero(~inside_any)
    if len(lost):
        nearest = np.argmin(np.linalg.norm(vertices[lost, None] - centres[None], axis=2), axis=1)
        owner[lost] = nearest
    out = []
    for k, inside in enumerate(members):
        hull = _hull(vertices[inside | (owner == k)])
        if hull is not None:
            out.append(hull)
    return out


def _key(vertices: Points, faces: NDArray[np.int64], cells: list[Points]) -> str:
    digest = hashlib.sha256(CACHE_VERSION)
    for array in (vertices, faces, *cells):
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()


def convex_pieces(
    assembly: Assembly,
    parts: PartsResult,
    cage_points: Points,
    cache: Path | None = None,
) -> dict[str, tuple[Points, ...]]:
    """Each part's convex pieces (vertices in mm, hand frame), one per cage cell it fills."""
    names = {node_id: p.name for node_id, p in assembly.placed.items()}
    out: dict[str, tuple[Points, ...]] = {}
    for part in parts.parts:
        mesh = part.mesh()
        vertices = np.asarray(mesh.vertices, dtype=np.float64)
        cells = [
            cage_points[list(cell)]
            for node_id, cell in assembly.cage.cells
            if names[node_id] in part.nodes
        ]
        key = _key(vertices, np.asarray(mesh.faces, dtype=np.int64), cells)
        stored = cache / f"{key}.npz" if cache is not None else None
        if stored is not None and stored.exists():
            with np.load(stored) as data:
                out[part.name] = tuple(data[k] for k in sorted(data.files, key=int))
            continue
        pieces = _pieces(vertices, cells)
        if not pieces:
            raise SimModelError(
                f"part {part.name}: no convex piece could be made of it (its surface fills no "
                f"cage cell of {', '.join(part.nodes)} with a volume)"
            )
        out[part.name] = tuple(pieces)
        if stored is not None:
            stored.parent.mkdir(parents=True, exist_ok=True)
            tmp = stored.with_suffix(".tmp.npz")
            arrays: dict[str, Points] = {str(i): p for i, p in enumerate(pieces)}
            np.savez(tmp, allow_pickle=False, **arrays)
            tmp.replace(stored)
    return out
