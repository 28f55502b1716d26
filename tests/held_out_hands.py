"""The hands issue 23 held out, grown step by step as a designer grows them with ``rules`` and
``apply``: each step taken only if it is offered (``parts/fitting_steps``), so a hand past a
physical limit stops at the first step that is not, with the reason ``apply`` gives.

The grammar-limit hands (a five-finger hand with three joints a finger, a full 3 × 3 palm with
six fingers, an all-turned and an all-spreading hand, each of nine or more driven joints) and,
beside each, the largest hand of its kind the box drives (eight driven joints)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from handloom.grammar.derivation import apply_step
from handloom.grammar.design import Design, Step, empty_design
from handloom.grammar.rules import reference_grammar
from handloom.parts.fitting_steps import apply_fitting_step, check_fitting_step

GRAMMAR = reference_grammar()


@dataclass(frozen=True)
class Grown:
    """A hand as far as it could be grown: complete, or stopped at a step not offered."""

    name: str
    design: Design
    refused: str | None  # the step that was not offered, and why; None: complete


class _Grower:
    def __init__(self, fitting: bool = True) -> None:
        self.design = empty_design(GRAMMAR)
        self.refused: str | None = None
        self.fitting = fitting  # False: the grammar alone, as a hand-written file may be

    def take(self, rule: str, at: str, **options: object) -> list[str]:
        """Apply the step if it is offered; the names of the parts it added."""
        if self.refused is not None:
            return []
        step = Step(rule, at, **options)  # type: ignore[arg-type]
        if not self.fitting:
            self.design, change = apply_step(self.design, step)
            return [self.design.nodes[i].name for i in change.added]
        reason = check_fitting_step(self.design, step)
        if reason is not None:
            self.refused = reason
            return []
        self.design, change = apply_fitting_step(self.design, step)
        return [self.design.nodes[i].name for i in change.added]

    def finger(self, knuckle: str, joints: int, turn: int = 0) -> None:
        """A finger on ``knuckle`` with ``joints`` pin joints, turned ``turn``, and a tip."""
        grown = self.take("Rf3", knuckle)
        if not grown:
            return
        body = grown[0]
        for _ in range(joints - 1):
            added = self.take("Rf7", body, turn=turn)
            if not added:
                return
            body = added[-1]
        if joints == 0:
            self.take("Rf4", body)
            return
        tip = self.take("Rf8", body, turn=turn)
        if tip:
            self.take("Rf12", tip[0])


def _five_knuckles(g: _Grower, knuckle_rule: tuple[str, str]) -> list[str]:
    """Five knuckles (``knuckle_rule``: beside the wrist, beside a connector): three facing up
    in a row, one facing left and one right, on two connectors beside the wrist."""
    beside_wrist, beside_connector = knuckle_rule
    (left,) = g.take("Rp1", "W0", side="left") or ["?"]
    (right,) = g.take("Rp1", "W0", side="right") or ["?"]
    knuckles = g.take(beside_wrist, "W0", side="up")
    for connector, side in ((left, "up"), (right, "up"), (left, "left"), (right, "right")):
        knuckles += g.take(beside_connector, connector, side=side)
    g.take("Rp7", left)
    g.take("Rp7", right)
    return knuckles


def five_fingers(
    joints: tuple[int, ...], turn: int = 0, spreading: bool = False, fitting: bool = True
) -> Grown:
    g = _Grower(fitting)
    rules = ("Rp2", "Rp4") if spreading else ("Rp3", "Rp6")
    for knuckle, count in zip(_five_knuckles(g, rules), joints, strict=False):
        g.finger(knuckle, count, turn)
    g.take("Rf2", "P")
    name = f"{'spreading ' if spreading else ''}five fingers {'-'.join(map(str, joints))}"
    return Grown(name + (f", turned {turn}" if turn else ""), g.design, g.refused)


def full_palm(joints: tuple[int, ...]) -> Grown:
    """A full 3 × 3 palm: the wrist at the bottom middle, two connectors above it, and six
    adduction knuckles, three facing left and three right, each with a finger."""
    g = _Grower()
    (low,) = g.take("Rp1", "W0", side="up") or ["?"]
    (high,) = g.take("Rp5", low, side="up") or ["?"]
    knuckles = g.take("Rp2", "W0", side="left") + g.take("Rp2", "W0", side="right")
    for connector in (low, high):
        for side in ("left", "right"):
            knuckles += g.take("Rp4", connector, side=side)
    g.take("Rp7", low)
    g.take("Rp7", high)
    for knuckle, count in zip(knuckles, joints, strict=False):
        g.finger(knuckle, count)
    g.take("Rf2", "P")
    return Grown(f"3 × 3 palm, six fingers {'-'.join(map(str, joints))}", g.design, g.refused)


HELD_OUT: dict[str, Callable[[], Grown]] = {
    # The grammar's limits, as the issue found them: 15 and 9 driven joints.
    "five fingers of three joints": lambda: five_fingers((3, 3, 3, 3, 3)),
    "3x3 palm, six fingers": lambda: full_palm((1, 1, 1, 0, 0, 0)),
    "all turned": lambda: five_fingers((2, 2, 2, 2, 1), turn=90),
    "all spreading": lambda: five_fingers((1, 1, 1, 1, 0), spreading=True),
    # The largest of each the box drives: eight driven joints.
    "five fingers, eight joints": lambda: five_fingers((2, 2, 2, 1, 1)),
    "3x3 palm, six fingers, eight joints": lambda: full_palm((1, 1, 0, 0, 0, 0)),
    "all turned, eight joints": lambda: five_fingers((2, 2, 2, 1, 1), turn=90),
    "all spreading, eight joints": lambda: five_fingers((1, 1, 1, 0, 0), spreading=True),
}
