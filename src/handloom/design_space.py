"""The size of the design space, counted exactly (docs/design-space.md has the conventions).

Fingers are counted by dynamic programming over the finger rules: the number of finished
subtrees a part can grow into within a depth budget. Palms are enumerated as trees on the grid
(there are few), grouped by their number of knuckles, and hands are counted from those groups
and the finger count without listing a single hand.

Conventions:
- a *finger* is what grows from one knuckle; its *segments* are the finger parts along a path
  from the knuckle to a fingertip, and a finger of at most n segments has no longer path;
- two designs are the same when their canonical keys are equal: same tree, same ports, same
  joint turns and fork branch counts (every turn and branch count of the grammar's options);
- a hand is a complete design: the palm within a g × g window of the grid (the wrist anywhere
  in it), every knuckle carrying a finger of at most n segments or a cap, at most m fingers.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from math import comb

from handloom.design import Node, kept_clear
from handloom.grammar import PORT_NEXT_FREE, PORT_SIDE, Grammar, RuleSpec, is_terminal
from handloom.grid import OPPOSITE, SIDES, Cell, Side, step


class UnsupportedGrammar(ValueError):
    """The grammar has a rule shape the counter cannot count exactly."""


@dataclass(frozen=True)
class DesignSpaceCount:
    grid: int
    max_fingers: int
    max_segments: int
    fingers: int  # distinct fingers of at most max_segments segments
    palms: int  # distinct complete palms in the grid window (with at least one knuckle)
    palms_by_knuckles: dict[int, int] = field(default_factory=dict)
    hands: int = 0


class FingerCounter:
    """Counts the finished subtrees a finger part can grow into, for a depth budget."""

    def __init__(self, grammar: Grammar) -> None:
        self.grammar = grammar
        self.rules = [r for r in grammar.spec.rules if r.grammar == "finger"]
        for rule in self.rules:
            self._check_countable(rule)
        self._count = cache(self._count_uncached)

    def _check_countable(self, rule: RuleSpec) -> None:
        if rule.port == PORT_SIDE:
            raise UnsupportedGrammar(
                f"{rule.id}: finger rules that choose a side cannot be counted"
            )
        for symbol in rule.attach[:-1]:
            if not is_terminal(symbol):
                raise UnsupportedGrammar(
                    f"{rule.id}: only the last part a finger rule attaches may be a non-terminal"
                )

    def _multiplicity(self, rule: RuleSpec) -> int:
        total = 1
        for option in rule.options:
            if option != "branches":
                total *= len(self.grammar.option_values(option))
        return total

    def _branch_choices(self, rule: RuleSpec) -> list[int | None]:
        if "branches" in rule.options:
            return [int(v) for v in self.grammar.option_values("branches")]
        return [None]

    def chain(self, symbols: tuple[str, ...], budget: int, branches: int | None = None) -> int:
        """Ways to finish a chain of new parts, the first one at depth 1 of ``budget``; a fork
        at its end gets ``branches``."""
        if len(symbols) > budget:
            return 0
        return self.grown(symbols[-1], budget - len(symbols) + 1, branches)

    def grown(self, symbol: str, budget: int, branches: int | None = None) -> int:
        """Finished subtrees of a fresh part ``symbol`` in ``budget`` levels (its own included)."""
        if budget <= 0:
            return 0
        if is_terminal(symbol):
            return 1
        if branches is None and self.grammar.component_of(symbol).branch_ports:
            branches = int(self.grammar.option_default("branches") or 0)
        return self._count(symbol, branches, 0, budget)

    def _is_fork(self, symbol: str) -> bool:
        return self.grammar.component_of(symbol).branch_ports

    def _count_uncached(self, symbol: str, branches: int | None, filled: int, budget: int) -> int:
        """Finished subtrees of a part ``symbol`` whose first ``filled`` ports are taken."""
        free = len(self.grammar.ports_of(symbol, branches)) - filled
        total = 0
        for rule in self.rules:
            if rule.lhs != symbol:
                continue
            if (rule.when == "k+" and free == 0) or (rule.when == "k0" and free > 0):
                continue
            head = rule.becomes or rule.lhs
            for choice in self._branch_choices(rule):
                fork_attached = any(self._is_fork(s) for s in rule.attach)
                if not self._is_fork(head):
                    head_branches = None
                elif choice is not None and not fork_attached:
                    head_branches = choice
                else:
                    head_branches = branches
                attached = 1
                if rule.attach:
                    attached = self.chain(
                        rule.attach, budget - 1, choice if fork_attached else None
                    )
                if attached == 0:
                    continue
                if is_terminal(head):
                    rest = 1
                elif head == symbol and head_branches == branches:
                    if rule.port != PORT_NEXT_FREE:
                        raise UnsupportedGrammar(
                            f"{rule.id}: a part that stays itself must fill its next free port"
                        )
                    rest = self._count(head, head_branches, filled + 1, budget)
                else:
                    rest = self._count(head, head_branches, 0, budget)
                total += self._multiplicity(rule) * attached * rest
        return total


def _palm_tables(grammar: Grammar) -> tuple[dict[str, set[str]], dict[str, int], set[str]]:
    """What each palm symbol can attach beside it, how many ways it can finish, the knuckles."""
    attaches: dict[str, set[str]] = {}
    finishes: Counter[str] = Counter()
    palm = grammar.palm
    for rule in grammar.spec.rules:
        if rule.grammar != "palm":
            continue
        if rule.port == PORT_SIDE:
            attaches.setdefault(rule.lhs, set()).add(rule.attach[0])
        elif not rule.attach and rule.becomes is not None and is_terminal(rule.becomes):
            finishes[rule.lhs] += 1
    for symbol in palm.on_form:
        finishes[symbol] += 1
    for symbol in grammar.spec.symbols:
        if is_terminal(symbol):
            finishes[symbol] = 1
    knuckles = {
        s
        for s in grammar.spec.symbols
        if grammar.component_of(s).layer == "palm" and grammar.port_spec(s, palm.counts)
    }
    return attaches, dict(finishes), knuckles


class PalmEnumerator:
    """Enumerates the distinct complete palms whose cells fit a g × g window of the grid."""

    def __init__(self, grammar: Grammar, grid: int) -> None:
        self.grammar = grammar
        self.grid = grid
        self.attaches, self.finishes, self.knuckles = _palm_tables(grammar)

    def _sides(self, symbol: str) -> list[Side]:
        ports = self.grammar.ports_of(symbol, None)
        return [s for s in SIDES if s in ports]

    def _keep_clear(self, symbol: str, cell: Cell, facing: Side | None) -> list[Cell]:
        probe = Node(id=-1, symbol=symbol, cell=cell, facing=facing)
        return [ahead for ahead, _ in kept_clear(self.grammar, probe)]

    def _fits(self, cells: list[Cell]) -> bool:
        xs = [c[0] for c in cells]
        ys = [c[1] for c in cells]
        return max(xs) - min(xs) < self.grid and max(ys) - min(ys) < self.grid

    def by_knuckles(self) -> Counter[int]:
        """Complete palms counted by their number of knuckles."""
        start = self.grammar.spec.start
        origin: Cell = (0, 0)
        occupied = {origin: start}
        reserved = set(self._keep_clear(start, origin, None))
        frontier = [(origin, side) for side in self._sides(start)] if start in self.attaches else []
        result: Counter[int] = Counter()
        for knuckles, weight in self._extend(
            occupied, reserved, frontier, 0, self.finishes.get(start, 0)
        ):
            result[knuckles] += weight
        return result

    def _extend(
        self,
        occupied: dict[Cell, str],
        reserved: set[Cell],
        frontier: list[tuple[Cell, Side]],
        knuckles: int,
        weight: int,
    ) -> Iterator[tuple[int, int]]:
        if weight == 0:
            return
        if not frontier:
            if knuckles:
                yield knuckles, weight
            return
        (parent, side), rest = frontier[0], frontier[1:]
        yield from self._extend(occupied, reserved, rest, knuckles, weight)
        cell = step(parent, side)
        if cell in occupied or cell in reserved or not self._fits([*occupied, cell]):
            return
        for symbol in sorted(self.attaches.get(occupied[parent], ())):
            ahead = self._keep_clear(symbol, cell, side)
            if any(c in occupied or c in reserved or c == cell for c in ahead):
                continue
            grows = (
                [(cell, s) for s in self._sides(symbol) if s != OPPOSITE[side]]
                if symbol in self.attaches
                else []
            )
            yield from self._extend(
                {**occupied, cell: symbol},
                reserved | set(ahead),
                rest + grows,
                knuckles + (symbol in self.knuckles),
                weight * self.finishes.get(symbol, 0),
            )


def finger_choices(grammar: Grammar, segments: int) -> tuple[int, int]:
    """Per free knuckle: (distinct fingers of at most ``segments`` segments, distinct caps)."""
    counter = FingerCounter(grammar)
    palm = grammar.palm
    fingers = caps = 0
    for rule in grammar.spec.rules:
        if rule.lhs != palm.symbol or not rule.attach:
            continue
        ways = counter.chain(rule.attach, segments)
        if all(grammar.component_of(s).cap for s in rule.attach):
            caps += ways
        else:
            fingers += ways
    return fingers, caps


def count_design_space(
    grammar: Grammar, grid: int = 3, max_fingers: int = 6, max_segments: int = 3
) -> DesignSpaceCount:
    """Exact sizes: fingers of at most ``max_segments`` segments; hands on a ``grid`` × ``grid``
    palm window with at most ``max_fingers`` fingers, each of at most ``max_segments`` segments."""
    if grid < 1 or max_fingers < 0 or max_segments < 1:
        raise ValueError("grid and max_segments are at least 1, max_fingers at least 0")
    fingers, caps = finger_choices(grammar, max_segments)
    palms = PalmEnumerator(grammar, grid).by_knuckles()
    hands = 0
    for knuckles, count in palms.items():
        ways = sum(
            comb(knuckles, i) * fingers**i * caps ** (knuckles - i)
            for i in range(min(knuckles, max_fingers) + 1)
        )
        hands += count * ways
    return DesignSpaceCount(
        grid=grid,
        max_fingers=max_fingers,
        max_segments=max_segments,
        fingers=fingers,
        palms=sum(palms.values()),
        palms_by_knuckles=dict(sorted(palms.items())),
        hands=hands,
    )


def finger_table(grammar: Grammar, up_to: int) -> list[tuple[int, int]]:
    """(segments, distinct fingers) for 1 .. ``up_to`` segments."""
    return [(n, finger_choices(grammar, n)[0]) for n in range(1, up_to + 1)]


__all__ = [
    "DesignSpaceCount",
    "FingerCounter",
    "PalmEnumerator",
    "UnsupportedGrammar",
    "count_design_space",
    "finger_choices",
    "finger_table",
]
