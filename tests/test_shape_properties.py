"""Properties of shaping on random complete designs: legal edits keep every part printable and
shared faces shared; illegal ones are refused and change nothing."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from handloom.grammar.design import Design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.checks import check_part, intersections
from handloom.parts.dimensions import DEFAULT_PRINTER, DIMENSIONS, PRINTERS
from handloom.parts.fitting_steps import collision_of
from handloom.parts.print_parts import print_parts
from handloom.shape.control_points import ShapeRefused, rest_shape
from handloom.shape.deformed_parts import deform_parts
from handloom.shape.edits import Edit, apply_edit, finger_nodes

GRAMMAR = reference_grammar()
# Derandomized: CI sees the same examples every run (these build real parts, so few run);
# raise max_examples locally to explore further.
SETTINGS = settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


@st.composite
def designs(draw: st.DrawFn) -> Design:
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    size = draw(st.integers(min_value=6, max_value=20))
    return random_design(GRAMMAR, seed, size=size, veto=collision_of)


def _fingers(assembly: Assembly) -> int:
    design = assembly.design
    return sum(1 for n in design.palm_slots() if design.children.get(n.id))


def _shared_faces_shared(assembly: Assembly, points: np.ndarray) -> bool:
    for node_id, placed in assembly.placed.items():
        if placed.node.parent is None or placed.entry is None:
            continue
        parent = assembly.placed[placed.node.parent]
        assert placed.node.parent_port is not None
        mine = assembly.cage.index[node_id][list(placed.model.ports[placed.entry].cage_face)]
        theirs = assembly.cage.index[parent.node.id][
            list(parent.model.ports[placed.node.parent_port].cage_face)
        ]
        if not np.allclose(np.sort(points[mine], axis=0), np.sort(points[theirs], axis=0)):
            return False
    return True


@SETTINGS
@given(
    designs(),
    st.sampled_from(["lengthen", "widen", "thicken", "taper", "shear", "bend"]),
    st.data(),
)
def test_legal_edits_on_random_designs_keep_every_part_printable(
    design: Design, op: str, data: st.DataObject
) -> None:
    assembly = assemble(design)
    assume(_fingers(assembly) > 0)
    finger = data.draw(st.integers(min_value=1, max_value=_fingers(assembly)))
    assume(finger_nodes(assembly, finger))
    amount = data.draw(st.floats(min_value=0.85, max_value=1.25))
    by = amount if op not in ("shear", "bend") else (amount - 1) * 40
    try:
        shape = apply_edit(assembly, rest_shape(assembly), Edit(op, finger=finger, by=by))
    except ShapeRefused:
        assume(False)
        return
    assert _shared_faces_shared(assembly, shape.points)
    parts, _ = deform_parts(assembly, print_parts(assembly), shape)
    printer = PRINTERS[DEFAULT_PRINTER]
    for part in parts.parts:
        report = check_part(part.name, part.solid, part.mesh(), printer)
        assert report.watertight and report.winding_consistent and report.volume > 0, part.name
        assert report.bodies == 1 and report.min_wall >= DIMENSIONS.min_wall, (
            op,
            finger,
            by,
            part.name,
        )
    solids = {p.name: p.solid for p in parts.parts} | {
        f"pin {q.joint}": q.solid for q in parts.pins
    }
    assert intersections(solids) == []


@SETTINGS
@given(designs(), st.sampled_from(["squeeze", "fold", "far"]), st.data())
def test_illegal_edits_on_random_designs_are_refused_and_change_nothing(
    design: Design, kind: str, data: st.DataObject
) -> None:
    assembly = assemble(design)
    shape = rest_shape(assembly)
    before = shape.points.copy()
    finger_parts = [n for n, p in assembly.placed.items() if not p.model.hollow]
    assume(finger_parts)
    node_id = data.draw(st.sampled_from(finger_parts))
    index = assembly.cage.index[node_id]
    if kind == "squeeze":  # a part with thin walls (next to channels, skins) squeezed to 0.25
        from handloom.shape.checks import _least_stretch

        thin = [
            n for n, least in _least_stretch(assembly).items() if least > 0.25 and n in finger_parts
        ]
        assume(thin)
        node_id = data.draw(st.sampled_from(thin))
        edit = Edit("thicken", part=assembly.placed[node_id].name, by=0.25)
    elif kind == "fold":  # a corner pushed through the opposite one
        # Not a corner a joint shares: joints are projected back to a round pin, which would
        # turn the fold into a legal (different) shape.
        in_joints = {
            int(i)
            for n, p in assembly.placed.items()
            if p.model.kinematics is not None
            for i in assembly.cage.index[n]
        }
        free = [k for k in range(8) if int(index[k]) not in in_joints]
        assume(free)
        k = free[0]
        corner, opposite = shape.points[index[k]], shape.points[index[7 - k]]
        edit = Edit("move", vertex=int(index[k]), to=tuple(opposite + (opposite - corner) * 0.3))
    else:  # a corner dragged a metre away
        edit = Edit("move", vertex=int(index[0]), to=tuple(shape.points[index[0]] + 1000.0))
    try:
        apply_edit(assembly, shape, edit)
    except ShapeRefused:
        pass
    else:
        raise AssertionError(f"{kind} edit on {assembly.placed[node_id].name} was accepted")
    assert np.array_equal(shape.points, before)
