"""Which printed parts are the same part: equal shape up to a rigid motion (not a mirror image),
so a bill of materials can count them and a maker can print one file several times."""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray

TOLERANCE = 0.01  # mm


def _principal_frame(
    mesh: trimesh.Trimesh,
) -> tuple[NDArray[np.float64], list[NDArray[np.float64]]]:
    """The vertices around the centre of mass, and the rotations onto principal axes.

    Axes follow the principal moments in increasing order; each axis may point either way, so
    every sign choice that keeps a rotation (det +1) is a candidate. A mirror image needs det -1,
    so it never matches."""
    points = np.asarray(mesh.vertices) - mesh.center_mass
    _, vectors = np.linalg.eigh(mesh.moment_inertia)
    rotations = []
    for sx in (1, -1):
        for sy in (1, -1):
            axes = vectors.T * np.array([sx, sy, 1.0])[:, None]
            if np.linalg.det(axes) < 0:
                axes[2] *= -1
            rotations.append(axes)
    return points, rotations


def same_shape(a: trimesh.Trimesh, b: trimesh.Trimesh) -> bool:
    """Whether ``b`` is ``a`` moved rigidly: within ``TOLERANCE``, every vertex of each lies on
    the other's surface (booleans may triangulate equal shapes differently)."""
    if not np.isclose(a.volume, b.volume, rtol=1e-5) or not np.isclose(a.area, b.area, rtol=1e-5):
        return False
    moments_a, moments_b = (
        np.linalg.eigvalsh(a.moment_inertia),
        np.linalg.eigvalsh(b.moment_inertia),
    )
    if not np.allclose(moments_a, moments_b, rtol=1e-5):
        return False
    points_a, rotations_a = _principal_frame(a)
    points_b, rotations_b = _principal_frame(b)
    canonical_b = trimesh.Trimesh(points_b @ rotations_b[0].T, b.faces, process=False)
    for rotation in rotations_a:
        moved = points_a @ rotation.T
        if not np.allclose(moved.min(axis=0), canonical_b.bounds[0], atol=10 * TOLERANCE):
            continue
        _, there, _ = trimesh.proximity.closest_point(canonical_b, moved)
        if np.all(there <= TOLERANCE):
            canonical_a = trimesh.Trimesh(moved, a.faces, process=False)
            _, back, _ = trimesh.proximity.closest_point(canonical_a, canonical_b.vertices)
            if np.all(back <= TOLERANCE):
                return True
    return False


def group_identical(meshes: list[trimesh.Trimesh]) -> list[list[int]]:
    """Indices of ``meshes`` grouped by shape, each group in the order given."""
    groups: list[list[int]] = []
    for i, mesh in enumerate(meshes):
        for group in groups:
            if same_shape(meshes[group[0]], mesh):
                group.append(i)
                break
        else:
            groups.append([i])
    return groups
