"""The four hands of the paper, derived by replaying its appendix rule sequences.

Each recipe is the appendix's sequence of rule numbers with the targets and options that
reproduce the graphs of the authors' drawings (docs/paper-hands.md). The shipped files under
``examples/`` are written from these recipes; a test keeps them in step.
"""

from __future__ import annotations

from dataclasses import dataclass

from handloom.grammar.derivation import derive
from handloom.grammar.design import Design, Step, with_locks
from handloom.grammar.rules import Grammar, reference_grammar


@dataclass(frozen=True)
class PaperHand:
    name: str
    title: str
    steps: tuple[Step, ...]
    locked: tuple[str, ...] = ()  # joints the paper's hand does not drive

    def design(self, grammar: Grammar | None = None) -> Design:
        design = derive(grammar or reference_grammar(), self.steps)
        return with_locks(design, frozenset(design.node(name).id for name in self.locked))


def _s(rule: str, at: str, **options: str | int) -> Step:
    return Step(rule=rule, at=at, **options)  # type: ignore[arg-type]


def _egg_finger(knuckle: str, first: int, turns: tuple[int, int]) -> list[Step]:
    """Rf3, Rf9, Rf10, Rf8, Rf12, Rf10, Rf8, Rf12, Rf11: a fork with two jointed fingertips,
    their joints turned by ``turns``."""
    body, b1, q1, b2, q2 = first, first + 1, first + 2, first + 4, first + 5
    return [
        _s("Rf3", knuckle),
        _s("Rf9", f"B{body}", branches=2),
        _s("Rf10", f"F{body}"),
        _s("Rf8", f"B{b1}", turn=turns[0]),
        _s("Rf12", f"Q{q1}"),
        _s("Rf10", f"F{body}"),
        _s("Rf8", f"B{b2}", turn=turns[1]),
        _s("Rf12", f"Q{q2}"),
        _s("Rf11", f"F{body}"),
    ]


def _solid_chain(first: int, extra: int) -> list[Step]:
    """Rf14 ``extra`` times then Rf15, from the solid S{first}."""
    steps = [_s("Rf14", f"S{first + i}") for i in range(extra)]
    return [*steps, _s("Rf15", f"S{first + extra}")]


def _bottle_lower_finger(knuckle: str, first: int) -> list[Step]:
    """Rf3, Rf7, Rf5, Rf14 x3, Rf15: one joint, a phalanx and a four-segment solid."""
    return [
        _s("Rf3", knuckle),
        _s("Rf7", f"B{first}", turn=0),
        _s("Rf5", f"B{first + 2}"),
        *_solid_chain(first + 2, 3),
    ]


def _scissors_finger(knuckle: str, first: int, turns: tuple[int, int]) -> list[Step]:
    """Rf3, Rf7, Rf8, Rf12: two joints, a phalanx, an adapter and a rounded tip."""
    return [
        _s("Rf3", knuckle),
        _s("Rf7", f"B{first}", turn=turns[0]),
        _s("Rf8", f"B{first + 2}", turn=turns[1]),
        _s("Rf12", f"Q{first + 3}"),
    ]


EGG = PaperHand(
    name="egg",
    title="Egg picker: four jointed fingertips on two forks",
    steps=(
        _s("Rp1", "W0", side="up"),
        _s("Rp5", "C1", side="left"),
        _s("Rp4", "C2", side="up"),
        _s("Rp7", "C2"),
        _s("Rp5", "C1", side="right"),
        _s("Rp4", "C4", side="up"),
        _s("Rp7", "C4"),
        _s("Rp7", "C1"),
        # The two inner fingers (j10 on k3's fork, j14 on k5's) are turned to sweep toward
        # each other in the palm's plane, so their pads face across the egg: the knuckles
        # spread them over it and close them on its sides. The outer two flex (turn 0).
        *_egg_finger("k3", 6, (0, 90)),
        *_egg_finger("k5", 13, (270, 0)),
        _s("Rf2", "P"),
    ),
)

WING_SCREW = PaperHand(
    name="wing_screw",
    title="Wing screw driver: one rigid finger",
    steps=(
        _s("Rp2", "W0", side="up"),
        _s("Rf3", "k1"),
        _s("Rf5", "B2"),
        *_solid_chain(2, 2),
        _s("Rf2", "P"),
    ),
    # The paper: no moving part but the arm's wrist. Rp2 places an adduction knuckle, locked here.
    locked=("k1",),
)

WATER_BOTTLE = PaperHand(
    name="water_bottle",
    title="Water bottle sorter: an abducting upper finger and two flexing lower fingers",
    steps=(
        _s("Rp1", "W0", side="up"),
        _s("Rp6", "C1", side="left"),
        _s("Rp6", "C1", side="right"),
        _s("Rp5", "C1", side="up"),
        _s("Rp7", "C1"),
        _s("Rp4", "C4", side="up"),
        _s("Rp5", "C4", side="left"),
        _s("Rp5", "C4", side="right"),
        _s("Rp7", "C4"),
        _s("Rp7", "C6"),
        _s("Rp7", "C7"),
        # Upper (abduction/adduction) finger on the adduction knuckle.
        _s("Rf3", "k5"),
        _s("Rf5", "B8"),
        *_solid_chain(8, 3),
        # Lower (flexion/extension) fingers on the two no-adduction knuckles.
        *_bottle_lower_finger("n2", 12),
        *_bottle_lower_finger("n3", 18),
        _s("Rf2", "P"),
    ),
)

SCISSORS = PaperHand(
    name="scissors",
    title="Scissors: a thumb and two fingers that abduct to fill the larger handle",
    steps=(
        _s("Rp1", "W0", side="up"),
        _s("Rp6", "C1", side="left"),  # the thumb's knuckle, on the side
        _s("Rp5", "C1", side="right"),
        _s("Rp6", "C3", side="up"),  # the middle finger's
        _s("Rp7", "C3"),
        _s("Rp6", "C1", side="up"),  # the pointer's, beside the middle finger's
        _s("Rp7", "C1"),
        # The pointer and middle finger point the same way, side by side, to share the large
        # handle hole. Each abducts at its proximal joint, away from the other (the middle
        # finger turned 90, the pointer 270), and flexes at the distal one (turned back, 360 in
        # all). The thumb flexes at both joints.
        *_scissors_finger("n2", 6, (0, 0)),
        *_scissors_finger("n4", 11, (90, 270)),
        *_scissors_finger("n5", 16, (270, 90)),
        _s("Rf2", "P"),
    ),
)

PAPER_HANDS: dict[str, PaperHand] = {h.name: h for h in (EGG, WING_SCREW, WATER_BOTTLE, SCISSORS)}
