"""The four hands of the paper: their appendix rule sequences, parts, graphs and joints."""

from __future__ import annotations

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
SCISSORS_SIDE = "n(finger@90:j(distal:l(distal@270:j(distal:a(distal:t)))))"
KEYS = {
    "egg": f"w(up:c(left:c(up:k(finger:f2(branch0:{TIP},branch1:{TIP}))),"
    f"right:c(up:k(finger:f2(branch0:{TIP},branch1:{TIP})))));p",
    "wing_screw": "w(up:k(finger:s(distal:s(distal:s))));p",
    "water_bottle": f"w(up:c(up:c(up:k(finger:{SOLID4}),left:c,right:c),"
    f"left:n(finger:j(distal:l(distal:{SOLID4}))),right:n(finger:j(distal:l(distal:{SOLID4})))));p",
    "scissors": "w(up:c(up:c(up:n(finger:j(distal:l(distal:j(distal:a(distal:t)))))),"
    f"left:{SCISSORS_SIDE},right:{SCISSORS_SIDE}));p",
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
        (0, 2): "c",
        (0, 3): "n",
        (1, 1): "n",
    }
    for knuckle in design.palm_slots():
        assert _chain(design, _finger(design, knuckle)) == ["j", "l", "j", "a", "t"]
    by_node = {j.node: j.type for j in design.joints()}
    # The side fingers abduct at their proximal joint and flex at the distal one; the thumb flexes.
    assert by_node == {
        "j6": "pin ab/adduction", "j8": "pin flexion",
        "j11": "pin flexion", "j13": "pin flexion",
        "j16": "pin ab/adduction", "j18": "pin flexion",
    }  # fmt: skip


def test_the_four_hands_are_four_different_assemblies():
    keys = {PAPER_HANDS[name].design().key() for name in PAPER_HANDS}
    assert len(keys) == 4
