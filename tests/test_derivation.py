"""Applying rules: what changes, what never changes, and the reasons a rule does not apply."""

from __future__ import annotations

import pytest

from conftest import s
from handloom.errors import RuleNotApplicable, UnknownNode
from handloom.grammar.derivation import applicable_steps, apply_step, check_step, derive
from handloom.grammar.design import empty_design

EGG_PALM = [
    s("Rp1", "W0", side="up"),
    s("Rp5", "C1", side="left"),
    s("Rp4", "C2", side="up"),
    s("Rp7", "C2"),
    s("Rp5", "C1", side="right"),
    s("Rp4", "C4", side="up"),
    s("Rp7", "C4"),
    s("Rp7", "C1"),
]


def test_the_empty_design_is_the_wrist_alone(grammar):
    design = empty_design(grammar)
    assert [n.name for n in design.nodes.values()] == ["W0"]
    assert design.open_symbols() == ["W0", "P"]
    assert not design.complete
    assert {a.step.describe() for a in applicable_steps(design)} == {
        f"{rule} at W0 side {side}"
        for rule in ("Rp1", "Rp2", "Rp3")
        for side in ("up", "left", "right")
    }


def test_apply_returns_a_new_design_and_leaves_the_old_one_alone(grammar):
    before = derive(grammar, EGG_PALM[:2])
    key, nodes, steps = before.key(), dict(before.nodes), before.steps
    after, change = apply_step(before, s("Rp4", "C2", side="up"))
    assert before.key() == key and dict(before.nodes) == nodes and before.steps == steps
    assert after.key() != key
    assert change.added == (3,) and after.nodes[3].name == "k3" and after.nodes[3].cell == (-1, 2)
    assert change.relabelled == ()


def test_change_reports_relabels_including_the_palm_forming(grammar):
    palm = derive(grammar, EGG_PALM)
    after, change = apply_step(palm, s("Rf3", "k3"))
    assert change.added == (6,)
    assert change.relabelled == ((0, "W", "w"),)
    assert after.palm_formed and not palm.palm_formed
    fork, change = apply_step(after, s("Rf9", "B6", branches=3))
    assert change.relabelled == ((6, "B", "F"),) and fork.nodes[6].branches == 3


@pytest.mark.parametrize(
    ("prefix", "step", "reason"),
    [
        (
            [s("Rp1", "W0", side="up"), s("Rp5", "C1", side="left"), s("Rp5", "C2", side="down")],
            s("Rp1", "W0", side="left"),
            "Rp1 at W0 side left: cell (-1, 0) is taken by C3",
        ),
        (EGG_PALM[:2], s("Rp4", "C1", side="left"), "C1's left side carries C2"),
        (
            EGG_PALM[:1],
            s("Rp4", "C1", side="down"),
            "C1's down side is where it joins its parent W0",
        ),
        ([], s("Rp1", "W0", side="down"), "W0 has no side down to attach to (its mount)"),
        (EGG_PALM[:1], s("Rp5", "C1", side="left"), None),
        (EGG_PALM[:3], s("Rp4", "C1", side="left"), "C1's left side carries C2"),
        (EGG_PALM[:4], s("Rp7", "C2"), "Rp7 at C2: c2 is a terminal; Rp7 rewrites C"),
        (EGG_PALM[:4], s("Rf3", "k3"), "finger rules wait for the palm: C1 still open"),
        ([], s("Rf3", "W0"), "finger rules wait for the palm: it has no knuckle yet"),
        (EGG_PALM, s("Rf2", "P"), "P has k = 2: k3, k5 still free"),
        (EGG_PALM, s("Rf3", "C1"), "c1 has no finger port: Rf3 targets a knuckle"),
        (EGG_PALM, s("Rp9", "C1"), "Rp9: no such rule; the grammar has Rp1"),
        (EGG_PALM, s("Rf3", "k9"), "there is no node k9"),
        (EGG_PALM, s("Rf3", "C3"), "node 3 is k3, not C3"),
        (EGG_PALM, s("Rf3", "k3", side="up"), "Rf3 takes no side option"),
        (EGG_PALM[:1], s("Rp4", "C1"), "choose a side: up, down, left, right"),
        (EGG_PALM[:1], s("Rp1", "W0", side="left", turn=90), "Rp1 takes no turn option"),
        (EGG_PALM[:1], s("Rp7", "P"), "'P' is not a node name"),
    ],
)
def test_a_rule_that_does_not_apply_says_why(grammar, prefix, step, reason):
    design = derive(grammar, prefix)
    if reason is None:
        assert check_step(design, step) is None
        return
    key = design.key()
    with pytest.raises(RuleNotApplicable) as caught:
        apply_step(design, step)
    assert reason in str(caught.value), str(caught.value)
    assert str(caught.value).startswith(step.rule)
    assert design.key() == key


def test_option_values_outside_the_domain_are_refused(grammar):
    design = derive(grammar, [s("Rp2", "W0", side="up"), s("Rf3", "k1")])
    with pytest.raises(RuleNotApplicable, match="turn 45 is not one of 0, 90, 180, 270"):
        apply_step(design, s("Rf7", "B2", turn=45))
    with pytest.raises(RuleNotApplicable, match="branches 7 is not one of 2, 3"):
        apply_step(design, s("Rf9", "B2", branches=7))


def test_defaults_are_written_into_the_step(grammar):
    design = derive(grammar, [s("Rp2", "W0", side="up"), s("Rf3", "k1")])
    after, change = apply_step(design, s("Rf6", "B2"))
    assert change.step == s("Rf6", "B2", turn=0, branches=2)
    assert after.steps[-1] == change.step


def test_a_knuckle_may_not_point_into_an_occupied_cell(grammar):
    # C1 left of W0, then C2, C3 up the left column and C4 right of C3 on (0, 2): a knuckle up of
    # W0 would sit on (0, 1) and point its finger into C4.
    crowded = derive(
        grammar,
        [
            s("Rp1", "W0", side="left"),
            s("Rp5", "C1", side="up"),
            s("Rp5", "C2", side="up"),
            s("Rp5", "C3", side="right"),
        ],
    )
    reason = check_step(crowded, s("Rp2", "W0", side="up"))
    assert reason == "Rp2 at W0 side up: the new k's finger would face cell (0, 2), taken by C4"
    assert check_step(crowded, s("Rp1", "W0", side="up")) is None  # a connector may go there


def test_two_knuckles_may_not_point_into_the_same_cell(grammar):
    # k2 on (1, 1) points up at (1, 2); a knuckle on (1, 3) pointing down would face it too.
    design = derive(
        grammar,
        [
            s("Rp1", "W0", side="right"),
            s("Rp4", "C1", side="up"),
            s("Rp1", "W0", side="up"),
            s("Rp5", "C3", side="up"),
            s("Rp5", "C4", side="up"),
            s("Rp5", "C5", side="up"),
            s("Rp5", "C6", side="right"),
        ],
    )
    reason = check_step(design, s("Rp4", "C7", side="down"))
    assert reason == (
        "Rp4 at C7 side down: the new k's finger would face cell (1, 2), kept clear for k2's finger"
    )


def test_a_cell_in_front_of_a_knuckle_or_the_mount_stays_free(grammar):
    design = derive(grammar, [s("Rp1", "W0", side="left"), s("Rp4", "C1", side="up")])
    # k2 sits on (-1, 1) and keeps (-1, 2) clear.
    design = derive(grammar, [*design.steps, s("Rp1", "W0", side="up"), s("Rp5", "C3", side="up")])
    reason = check_step(design, s("Rp5", "C4", side="left"))
    assert reason == "Rp5 at C4 side left: cell (-1, 2) is kept clear in front of k2's finger"
    mount = derive(grammar, [s("Rp1", "W0", side="right"), s("Rp5", "C1", side="down")])
    reason = check_step(mount, s("Rp5", "C2", side="left"))
    assert reason == "Rp5 at C2 side left: cell (0, -1) is kept clear in front of W0's down"


def test_palm_rules_end_once_the_finger_grammar_starts(grammar):
    design = derive(grammar, [s("Rp2", "W0", side="up")])
    assert check_step(design, s("Rp1", "W0", side="left")) is None
    design, _ = apply_step(design, s("Rf3", "k1"))
    reason = check_step(design, s("Rp1", "w0", side="left"))
    assert reason == "Rp1 at w0 side left: the palm grammar is over: finger rules have been applied"


def test_forks_fill_branches_in_order_and_close_when_full(grammar):
    design = derive(
        grammar, [s("Rp2", "W0", side="up"), s("Rf3", "k1"), s("Rf9", "B2", branches=2)]
    )
    assert "F2 has k = 2: branch0, branch1 still free" in (
        check_step(design, s("Rf11", "F2")) or ""
    )
    design, first = apply_step(design, s("Rf10", "F2"))
    design, second = apply_step(design, s("Rf10", "F2"))
    assert [design.nodes[c.added[0]].parent_port for c in (first, second)] == ["branch0", "branch1"]
    assert "F2 has k = 0" in (check_step(design, s("Rf10", "F2")) or "")
    design, _ = apply_step(design, s("Rf11", "F2"))
    assert design.nodes[2].symbol == "f"


def test_names_resolve_by_number_with_the_letter_checked(grammar):
    design = derive(grammar, EGG_PALM)
    assert design.node("c1").id == 1 and design.node("C1").id == 1 and design.node("1").id == 1
    for odd in ("k" + "9" * 5000, "k٣", "", "P"):
        with pytest.raises(UnknownNode, match="is not a node name"):
            design.node(odd)
