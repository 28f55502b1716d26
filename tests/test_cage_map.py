"""The cage map: exact on its own cage, glued across shared faces, and an honest fold check."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from handloom.parts.cage import box_cell, trilinear
from handloom.shape.cage_map import bind, invert, jacobian_bounds

CELL = box_cell((0, 0, 0), (24, 30, 24))


def test_binding_reproduces_the_rest_points_and_follows_the_cage() -> None:
    rng = np.random.default_rng(1)
    points = rng.uniform((0, 0, 0), (24, 30, 24), (200, 3))
    cage_map = bind(points, CELL, np.arange(8)[None, :])
    assert np.allclose(cage_map.apply(CELL), points)
    moved = CELL * np.array([1.5, 2.0, 0.5])  # a stretch maps every point by the same stretch
    assert np.allclose(cage_map.apply(moved), points * np.array([1.5, 2.0, 0.5]))


def test_inverting_a_skewed_cell() -> None:
    skewed = CELL + np.array([[0, 0, 0]] * 4 + [[5, 3, 0]] * 4)
    uvw = np.random.default_rng(2).uniform(0, 1, (50, 3))
    assert np.allclose(invert(skewed, trilinear(skewed, uvw)), uvw, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=0, max_value=2**31))
def test_two_cells_sharing_a_face_stay_glued_after_any_move(seed: int) -> None:
    """The watertight guarantee: points on a shared face map to the same place from both cells."""
    rng = np.random.default_rng(seed)
    lower = box_cell((0, 0, 0), (24, 30, 24))
    upper = box_cell((0, 30, 0), (24, 60, 24))
    control = np.vstack([lower, upper[[2, 3, 6, 7]]])  # upper's proximal face is lower's distal
    cells = np.array([[0, 1, 2, 3, 4, 5, 6, 7], [2, 3, 8, 9, 6, 7, 10, 11]])
    face = np.column_stack([rng.uniform(0, 24, 30), np.full(30, 30.0), rng.uniform(0, 24, 30)])
    moved = control + rng.normal(0, 4, control.shape)
    from_lower = bind(face, control, cells[:1]).apply(moved)
    from_upper = bind(face, control, cells[1:]).apply(moved)
    assert np.allclose(from_lower, from_upper, atol=1e-9)


def test_the_fold_check_sees_inside_the_cell_not_only_the_corners() -> None:
    from handloom.shape.cage_map import _derivatives

    rng = np.random.default_rng(3)
    grid = np.array(
        [
            [u, v, w]
            for u in np.linspace(0, 1, 11)
            for v in np.linspace(0, 1, 11)
            for w in np.linspace(0, 1, 11)
        ]
    )
    corners_only = np.array(
        [[u, v, w] for u in (0, 1) for v in (0, 1) for w in (0, 1)], dtype=float
    )
    found = 0
    for _ in range(3000):
        cell = CELL + rng.normal(0, 9, CELL.shape)
        at_corners = np.linalg.det(_derivatives(cell, corners_only))
        inside = np.linalg.det(_derivatives(cell, grid))
        if at_corners.min() > 0 and inside.min() < 0:
            found += 1
            assert jacobian_bounds(cell, CELL)[0] <= 0, "a cell folded inside must be refused"
    assert found > 0, "the search found cells folded only inside"
    assert jacobian_bounds(CELL, CELL) == (1.0, 1.0) or np.allclose(
        jacobian_bounds(CELL, CELL), (1, 1)
    )
    squeezed = CELL * np.array([1.0, 0.5, 1.0])
    assert np.isclose(jacobian_bounds(squeezed, CELL)[1], 0.5)


def test_an_update_after_one_point_moves_equals_mapping_again() -> None:
    rng = np.random.default_rng(4)
    points = rng.uniform((0, 0, 0), (24, 30, 24), (300, 3))
    cage_map = bind(points, CELL, np.arange(8)[None, :])
    before = CELL.copy()
    after = CELL.copy()
    after[5] += (3.0, -2.0, 1.0)
    updated = cage_map.update(cage_map.apply(before), before, after, np.array([5]))
    assert np.allclose(updated, cage_map.apply(after))
    assert (
        len(cage_map.rows_touched_by(np.array([5]))) == 300
    )  # one cell: every point depends on it
