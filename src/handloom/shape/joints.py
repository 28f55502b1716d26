"""Joints keep round pins: a joint's cage is projected onto a rotation, a uniform scale and a
scale along its pin axis, and its neighbours, which share its vertices, follow."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from handloom.parts.assembly import Assembly
from handloom.parts.frames import apply_direction
from handloom.shape.control_points import ShapeRefused

Array = NDArray[np.float64]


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
