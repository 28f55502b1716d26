"""Rigid transforms as 4 × 4 matrices (numpy), and the frames components attach by."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Matrix = NDArray[np.float64]


def translation(offset: tuple[float, float, float] | NDArray[np.float64]) -> Matrix:
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


def rotation(axis: str, degrees: float) -> Matrix:
    """A right-handed rotation about the x, y or z axis."""
    angle = np.radians(degrees)
    c, s = float(np.cos(angle)), float(np.sin(angle))
    # Snap exact quarter turns so mating vertices coincide bit for bit.
    c, s = (
        (round(c) if abs(c - round(c)) < 1e-12 else c),
        (round(s) if abs(s - round(s)) < 1e-12 else s),
    )
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    matrix = np.eye(4)
    matrix[i, i], matrix[i, j], matrix[j, i], matrix[j, j] = c, -s, s, c
    return matrix


def frame(
    origin: NDArray[np.float64], y_axis: NDArray[np.float64], z_axis: NDArray[np.float64]
) -> Matrix:
    """The frame at ``origin`` with these y and z axes (x = y × z, right-handed)."""
    y = np.asarray(y_axis, dtype=float) / np.linalg.norm(y_axis)
    z = np.asarray(z_axis, dtype=float) / np.linalg.norm(z_axis)
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = np.cross(y, z), y, z
    matrix[:3, 3] = origin
    return matrix


def apply(matrix: Matrix, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """``points`` (n, 3) moved by ``matrix``."""
    pts = np.asarray(points, dtype=float)
    return pts @ matrix[:3, :3].T + matrix[:3, 3]


def apply_direction(matrix: Matrix, vectors: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(vectors, dtype=float) @ matrix[:3, :3].T


def attach(parent_port: Matrix, child_port: Matrix, turn: float) -> Matrix:
    """Where a child goes: its port frame meets the parent's, face to face, turned about the axis.

    Port frames have +y pointing out of their component, so the child's is flipped (a half turn
    about z) onto the parent's, after the turn about the shared axis.
    """
    return parent_port @ rotation("y", turn) @ rotation("z", 180) @ np.linalg.inv(child_port)
