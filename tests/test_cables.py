"""Cable routing: two cables per driven joint, each in its own lane, wrist to joint."""

from __future__ import annotations

import numpy as np
import pytest

from geometry_helpers import checked_paper_hand
from handloom.grammar.derivation import derive
from handloom.grammar.design import Step
from handloom.paper.hands import PAPER_HANDS
from handloom.parts import solids
from handloom.parts.assembly import assemble
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.cables import CableRoutingError, route_cables
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import apply
from handloom.parts.print_parts import placed_pieces

HANDS = list(PAPER_HANDS)


@pytest.mark.parametrize("hand", HANDS)
def test_every_driven_joint_has_two_cables_from_the_wrist_to_itself(hand: str) -> None:
    design = PAPER_HANDS[hand].design()
    a = assemble(design)
    routing = route_cables(a)
    driven = [j.node for j in design.joints() if j.driven]
    assert sorted(c.joint for c in routing.cables) == sorted(driven * 2)
    mount = np.array([0.0, -DIMENSIONS.palm_pitch / 2, 0.0])
    by_name = {p.name: p for p in a.placed.values()}
    for cable in routing.cables:
        assert np.allclose(cable.path[0], mount), "starts at the wrist's mounting face"
        assert cable.nodes[0] == "w0" and cable.nodes[-1] == cable.joint
        joint = by_name[cable.joint]
        end = apply(np.linalg.inv(joint.placement), cable.path[-1:])[0]
        lo, hi = joint.model.cage_vertices.min(axis=0), joint.model.cage_vertices.max(axis=0)
        assert np.all(end >= lo) and np.all(end <= hi), "ends in its joint"


@pytest.mark.parametrize("hand", HANDS)
def test_cables_pull_on_their_own_side_and_never_share_a_lane(hand: str) -> None:
    a = assemble(PAPER_HANDS[hand].design())
    routing = route_cables(a)
    by_name = {p.name: p for p in a.placed.values()}
    for node_id, channels in routing.channels.items():
        starts = [tuple(np.round(c.start, 6)) for c in channels]
        assert len(starts) == len(set(starts)), (
            f"two channels share a lane in {a.placed[node_id].name}"
        )
    for cable in routing.cables:
        joint = by_name[cable.joint]
        if joint.model.kinematics is None or joint.model.kinematics.type != "pin flexion":
            continue
        end = apply(np.linalg.inv(joint.placement), cable.path[-1:])[0]
        assert (end[2] > 0) == (cable.side == "flexor"), "flexors on the palmar side"


@pytest.mark.parametrize("hand", HANDS)
def test_every_cable_way_is_clear_of_material(hand: str) -> None:
    assert checked_paper_hand(hand).blocked == ()


def test_a_cable_through_solid_material_is_found() -> None:
    a = assemble(PAPER_HANDS["egg"].design())
    routing = route_cables(a)
    pieces = placed_pieces(a)  # no channels cut
    fused = {body.name: solids.union(pieces[k] for k in body.pieces) for body in a.bodies}
    blocked = blocked_cables(routing.cables, fused)
    assert {j for j, _, _, _ in blocked} >= {"j7", "j10", "j14", "j17"}


def test_cable_lengths_follow_the_routed_path() -> None:
    routing = route_cables(assemble(PAPER_HANDS["egg"].design()))
    for cable in routing.cables:
        direct = np.linalg.norm(cable.path[-1] - cable.path[0])
        assert cable.length >= direct
        assert cable.length == pytest.approx(
            np.linalg.norm(np.diff(cable.path, axis=0), axis=1).sum()
        )


def test_too_many_joints_in_one_finger_is_a_clear_error(grammar: object) -> None:
    from handloom.grammar.rules import Grammar

    assert isinstance(grammar, Grammar)
    steps = [Step("Rp2", "W0", side="up"), Step("Rf3", "k1")]
    body = 2
    for _ in range(9):  # nine pin joints: 18 cables, 16 lanes
        steps.append(Step("Rf7", f"B{body}", turn=0))
        body += 2
    steps += [Step("Rf4", f"B{body}"), Step("Rf2", "P")]
    design = derive(grammar, steps)
    with pytest.raises(
        CableRoutingError, match="do not fit its 16 lanes, each on its pulling side"
    ):
        route_cables(assemble(design))
