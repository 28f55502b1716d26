"""The cage map: trilinear (free-form) interpolation of the hexahedral cage cell that holds a point.

Weights are computed once per rest point (its cell and its 8 trilinear weights), as a sparse
matrix ``W`` (points × control points), so a deformed shape is one product ``W @ control``. On a
cell face the map depends only on that face's four vertices, so two components that share a face
stay glued whatever the control points do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from handloom.parts.cage import trilinear

Array = NDArray[np.float64]


def _weights(uvw: Array) -> Array:
    u, v, w = uvw[:, 0:1], uvw[:, 1:2], uvw[:, 2:3]
    return np.hstack(
        [
            (u if i & 1 else 1 - u) * (v if i & 2 else 1 - v) * (w if i & 4 else 1 - w)
            for i in range(8)
        ]
    )


def _derivatives(corners: Array, uvw: Array) -> Array:
    """d position / d (u, v, w) at each parameter: (n, 3, 3), columns are the three partials."""
    out = np.zeros((len(uvw), 3, 3))
    for axis in range(3):
        shifted_hi, shifted_lo = uvw.copy(), uvw.copy()
        shifted_hi[:, axis], shifted_lo[:, axis] = 1.0, 0.0
        # Trilinear is linear in each parameter: the partial is the difference of the two ends.
        out[:, :, axis] = trilinear(corners, shifted_hi) - trilinear(corners, shifted_lo)
    return out


def invert(corners: Array, points: Array, iterations: int = 12) -> Array:
    """The trilinear parameters of ``points`` in the cell with these corners (Newton's method)."""
    uvw = np.full((len(points), 3), 0.5)
    for _ in range(iterations):
        residual = trilinear(corners, uvw) - points
        jac = _derivatives(corners, uvw)
        step = np.linalg.solve(jac, residual[:, :, None])[:, :, 0]
        uvw -= step
        if np.abs(step).max(initial=0.0) < 1e-13:
            break
    return uvw


@dataclass(frozen=True)
class CageMap:
    """Rest points bound to the cage: ``matrix`` (points × control points) gives their positions
    for any control points; ``cell`` and ``uvw`` say where each rest point sits."""

    matrix: scipy.sparse.csr_matrix
    cell: NDArray[np.int64]
    uvw: Array

    def apply(self, control: Array) -> Array:
        return np.asarray(self.matrix @ control)

    def rows_touched_by(self, changed: NDArray[np.int64]) -> NDArray[np.int64]:
        """The points that depend on any of the ``changed`` control points."""
        columns = self.by_column
        parts = [columns.indices[columns.indptr[j] : columns.indptr[j + 1]] for j in changed]
        return np.unique(np.concatenate(parts)) if parts else np.array([], dtype=np.int64)

    def update(
        self, previous: Array, previous_control: Array, control: Array, changed: NDArray[np.int64]
    ) -> Array:
        """The mapped points for ``control``, from those for ``previous_control``, which differs
        only at ``changed``: the map is linear, so only the points that depend on a changed
        control point move, by its move times their weight."""
        columns = self.by_column
        out = previous.copy()
        for j in changed:
            start, end = columns.indptr[j], columns.indptr[j + 1]
            rows, weights = columns.indices[start:end], columns.data[start:end]
            out[rows] += weights[:, None] * (control[j] - previous_control[j])
        return out

    @property
    def by_column(self) -> scipy.sparse.csc_matrix:
        cached = self.__dict__.get("_by_column")
        if cached is None:
            cached = self.matrix.tocsc()
            object.__setattr__(self, "_by_column", cached)
        return cached


def bind(
    points: Array, rest_control: Array, cells: NDArray[np.int64], tolerance: float = 1e-6
) -> CageMap:
    """Bind rest ``points`` (n, 3) to the cage with ``cells`` (m, 8) over ``rest_control``.

    Each point goes to a cell that holds it (parameters within [0, 1] up to ``tolerance``);
    a point just outside every cell goes to the nearest one, by how far its parameters stray.
    """
    best_cell = np.full(len(points), -1, dtype=np.int64)
    best_uvw = np.zeros((len(points), 3))
    best_stray = np.full(len(points), np.inf)
    for c, cell in enumerate(cells):
        corners = rest_control[cell]
        lo, hi = corners.min(axis=0) - 1.0, corners.max(axis=0) + 1.0
        near = np.flatnonzero(
            np.all((points >= lo) & (points <= hi), axis=1) & (best_stray > tolerance)
        )
        if len(near) == 0:
            continue
        uvw = invert(corners, points[near])
        stray = np.maximum(np.maximum(-uvw, uvw - 1).max(axis=1), 0.0)
        better = stray < best_stray[near]
        best_cell[near[better]] = c
        best_uvw[near[better]] = uvw[better]
        best_stray[near[better]] = stray[better]
    if np.any(best_cell < 0):
        missing = int((best_cell < 0).sum())
        raise ValueError(f"{missing} points lie in no cage cell")
    weights = _weights(best_uvw)
    columns = cells[best_cell]  # (n, 8) control point per weight
    rows = np.repeat(np.arange(len(points)), 8)
    matrix = scipy.sparse.csr_matrix(
        (weights.ravel(), (rows, columns.ravel())), shape=(len(points), len(rest_control))
    )
    return CageMap(matrix, best_cell, best_uvw)


# -- the cell's Jacobian, checked over the whole cell --------------------------------------------

_NODES = np.array([0.0, 0.5, 1.0])
# A quadratic's values at 0, 1/2, 1 → its Bernstein coefficients:
# b0 = f0, b1 = 2 f½ - (f0 + f1) / 2, b2 = f1.
_TO_BERNSTEIN = np.array([[1.0, 0.0, 0.0], [-0.5, 2.0, -0.5], [0.0, 0.0, 1.0]])
_GRID = np.array([[u, v, w] for u in _NODES for v in _NODES for w in _NODES])


def jacobian_bounds(corners: Array, rest: Array) -> tuple[float, float]:
    """(a lower bound of det J over the whole cell, relative to the rest cell's smallest; the
    smallest singular value of the deformation gradient F = J J_rest⁻¹ found).

    det J of a trilinear map is a polynomial of degree at most 2 in each parameter, so it is
    exact from its values on a 3 × 3 × 3 grid, and its tensor Bernstein coefficients bound it
    from below over the whole cell (a Bernstein polynomial lies within the hull of its
    coefficients): if they are all positive the cell is nowhere inverted or flat. The singular
    values of F say how much any length, hence any wall, is stretched or thinned; they are taken
    on the same grid.
    """
    jac = _derivatives(corners, _GRID)
    jac_rest = _derivatives(rest, _GRID)
    det = np.linalg.det(jac).reshape(3, 3, 3)
    coefficients = np.einsum("ai,bj,ck,ijk->abc", _TO_BERNSTEIN, _TO_BERNSTEIN, _TO_BERNSTEIN, det)
    rest_det = np.linalg.det(jac_rest).min()
    gradient = jac @ np.linalg.inv(jac_rest)
    singular = np.linalg.svd(gradient, compute_uv=False).min()
    return float(coefficients.min() / rest_det), float(singular)
