"""The design-space counts agree with brute-force enumeration through the derivation engine."""

from __future__ import annotations

from functools import cache

import pytest

from conftest import REFERENCE_TOML, s
from handloom.grammar.derivation import applicable_steps, apply_step, derive
from handloom.grammar.design import Design
from handloom.grammar.design_space import count_design_space, finger_choices, finger_table
from handloom.grammar.rules import Grammar, parse_grammar, reference_grammar

GRAMMAR = reference_grammar()
# Fewer option values keep the enumeration small enough to reach the joint rules (3 segments).
SMALL = parse_grammar(
    REFERENCE_TOML.read_text()
    .replace("values = [0, 90, 180, 270]", "values = [0, 90]")
    .replace("values = [2, 3]", "values = [2]"),
    "small",
)


def finger_depth(design: Design) -> int:
    """The most finger parts on a path from a palm part to a leaf."""

    @cache
    def depth(node_id: int) -> int:
        node = design.nodes[node_id]
        below = [depth(c.id) for _, c in design.ordered_children(node)]
        own = 0 if design.is_palm_part(node) else 1
        return own + max(below, default=0)

    return depth(0)


def palm_fits(design: Design, grid: int) -> bool:
    cells = [n.cell for n in design.nodes.values() if n.cell is not None]
    xs, ys = [c[0] for c in cells], [c[1] for c in cells]
    return max(xs) - min(xs) < grid and max(ys) - min(ys) < grid


def fingers_of(design: Design) -> int:
    """Knuckles that carry a finger (not a cap)."""
    count = 0
    for knuckle in design.palm_slots():
        for _, child in design.ordered_children(knuckle):
            count += not design.grammar.component_of(child.symbol).cap
    return count


def enumerate_complete(start: Design, keep) -> set[str]:
    """Keys of every complete design reachable from ``start`` through designs that ``keep``."""
    seen: set[str] = set()
    complete: set[str] = set()
    stack = [start]
    while stack:
        design = stack.pop()
        for application in applicable_steps(design):
            after, _ = apply_step(design, application.step)
            key = after.key()
            if key in seen or not keep(after):
                continue
            seen.add(key)
            if after.complete:
                complete.add(key)
            else:
                stack.append(after)
    return complete


@pytest.mark.parametrize(
    ("grammar", "segments"),
    [(GRAMMAR, 1), (GRAMMAR, 2), (SMALL, 1), (SMALL, 2), (SMALL, 3)],
    ids=["reference-1", "reference-2", "small-1", "small-2", "small-3"],
)
def test_finger_count_matches_enumeration(grammar: Grammar, segments: int):
    one_knuckle = derive(grammar, [s("Rp2", "W0", side="up")])
    hands = enumerate_complete(
        one_knuckle, lambda d: finger_depth(d) <= segments and len(d.cells) == 2
    )
    fingers, caps = finger_choices(grammar, segments)
    assert caps == 1
    assert len(hands) == fingers + caps


@pytest.mark.parametrize(("grid", "max_fingers"), [(1, 6), (2, 0), (2, 1), (2, 3)])
def test_hand_count_matches_enumeration(grid, max_fingers):
    start = derive(GRAMMAR, [])
    hands = enumerate_complete(
        start,
        lambda d: palm_fits(d, grid) and finger_depth(d) <= 1 and fingers_of(d) <= max_fingers,
    )
    counted = count_design_space(GRAMMAR, grid=grid, max_fingers=max_fingers, max_segments=1)
    assert counted.hands == len(hands)


def test_known_values():
    assert finger_table(GRAMMAR, 4) == [(1, 2), (2, 15), (3, 3668), (4, 49363562333)]
    result = count_design_space(GRAMMAR, grid=3, max_fingers=6, max_segments=3)
    assert result.palms == 59792
    assert result.palms_by_knuckles == {1: 13204, 2: 21772, 3: 17120, 4: 6544, 5: 1088, 6: 64}
    assert result.hands == 156847337005792972930368


def test_fewer_fingers_allowed_means_fewer_hands():
    # A 2 x 2 window holds at most two knuckles, so allowing a third finger changes nothing.
    counts = [count_design_space(GRAMMAR, 2, m, 2).hands for m in range(0, 4)]
    assert counts[0] < counts[1] < counts[2] == counts[3]
