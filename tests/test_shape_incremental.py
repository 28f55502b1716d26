"""Checking only what an edit moved gives the full check's verdict: on a paper hand, random
moves of a few control points (settled) are refused by the incremental check exactly when the
full check refuses them."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from handloom.shape.checks import check_shape
from handloom.shape.control_points import ShapeRefused
from handloom.shape.joints import settle_joints


@pytest.fixture(scope="module")
def egg():
    from handloom.studio.state import StudioState

    state = StudioState.open(ROOT / "examples" / "egg.json")
    return state.assembly, state.shape.points


def _verdict(assembly, points, accepted=None) -> str | None:
    try:
        check_shape(assembly, points, accepted)
    except ShapeRefused as error:
        return str(error)
    return None


moves = st.lists(
    st.tuples(st.integers(0, 10_000), st.tuples(*[st.floats(-25, 25)] * 3)),
    min_size=1, max_size=3,
)  # fmt: skip


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(moves=moves)
def test_the_incremental_check_agrees_with_the_full_one(egg, moves):
    assembly, accepted = egg
    points = accepted.copy()
    for vertex, offset in moves:
        points[vertex % len(points)] += offset
    try:
        points = settle_joints(assembly, points)
    except ShapeRefused:
        return
    full, incremental = _verdict(assembly, points), _verdict(assembly, points, accepted)
    assert (full is None) == (incremental is None), (full, incremental)


def test_a_drag_that_changes_nothing_elsewhere_keeps_every_other_joint_exactly(egg):
    assembly, loaded = egg
    accepted = settle_joints(assembly, loaded)  # a file's numbers are rounded: settle once
    tip = assembly.design.node("t9").id
    vertex = int(assembly.cage.index[tip][-1])
    points = accepted.copy()
    points[vertex] += (0.5, 0.0, 0.0)
    settled = settle_joints(assembly, points)
    changed = np.flatnonzero(np.any(settled != accepted, axis=1))
    assert list(changed) == [vertex], "joints already settled keep their points bit for bit"
