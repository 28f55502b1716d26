"""Design graph → assembly: placement, shared cage vertices, bodies and joints."""

from __future__ import annotations

import numpy as np
import pytest

from handloom.grammar.design import ROOT
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import MatingError, assemble
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import apply

HANDS = list(PAPER_HANDS)


@pytest.mark.parametrize("hand", HANDS)
def test_mating_faces_share_their_four_control_points(hand: str) -> None:
    design = PAPER_HANDS[hand].design()
    a = assemble(design)
    for node_id, placed in a.placed.items():
        if placed.node.parent is None:
            continue
        parent = a.placed[placed.node.parent]
        assert placed.entry is not None and placed.node.parent_port is not None
        mine = a.cage.index[node_id][list(placed.model.ports[placed.entry].cage_face)]
        theirs = a.cage.index[parent.node.id][
            list(parent.model.ports[placed.node.parent_port].cage_face)
        ]
        assert set(mine.tolist()) == set(theirs.tolist()), placed.name
        knit_mine = a.knit.index[node_id][list(placed.model.ports[placed.entry].knit_face)]
        knit_theirs = a.knit.index[parent.node.id][
            list(parent.model.ports[placed.node.parent_port].knit_face)
        ]
        assert set(knit_mine.tolist()) == set(knit_theirs.tolist()), placed.name
        # and the shared points are where both components put them
        local = placed.model.cage_vertices[list(placed.model.ports[placed.entry].cage_face)]
        assert np.allclose(
            np.sort(apply(placed.placement, local), axis=0),
            np.sort(a.cage.points[mine], axis=0),
            atol=1e-9,
        )
    total = sum(len(p.model.cage_vertices) for p in a.placed.values())
    merged = sum(4 for p in a.placed.values() if p.node.parent is not None)
    assert len(a.cage.points) == total - merged


def test_palm_cells_sit_on_their_grid_cells() -> None:
    a = assemble(PAPER_HANDS["water_bottle"].design())
    pitch = DIMENSIONS.palm_pitch
    for placed in a.placed.values():
        if placed.model.hollow:
            assert placed.node.cell is not None
            assert np.allclose(
                placed.placement[:3, 3],
                [placed.node.cell[0] * pitch, placed.node.cell[1] * pitch, 0],
            )


def test_turns_rotate_a_joint_about_the_finger_axis() -> None:
    a = assemble(PAPER_HANDS["scissors"].design())
    j11 = next(p for p in a.placed.values() if p.name == "j11")  # the middle finger's, turn 90
    axis = j11.placement[:3, :3] @ np.array([1.0, 0.0, 0.0])
    assert np.allclose(np.abs(axis), [0, 0, 1], atol=1e-9), (
        "turn 90: the pin stands up (ab/adduction)"
    )


@pytest.mark.parametrize("hand", HANDS)
def test_bodies_and_joints_follow_the_design(hand: str) -> None:
    design = PAPER_HANDS[hand].design()
    a = assemble(design)
    driven = {j.node for j in design.joints() if j.driven}
    assert {j.node for j in a.joints} == driven
    assert len(a.bodies) == len(driven) + 1
    assert a.bodies[0].name == "palm" and a.bodies[0].pieces[0][0] == ROOT
    for joint in a.joints:
        assert np.isclose(np.linalg.norm(joint.axis), 1)
        assert joint.child == f"segment-{joint.node}"
    assigned = {key for body in a.bodies for key in body.pieces}
    for node_id, placed in a.placed.items():
        labels = ["body"] if placed.model.kinematics is None else ["proximal", "distal"]
        for label in labels:
            assert (node_id, label) in assigned, (placed.name, label)


def test_a_locked_joint_fuses_its_parts() -> None:
    wing = assemble(PAPER_HANDS["wing_screw"].design())
    assert [b.name for b in wing.bodies] == ["palm"] and not wing.joints


def test_faces_that_do_not_meet_are_refused() -> None:
    from dataclasses import replace

    import handloom.parts.assembly as assembly_module

    design = PAPER_HANDS["wing_screw"].design()
    a = assemble(design)
    placed = dict(a.placed)
    s2 = next(k for k, p in placed.items() if p.name == "s2")
    placed[s2] = replace(placed[s2], placement=placed[s2].placement @ np.diag([1.1, 1.0, 1.0, 1.0]))
    with pytest.raises(
        MatingError, match="s2's cage face 'proximal' does not meet k1's face 'finger'"
    ):
        assembly_module._share(placed, "cage")


def test_partial_designs_assemble_and_render() -> None:
    from handloom.grammar.derivation import derive
    from handloom.make.hand_model import hand_meshes
    from handloom.make.render import GREEN, YELLOW

    full = PAPER_HANDS["egg"].design()
    partial = derive(full.grammar, full.steps[:9])
    assert not partial.complete
    meshes = hand_meshes(assemble(partial))
    colours = {c for _, _, c in meshes}
    assert GREEN in colours and YELLOW in colours
    assert all(m.is_watertight for _, m, _ in meshes)


@pytest.mark.parametrize("hand", HANDS)
def test_the_hand_cage_is_closed_and_the_knitting_surface_runs_across_mating_faces(
    hand: str,
) -> None:
    from handloom.make.hand_model import cage_mesh, knitting_mesh

    a = assemble(PAPER_HANDS[hand].design())
    cage = cage_mesh(a)
    assert cage.is_watertight, "shared faces drop out, the rest closes"
    knit = knitting_mesh(a)
    mated = sum(1 for p in a.placed.values() if p.node.parent is not None)
    all_faces = sum(6 * len(p.model.knit_cells) for p in a.placed.values())
    assert len(knit.faces) < 2 * (all_faces - mated)  # mating faces are open, both sides
    assert np.all(np.isin(np.unique(knit.faces), np.arange(len(a.knit.points))))
