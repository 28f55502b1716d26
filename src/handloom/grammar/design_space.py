"""The size of the design space, counted exactly (docs/design-space.md has the conventions).

Fingers are counted by dynamic programming over the finger rules: the number of finished
subtrees a part can grow into within a depth budget. Palms are counted by a memoized search over
the grid's open sides, grouped by their number of knuckles, and hands are counted from those
groups and the finger count. No design is listed one by one.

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
from dataclasses import dataclass, field
from functools import cache
from math import comb

from handloom.grammar.design import Node, kept_clear
from handloom.grammar.palm_grid import OPPOSITE, SIDES, Cell, Side, step
from handloom.grammar.rules import PORT_NEXT_FREE, PORT_SIDE, Grammar, RuleSpec, is_terminal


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


Edge = tuple[Cell, Side, str]  # a free side of a palm part: its cell, the side, its symbol


class PalmCounter:
    """Counts the distinct complete palms whose cells fit a g × g window, by their knuckles.

    A palm is a tree of grid cells grown from the wrist. The count decides the open sides (the
    frontier) one at a time, smallest first: leave it empty for good, or put a part there. Each
    tree is reached by exactly one sequence of decisions, and the palms that can still grow from
    a state depend only on the occupied cells, the cells kept clear and the frontier, so states
    are memoized and no palm is visited one by one.
    """

    def __init__(self, grammar: Grammar, grid: int) -> None:
        self.grammar = grammar
        self.grid = grid
        self.attaches, self.finishes, self.knuckles = _palm_tables(grammar)
        self._memo: dict[
            tuple[frozenset[Cell], frozenset[Cell], tuple[Edge, ...]], Counter[int]
        ] = {}

    def _sides(self, symbol: str) -> list[Side]:
        ports = self.grammar.ports_of(symbol, None)
        return [s for s in SIDES if s in ports]

    def _keep_clear(self, symbol: str, cell: Cell, facing: Side | None) -> list[Cell]:
        probe = Node(id=-1, symbol=symbol, cell=cell, facing=facing)
        return [ahead for ahead, _ in kept_clear(self.grammar, probe)]

    def _fits(self, cells: frozenset[Cell]) -> bool:
        xs = [c[0] for c in cells]
        ys = [c[1] for c in cells]
        return max(xs) - min(xs) < self.grid and max(ys) - min(ys) < self.grid

    def _edges(self, cell: Cell, symbol: str, entry: Side | None) -> list[Edge]:
        if symbol not in self.attaches:
            return []
        return [(cell, s, symbol) for s in self._sides(symbol) if s != entry]

    def by_knuckles(self) -> Counter[int]:
        """Complete palms (at least one knuckle) counted by their number of knuckles."""
        start = self.grammar.spec.start
        origin: Cell = (0, 0)
        reserved = frozenset(self._keep_clear(start, origin, None))
        grown = self._grow(
            frozenset([origin]), reserved, tuple(sorted(self._edges(origin, start, None)))
        )
        weight = self.finishes.get(start, 0)
        return Counter({k: n * weight for k, n in grown.items() if k > 0 and n})

    def _grow(
        self, occupied: frozenset[Cell], reserved: frozenset[Cell], frontier: tuple[Edge, ...]
    ) -> Counter[int]:
        """Ways to finish the palm from this state, by the knuckles they add."""
        blocked = occupied | reserved
        frontier = tuple(e for e in frontier if step(e[0], e[1]) not in blocked)
        if not frontier:
            return Counter({0: 1})
        key = (occupied, reserved, frontier)
        if key in self._memo:
            return self._memo[key]
        (parent, side, parent_symbol), rest = frontier[0], frontier[1:]
        result = Counter(self._grow(occupied, reserved, rest))  # this side stays empty
        cell = step(parent, side)
        if self._fits(occupied | {cell}):
            for symbol in sorted(self.attaches.get(parent_symbol, ())):
                ahead = self._keep_clear(symbol, cell, side)
                if any(c in blocked or c == cell for c in ahead):
                    continue
                weight = self.finishes.get(symbol, 0)
                if weight == 0:
                    continue
                grown = self._grow(
                    occupied | {cell},
                    reserved | frozenset(ahead),
                    tuple(sorted(rest + tuple(self._edges(cell, symbol, OPPOSITE[side])))),
                )
                added = int(symbol in self.knuckles)
                for knuckles, ways in grown.items():
                    result[knuckles + added] += ways * weight
        self._memo[key] = result
        return result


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
    palms = PalmCounter(grammar, grid).by_knuckles()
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
    "PalmCounter",
    "UnsupportedGrammar",
    "count_design_space",
    "finger_choices",
    "finger_table",
]
