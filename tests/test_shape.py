"""Shape edits: what they do, joints that stay round, glued faces, refusals that change nothing,
and reshaped hands that still build into printable parts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from handloom.grammar.derivation import apply_step
from handloom.grammar.design import Design, Step, empty_design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.checks import check_part, intersections
from handloom.parts.dimensions import DEFAULT_PRINTER, DIMENSIONS, PRINTERS
from handloom.parts.frames import apply
from handloom.parts.print_parts import print_parts
from handloom.shape.control_points import ShapeRefused, rest_shape
from handloom.shape.deformed_parts import deform_parts
from handloom.shape.edits import Edit, apply_edit, finger_nodes
from handloom.shape.joints import pin_roundness

EGG = assemble(PAPER_HANDS["egg"].design())
SCISSORS = assemble(PAPER_HANDS["scissors"].design())


def _tip(assembly, points, finger):  # type: ignore[no-untyped-def]
    nodes = finger_nodes(assembly, finger)
    return points[assembly.cage.index[nodes[-1]]].mean(axis=0)


def test_lengthening_a_finger_moves_its_tip_out_and_keeps_the_palm() -> None:
    rest = rest_shape(SCISSORS)
    longer = apply_edit(SCISSORS, rest, Edit("lengthen", finger=2, by=1.25))
    base = SCISSORS.cage.points[SCISSORS.cage.index[finger_nodes(SCISSORS, 2)[0]]].mean(axis=0)
    before = np.linalg.norm(_tip(SCISSORS, rest.points, 2) - base)
    after = np.linalg.norm(_tip(SCISSORS, longer.points, 2) - base)
    assert after > before * 1.1
    palm = [n for n, p in SCISSORS.placed.items() if p.model.hollow]
    for node_id in palm:
        index = SCISSORS.cage.index[node_id]
        assert np.allclose(longer.points[index], rest.points[index])


def test_joints_stay_round_after_edits() -> None:
    shape = rest_shape(EGG)
    for edit in (
        Edit("lengthen", finger=1, by=1.3),
        Edit("bend", finger=1, by=12),
        Edit("widen", finger=1, by=1.2),
    ):
        shape = apply_edit(EGG, shape, edit)
    joints = [n for n, p in EGG.placed.items() if p.model.kinematics is not None]
    assert max(pin_roundness(EGG, shape.points, n) for n in joints) < 1e-6
    # and the edits did change the joints' neighbours
    assert len(shape.moved(EGG)) > 5


def test_a_joint_widened_on_its_own_scales_along_its_pin() -> None:
    shape = apply_edit(EGG, rest_shape(EGG), Edit("widen", part="j7", by=1.2))
    node = EGG.design.node("j7").id
    assert pin_roundness(EGG, shape.points, node) < 1e-6


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        (Edit("widen", part="a8", by=0.5), "squeezed"),
        (Edit("lengthen", part="f6", by=0.5), "squeezed"),
        (Edit("shear", finger=1, by=-12), "t12 would overlap t16"),
        (Edit("widen", finger=9, by=1.1), "no finger 9"),
        (Edit("lengthen", finger=1, by=9), "between 0.2 and 5"),
        (Edit("move", vertex=10_000, to=(0, 0, 0)), "no control point"),
    ],
)
def test_illegal_edits_are_refused_with_the_reason_and_change_nothing(
    edit: Edit, reason: str
) -> None:
    shape = rest_shape(EGG)
    before = shape.points.copy()
    with pytest.raises(ShapeRefused, match=reason):
        apply_edit(EGG, shape, edit)
    assert np.array_equal(shape.points, before)


def test_moving_a_vertex_through_its_cell_is_a_fold() -> None:
    node = EGG.design.node("a8")
    index = EGG.cage.index[node.id]
    corner, opposite = EGG.cage.points[index[0]], EGG.cage.points[index[7]]
    through = opposite + (opposite - corner) * 0.2
    with pytest.raises(ShapeRefused, match=r"fold|squeezed|overlap"):
        apply_edit(EGG, rest_shape(EGG), Edit("move", vertex=int(index[0]), to=tuple(through)))


def test_a_reshaped_hand_builds_into_printable_parts() -> None:
    shape = rest_shape(EGG)
    for edit in (Edit("lengthen", finger=1, by=1.3), Edit("taper", finger=2, by=1.2)):
        shape = apply_edit(EGG, shape, edit)
    parts, joints = deform_parts(EGG, print_parts(EGG), shape)
    printer = PRINTERS[DEFAULT_PRINTER]
    for part in parts.parts:
        report = check_part(part.name, part.solid, part.mesh(), printer)
        assert report.problems == [], part.name
    solids = {p.name: p.solid for p in parts.parts} | {
        f"pin {q.joint}": q.solid for q in parts.pins
    }
    assert intersections(solids) == []
    assert all(np.isclose(np.linalg.norm(j.axis), 1) for j in joints)


EDIT_KINDS = st.sampled_from(["lengthen", "widen", "thicken", "taper", "shear", "bend"])


@settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(EDIT_KINDS, st.integers(min_value=1, max_value=3), st.floats(min_value=0.85, max_value=1.3))
def test_random_legal_edits_keep_parts_printable_and_faces_shared(
    op: str, finger: int, amount: float
) -> None:
    assembly = SCISSORS
    by = amount if op not in ("shear", "bend") else (amount - 1) * 40
    try:
        shape = apply_edit(assembly, rest_shape(assembly), Edit(op, finger=finger, by=by))
    except ShapeRefused:
        return  # refused edits are tested to change nothing above
    parts, _ = deform_parts(assembly, print_parts(assembly), shape)
    printer = PRINTERS[DEFAULT_PRINTER]
    for part in parts.parts:
        report = check_part(part.name, part.solid, part.mesh(), printer)
        assert [p for p in report.problems if "fit" not in p] == [], (op, finger, by, part.name)
        assert report.min_wall >= DIMENSIONS.min_wall


# A 2 × 2 block of palm cells: C3 and C4 touch at a corner but are not parent and child.
BLOCK = (("Rp1", "W0"), ("Rp5", "C1", "right"), ("Rp5", "C1", "up"), ("Rp5", "C2", "up"),
         ("Rp4", "C3", "up"))  # fmt: skip


def _layout(steps: tuple[tuple[str, ...], ...]) -> Design:
    design = empty_design(reference_grammar())
    for rule, at, *side in steps:
        design, _ = apply_step(design, Step(rule=rule, at=at, side=side[0] if side else "up"))
    return design


def _places(assembly: Assembly) -> list[list[tuple[int, int]]]:
    """Where the corners of two or more components coincide at rest: each place's (node, corner)
    pairs, found from the components' own placed cages (not from the shared index)."""
    found: dict[tuple[float, ...], list[tuple[int, int]]] = {}
    for node_id, placed in assembly.placed.items():
        for corner, x in enumerate(apply(placed.placement, placed.model.cage_vertices)):
            found.setdefault(tuple(np.round(x, 5)), []).append((node_id, corner))
    return [pairs for pairs in found.values() if len({n for n, _ in pairs}) > 1]


def _moving_every_shared_point_moves_every_cell_there(assembly: Assembly) -> int:
    """Move each place where cells meet; every cell's corner there must follow (no crack).
    Returns how many moves the checks accepted."""
    accepted = 0
    for pairs in _places(assembly):
        for vertex in sorted({int(assembly.cage.index[n][c]) for n, c in pairs}):  # each copy
            rest = assembly.cage.points[vertex]
            to = rest + np.array([0.0, 0.0, 3.0 if rest[2] >= 0 else -3.0])  # joints may settle it
            try:
                shape = apply_edit(
                    assembly, rest_shape(assembly), Edit("move", vertex=vertex, to=tuple(to))
                )
            except ShapeRefused:
                continue
            accepted += 1
            for node_id, corner in pairs:
                moved = shape.points[assembly.cage.index[node_id][corner]]
                assert np.allclose(moved, shape.points[vertex]), (
                    f"{assembly.placed[node_id].name}'s corner at {np.round(rest, 2)} stays "
                    f"behind when control point {vertex} moves: a crack"
                )
    return accepted


def test_cells_that_touch_share_their_control_points_and_move_together() -> None:
    block = assemble(_layout(BLOCK))
    names = {block.placed[n].name for pairs in _places(block) for n, _ in pairs}
    assert {"C3", "C4"} <= names  # the corner the two touch at is among the places
    assert _moving_every_shared_point_moves_every_cell_there(block) > 0


@settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(st.integers(min_value=0, max_value=2**32 - 1), st.integers(min_value=4, max_value=20))
def test_in_every_random_layout_touching_cells_move_together(seed: int, size: int) -> None:
    design = random_design(reference_grammar(), seed, size=size)
    _moving_every_shared_point_moves_every_cell_there(assemble(design))


@pytest.mark.parametrize("hand", list(PAPER_HANDS))
def test_the_shaped_paper_hands_build_into_printable_parts(hand: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from handloom.make.build import build
    from handloom.paper.shapes import paper_shape

    design = PAPER_HANDS[hand].design()
    shape = paper_shape(hand, design)
    assert shape.moved(assemble(design))
    result = build(design, tmp_path, pictures=False, shape=shape)
    assert result.problems == []
