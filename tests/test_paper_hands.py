"""The four hands of the paper: their appendix rule sequences, parts, graphs and joints."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from handloom.paper.hands import PAPER_HANDS

EGG_FINGER = ["Rf3", "Rf9", "Rf10", "Rf8", "Rf12", "Rf10", "Rf8", "Rf12", "Rf11"]
BOTTLE_LOWER = ["Rf3", "Rf7", "Rf5", "Rf14", "Rf14", "Rf14", "Rf15"]
SCISSORS_FINGER = ["Rf3", "Rf7", "Rf8", "Rf12"]

# The appendix of the paper, rule by rule (grammar.md: the bottle's per-finger Rf2 is applied
# once, at the end).
APPENDIX = {
    "egg": [
        "Rp1", "Rp5", "Rp4", "Rp7", "Rp5", "Rp4", "Rp7", "Rp7", *EGG_FINGER, *EGG_FINGER, "Rf2",
    ],
    "wing_screw": ["Rp2", "Rf3", "Rf5", "Rf14", "Rf14", "Rf15", "Rf2"],
    "water_bottle": [
        "Rp1", "Rp6", "Rp6", "Rp5", "Rp7", "Rp4", "Rp5", "Rp5", "Rp7", "Rp7", "Rp7",
        "Rf3", "Rf5", "Rf14", "Rf14", "Rf14", "Rf15",
        *BOTTLE_LOWER, *BOTTLE_LOWER, "Rf2",
    ],
    "scissors": [
        "Rp1", "Rp6", "Rp5", "Rp6", "Rp7", "Rp6", "Rp7",
        *SCISSORS_FINGER, *SCISSORS_FINGER, *SCISSORS_FINGER, "Rf2",
    ],
}  # fmt: skip

COUNTS = {
    "egg": {"w": 1, "c": 3, "k": 2, "f": 2, "j": 4, "a": 4, "t": 4},
    "wing_screw": {"w": 1, "k": 1, "s": 3},
    "water_bottle": {"w": 1, "c": 4, "k": 1, "n": 2, "j": 2, "l": 2, "s": 12},
    "scissors": {"w": 1, "c": 2, "n": 3, "j": 6, "l": 3, "a": 3, "t": 3},
}

TIP = "j(distal:a(distal:t))"
SOLID4 = "s(distal:s(distal:s(distal:s)))"
SCISSORS_MIDDLE = "n(finger@90:j(distal:l(distal@270:j(distal:a(distal:t)))))"
SCISSORS_POINTER = "n(finger@270:j(distal:l(distal@90:j(distal:a(distal:t)))))"
KEYS = {
    # the two inner fingers turned to face each other across the egg (90 and 270)
    "egg": f"w(up:c(left:c(up:k(finger:f2(branch0:{TIP},branch1@90:{TIP}))),"
    f"right:c(up:k(finger:f2(branch0@270:{TIP},branch1:{TIP})))));p",
    "wing_screw": "w(up:k(finger:s(distal:s(distal:s))));p",
    "water_bottle": f"w(up:c(up:c(up:k(finger:{SOLID4}),left:c,right:c),"
    f"left:n(finger:j(distal:l(distal:{SOLID4}))),right:n(finger:j(distal:l(distal:{SOLID4})))));p",
    "scissors": f"w(up:c(up:{SCISSORS_POINTER},left:n(finger:j(distal:l(distal:j(distal:a("
    f"distal:t))))),right:c(up:{SCISSORS_MIDDLE})));p",
}


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_each_hand_replays_the_appendix_sequence(name):
    design = PAPER_HANDS[name].design()
    assert [step.rule for step in design.steps] == APPENDIX[name]
    assert design.complete
    assert design.counts() == COUNTS[name]
    assert design.key() == KEYS[name]


def _cells(design):
    return {n.cell: n.symbol for n in design.nodes.values() if n.cell is not None}


def _chain(design, node):
    """Symbols from ``node`` down a finger that does not branch."""
    symbols = [node.symbol]
    while kids := list(design.ordered_children(node)):
        assert len(kids) == 1
        node = kids[0][1]
        symbols.append(node.symbol)
    return symbols


def _finger(design, knuckle):
    ((_, first),) = design.ordered_children(knuckle)
    return first


def test_egg_graph():
    design = PAPER_HANDS["egg"].design()
    assert _cells(design) == {
        (0, 0): "w", (-1, 1): "c", (0, 1): "c", (1, 1): "c", (-1, 2): "k", (1, 2): "k",
    }  # fmt: skip
    for knuckle in (n for n in design.nodes.values() if n.symbol == "k"):
        fork = _finger(design, knuckle)
        assert fork.symbol == "f" and fork.branches == 2
        branches = [child for _, child in design.ordered_children(fork)]
        assert [_chain(design, b) for b in branches] == [["j", "a", "t"], ["j", "a", "t"]]
    assert len(design.fingertips()) == 4


def test_wing_screw_graph_has_no_driven_joint():
    design = PAPER_HANDS["wing_screw"].design()
    knuckle = design.node("k1")
    assert _chain(design, _finger(design, knuckle)) == ["s", "s", "s"]
    assert [(j.type, j.driven) for j in design.joints()] == [("knuckle adduction", False)]


def test_water_bottle_graph():
    design = PAPER_HANDS["water_bottle"].design()
    assert _cells(design) == {
        (0, 0): "w", (0, 1): "c", (-1, 1): "n", (1, 1): "n",
        (0, 2): "c", (-1, 2): "c", (1, 2): "c", (0, 3): "k",
    }  # fmt: skip
    fingers = {n.cell: _chain(design, _finger(design, n)) for n in design.palm_slots()}
    assert fingers == {
        (0, 3): ["s"] * 4,
        (-1, 1): ["j", "l", "s", "s", "s", "s"],
        (1, 1): ["j", "l", "s", "s", "s", "s"],
    }
    assert [j.type for j in design.joints()] == ["knuckle adduction", "pin flexion", "pin flexion"]


def test_scissors_graph_and_joints():
    design = PAPER_HANDS["scissors"].design()
    assert _cells(design) == {
        (0, 0): "w",
        (0, 1): "c",
        (-1, 1): "n",
        (1, 1): "c",
        (1, 2): "n",
        (0, 2): "n",
    }
    for knuckle in design.palm_slots():
        assert _chain(design, _finger(design, knuckle)) == ["j", "l", "j", "a", "t"]
    by_node = {j.node: j.type for j in design.joints()}
    # The pointer and middle finger, side by side, abduct at their proximal joint and flex at the
    # distal one; the thumb, on the side, flexes.
    assert by_node == {
        "j6": "pin flexion", "j8": "pin flexion",
        "j11": "pin ab/adduction", "j13": "pin flexion",
        "j16": "pin ab/adduction", "j18": "pin flexion",
    }  # fmt: skip


def test_the_four_hands_are_four_different_assemblies():
    keys = {PAPER_HANDS[name].design().key() for name in PAPER_HANDS}
    assert len(keys) == 4


# The paper's shapes (section IV), measured on the shaped cage against the rest cage.


def _shaped(name):  # type: ignore[no-untyped-def]
    from handloom.paper.shapes import paper_shape
    from handloom.parts.assembly import assemble

    design = PAPER_HANDS[name].design()
    return assemble(design), paper_shape(name, design).points


def _faces(assembly, points, name):  # type: ignore[no-untyped-def]
    """The centres of a component's proximal (mating) face and of its far end, and its rest axes
    (origin, along, across, through)."""
    from handloom.shape.edits import component_frame

    node = assembly.design.node(name)
    origin, along, across, through, length = component_frame(
        assembly, assembly.cage.points, node.id
    )
    index = assembly.cage.index[node.id]
    rest = assembly.cage.points[index]
    near = (rest - origin) @ along < length / 2
    return (
        points[index][near].mean(axis=0),
        points[index][~near].mean(axis=0),
        along,
        across,
        through,
    )


def _length_and_lean(assembly, points, name):  # type: ignore[no-untyped-def]
    """How long a component is along its rest axis, and how far its far end has moved across
    (in the palm's plane) and through (toward the palm side) relative to its base, in mm."""
    near, far, along, across, through = _faces(assembly, points, name)
    span = far - near
    return float(span @ along), float(span @ across), float(span @ through)


def _end_width(assembly, points, name):  # type: ignore[no-untyped-def]
    """The width (across its rest axis, in the palm's plane) of a component's far end and of its
    base, in mm."""
    from handloom.shape.edits import component_frame

    node = assembly.design.node(name)
    origin, along, across, _, length = component_frame(assembly, assembly.cage.points, node.id)
    index = assembly.cage.index[node.id]
    far = (assembly.cage.points[index] - origin) @ along > length / 2
    width = points[index] @ across
    return float(np.ptp(width[far])), float(np.ptp(width[~far]))


BOTTLE_FINGERS = {
    "upper": (8, 9, 10, 11),
    "lower left": (14, 15, 16, 17),
    "lower right": (20, 21, 22, 23),
}


def test_bottle_every_solid_is_lengthened_and_sheared_so_the_fingers_curve():
    """'The manipulator's fingers [are] curved to better grasp round bottles by lengthening and
    shearing each of the solid (s) components': all twelve, on all three fingers."""
    assembly, shaped = _shaped("water_bottle")
    rest = assembly.cage.points
    for finger, solids in BOTTLE_FINGERS.items():
        leans = []
        for n in solids:
            rest_length, _, _ = _length_and_lean(assembly, rest, f"s{n}")
            length, sideways, toward_palm = _length_and_lean(assembly, shaped, f"s{n}")
            assert length > 1.1 * rest_length, f"{finger}: s{n} is not lengthened"
            assert abs(sideways) < 1e-6, f"{finger}: s{n} leans out of the finger's plane"
            assert toward_palm > 2.0, f"{finger}: s{n} is not sheared toward the palm side"
            leans.append(toward_palm / length)
        # Each solid leans more than the one before it: the finger curves, not only tilts.
        assert all(b > a for a, b in itertools.pairwise(leans)), (finger, leans)


def test_wing_screw_base_is_lengthened_and_sheared_and_the_tip_is_offset_not_tilted():
    """'The base of the finger is lengthened and offset (sheared)'; the second iteration
    'offset the fingertip from the axis of the wing screw so that the only required motion is
    rotation of the UR5 arm wrist'."""
    assembly, shaped = _shaped("wing_screw")
    rest = assembly.cage.points
    rest_length, _, _ = _length_and_lean(assembly, rest, "s2")
    length, sideways, _ = _length_and_lean(assembly, shaped, "s2")
    assert length > 1.3 * rest_length
    assert abs(sideways) > 15.0
    # The solids after the base only move: same size, no lean, so the tip stays parallel to
    # the wrist's axis.
    for name in ("s3", "s4"):
        index = assembly.cage.index[assembly.design.node(name).id]
        moved = shaped[index] - rest[index]
        assert np.allclose(moved, moved[0], atol=1e-6), f"{name} is reshaped, not only moved"
    # The wrist turns about the axis through the centre of its mounting face (-Y), along +Y.
    wrist = assembly.cage.index[assembly.design.node("w0").id]
    mount = rest[wrist][rest[wrist][:, 1] < rest[wrist][:, 1].mean()].mean(axis=0)
    tip_near, tip_far, _, _, _ = _faces(assembly, shaped, "s4")
    axis = np.array([0.0, 1.0, 0.0])
    tip_axis = (tip_far - tip_near) / np.linalg.norm(tip_far - tip_near)
    assert abs(tip_axis @ axis) > 1 - 1e-9, "the tip is tilted"
    off = tip_near - mount
    offset = np.linalg.norm(off - (off @ axis) * axis)
    half_width = _end_width(assembly, rest, "s4")[1] / 2
    assert offset > half_width, "the tip still straddles the screw's axis"
    assert offset == pytest.approx(abs(sideways))


EGG_WIDTH = 45.0  # mm, a large hen's egg (45 × 60 mm)
EGG_LOWER_TIPS = ("t9", "t12")  # the tips of the lower fork, f6 on k3
EGG_UPPER_TIPS = ("t16", "t19")


def test_egg_both_lower_fingertips_are_wider_at_the_tip():
    """'The two lower fingers ... are significantly wider at the tip to better cradle the wider
    base of the egg.' The lower fork is finger 1: both of its tips, not one tip per fork."""
    assembly, shaped = _shaped("egg")
    rest = assembly.cage.points
    lower_fork = {c.name for _, c in assembly.design.ordered_children(assembly.design.node("f6"))}
    assert {"j7", "j10"} == lower_fork
    upper = {name: _end_width(assembly, shaped, name)[0] for name in EGG_UPPER_TIPS}
    for name in EGG_LOWER_TIPS:
        rest_end, _ = _end_width(assembly, rest, name)
        end, base = _end_width(assembly, shaped, name)
        assert end > 1.4 * rest_end, f"{name} is not significantly wider at the tip"
        assert end > base + 5.0, f"{name} is no wider at its end than at its base"
        assert all(end > 1.4 * width for width in upper.values()), (name, upper)
    # The two pads close the gap between them: the egg's base rests on pad, not on two edges.
    ends = [_faces(assembly, p, name)[1] for p in (rest, shaped) for name in EGG_LOWER_TIPS]
    rest_gap = np.linalg.norm(ends[0] - ends[1]) - _end_width(assembly, rest, "t9")[0]
    assert rest_gap > EGG_WIDTH / 2
    widths = [_end_width(assembly, shaped, name)[0] for name in EGG_LOWER_TIPS]
    gap = np.linalg.norm(ends[2] - ends[3]) - sum(widths) / 2
    assert 0 < gap < EGG_WIDTH / 4
