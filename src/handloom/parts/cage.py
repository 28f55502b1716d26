"""Hexahedral cage cells: vertex order, faces, and the trilinear map of one cell.

A cell's 8 vertices are ordered by the trilinear parameters (u, v, w) in {0, 1}³ as
``index = u + 2 v + 4 w``, u across (x), v along (y) and w through (z) the component.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray

# The four vertices of each face of a cell, counter-clockwise seen from outside.
CELL_FACES: Final[dict[str, tuple[int, int, int, int]]] = {
    "-x": (0, 4, 6, 2),
    "+x": (1, 3, 7, 5),
    "-y": (0, 1, 5, 4),
    "+y": (2, 6, 7, 3),
    "-z": (0, 2, 3, 1),
    "+z": (4, 5, 7, 6),
}


def box_cell(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> NDArray[np.float64]:
    """The 8 corners of an axis-aligned box, in cell order."""
    return np.array(
        [
            [(lo, hi)[u][0], (lo, hi)[v][1], (lo, hi)[w][2]]
            for w in (0, 1)
            for v in (0, 1)
            for u in (0, 1)
        ],
        dtype=float,
    )


def trilinear(corners: NDArray[np.float64], uvw: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points (n, 3) at parameters ``uvw`` (n, 3) of the cell with these (8, 3) corners."""
    u, v, w = (uvw[:, i : i + 1] for i in range(3))
    weights = np.hstack(
        [
            (u if i & 1 else 1 - u) * (v if i & 2 else 1 - v) * (w if i & 4 else 1 - w)
            for i in range(8)
        ]
    )
    return weights @ corners


def inside_cell(
    corners: NDArray[np.float64], points: NDArray[np.float64], tolerance: float = 1e-6
) -> NDArray[np.bool_]:
    """Which points lie inside a cell whose faces are planar (a cuboid or a frustum)."""
    centre = corners.mean(axis=0)
    inside = np.ones(len(points), dtype=bool)
    for face in CELL_FACES.values():
        a, b, c = corners[face[0]], corners[face[1]], corners[face[2]]
        normal = np.cross(b - a, c - a)
        if np.dot(normal, centre - a) > 0:
            normal = -normal
        normal /= np.linalg.norm(normal)
        inside &= (points - a) @ normal <= tolerance
    return inside
