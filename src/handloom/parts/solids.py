"""Small constructive-solid helpers over manifold3d, in millimetres."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, TypeAlias

import manifold3d
import numpy as np
from numpy.typing import NDArray

from handloom.parts.dimensions import DIMENSIONS

# manifold3d ships no type information: a solid is typed as Any.
Solid: TypeAlias = Any  # manifold3d.Manifold
Manifold = manifold3d.Manifold


def box(lo: Sequence[float], hi: Sequence[float]) -> Solid:
    size = [h - low for low, h in zip(lo, hi, strict=True)]
    return Manifold.cube(size, False).translate(list(lo))


def hull(points: NDArray[np.float64] | Sequence[Sequence[float]]) -> Solid:
    return Manifold.hull_points(np.asarray(points, dtype=float))


def cylinder(
    a: Sequence[float] | NDArray[np.float64],
    b: Sequence[float] | NDArray[np.float64],
    radius: float,
    segments: int | None = None,
) -> Solid:
    """A cylinder of ``radius`` from point ``a`` to point ``b``."""
    start, end = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    # A frame whose z is the axis: pick any perpendicular y.
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 * length else np.array([0.0, 1.0, 0.0])
    z = axis / length
    y = np.cross(z, helper)
    y /= np.linalg.norm(y)
    placement = np.eye(4)
    placement[:3, 0], placement[:3, 1], placement[:3, 2] = np.cross(y, z), y, z
    placement[:3, 3] = start
    solid = Manifold.cylinder(length, radius, radius, segments or DIMENSIONS.circle_segments, False)
    return solid.transform(placement[:3, :].tolist())


def sphere(
    centre: Sequence[float] | NDArray[np.float64], radius: float, segments: int | None = None
) -> Solid:
    return Manifold.sphere(radius, segments or DIMENSIONS.circle_segments).translate(list(centre))


def evaluated(solid: Solid) -> Solid:
    """``solid`` with its boolean tree worked out now. Manifold evaluates lazily and may regroup
    a union of differences; regrouped, the near-coincident walls of two pieces' cable channels
    came out as slivers that touch themselves once written as float32 (``random`` designs with
    forks). Pieces worked out one by one, then joined, are the order the geometry was made for."""
    solid.num_vert()
    return solid


def rounded_to_float32(solid: Solid) -> Solid:
    """``solid`` as an STL file can hold it. A solid whose mesh has two vertices at one float32
    position touches itself there once written (``random --size 40 --seed 36``'s segment-j28:
    two pieces' outlines meet within 5 µm, a flat end off a rounded edge's tangent line, and the
    boolean kept zero-area triangles whose corners are three vertices at one position). Such a
    solid is rebuilt from its float32 mesh: manifold3d then sets its tolerance from that
    precision (the bounding box's size × float32's epsilon: 3e-5 mm for a part 250 mm long, far
    under a printer's 0.1 mm) and collapses every feature smaller. Any other solid is returned
    as it is, so its bytes do not change. Deterministic: the same solid gives the same mesh."""
    positions = np.asarray(solid.to_mesh().vert_properties)[:, :3]
    if len(np.unique(positions, axis=0)) == len(positions):
        return solid
    rebuilt = Manifold(solid.to_mesh())
    if rebuilt.status() != manifold3d.Error.NoError:  # a solid's own mesh is always manifold
        raise ValueError(f"manifold3d could not rebuild a solid from its mesh: {rebuilt.status()}")
    return rebuilt


def union(solids: Iterable[Solid]) -> Solid:
    return Manifold.batch_boolean(list(solids), manifold3d.OpType.Add)


def subtract(solid: Solid, cutters: Iterable[Solid]) -> Solid:
    cutters = list(cutters)
    if not cutters:
        return solid
    return Manifold.batch_boolean([solid, *cutters], manifold3d.OpType.Subtract)


def rounded_bar(y0: float, y1: float, half: float, radius: float = 2.0) -> Solid:
    """A square bar along y, ``2 half`` wide, its four long edges rounded."""
    inner = half - radius
    corners = [
        cylinder((sx * inner, y0, sz * inner), (sx * inner, y1, sz * inner), radius, 16)
        for sx in (-1, 1)
        for sz in (-1, 1)
    ]
    return Manifold.batch_hull(corners)
