"""The design graph: a rooted, port-labelled tree of component instances.

A :class:`Design` never changes once made. The derivation engine (``derivation.py``) makes a new
one for every rule it applies, sharing the untouched nodes with the old one, so keeping the old
design is all an undo needs.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Literal

from handloom.errors import UnknownNode
from handloom.grammar.palm_grid import Cell, Side, is_side, step
from handloom.grammar.rules import Grammar, is_terminal

ROOT = 0
JointType = Literal["pin flexion", "pin ab/adduction", "knuckle adduction"]


@dataclass(frozen=True, slots=True)
class Node:
    """One component instance, and the edge to its parent.

    ``cell`` is the grid cell of a palm part. ``facing`` is the side of its parent a palm part
    sits on (the way a knuckle's finger points). ``turn`` is the rotation, in degrees about the
    finger axis, of the edge from the parent. ``branches`` is a fork's branch count.
    """

    id: int
    symbol: str
    parent: int | None = None
    parent_port: str | None = None
    child_port: str | None = None
    turn: int = 0
    cell: Cell | None = None
    facing: Side | None = None
    branches: int | None = None

    @property
    def name(self) -> str:
        return f"{self.symbol}{self.id}"


@dataclass(frozen=True, slots=True)
class Step:
    """One rule application as a design file stores it: the rule, its target and its options."""

    rule: str
    at: str
    side: Side | None = None
    turn: int | None = None
    branches: int | None = None

    def options(self) -> dict[str, str | int]:
        """The options this step sets, in their fixed order."""
        values = {"side": self.side, "turn": self.turn, "branches": self.branches}
        return {name: value for name, value in values.items() if value is not None}

    def describe(self) -> str:
        options = [f"{name} {value}" for name, value in self.options().items()]
        return " ".join([self.rule, "at", self.at, *options])


@dataclass(frozen=True, slots=True)
class Joint:
    node: str
    type: JointType
    driven: bool


@dataclass(frozen=True)
class Design:
    """A design: the tree, the palm grid's occupancy, and the derivation that built it.

    ``children`` maps a node id to its occupied ports; ``cells`` maps an occupied grid cell to
    its node; ``reserved`` maps a cell kept clear (in front of a knuckle or the wrist mount) to
    the node and port keeping it. ``palm_formed`` turns true with the first finger rule, and
    ``palm_closed`` with the palm's closing rule (P becomes p).
    """

    grammar: Grammar
    nodes: Mapping[int, Node]
    children: Mapping[int, Mapping[str, int]]
    cells: Mapping[Cell, int]
    reserved: Mapping[Cell, tuple[int, str]]
    steps: tuple[Step, ...] = ()
    palm_formed: bool = False
    palm_closed: bool = False
    locked: frozenset[int] = frozenset()

    @property
    def next_id(self) -> int:
        return max(self.nodes) + 1

    # -- lookups -----------------------------------------------------------------------------

    def node(self, name: str) -> Node:
        """A node by its name (``C1``, ``c1``) or bare id (``1``); the letter is checked."""
        match = re.fullmatch(r"([A-Za-z]*)([0-9]{1,9})", name.strip())
        if match is None:
            raise UnknownNode(f"'{name}' is not a node name (a symbol and a number, like C1)")
        letters, number = match.group(1), int(match.group(2))
        node = self.nodes.get(number)
        if node is None:
            raise UnknownNode(f"there is no node {name}; nodes are {self._names_hint()}")
        if letters and letters.lower() != node.symbol.lower():
            raise UnknownNode(f"node {number} is {node.name}, not {name}")
        return node

    def node_now(self, name: str) -> Node | None:
        """The node a name (or bare id) named, under whatever symbol it has now (a rule may
        relabel Q8 as a8: the number stays), or None if there is no such node."""
        match = re.fullmatch(r"[A-Za-z]*([0-9]{1,9})", name.strip())
        return self.nodes.get(int(match.group(1))) if match else None

    def _names_hint(self) -> str:
        names = [n.name for n in self.nodes.values()]
        return ", ".join(names[:12]) + (", …" if len(names) > 12 else "")

    def free_ports(self, node: Node) -> tuple[str, ...]:
        taken = self.children.get(node.id, {})
        ports = self.grammar.ports_of(node.symbol, node.branches)
        return tuple(p for p in ports if p not in taken and p != node.child_port)

    def ordered_children(self, node: Node) -> Iterator[tuple[str, Node]]:
        """A node's children by the order of its ports."""
        taken = self.children.get(node.id, {})
        for port in self.grammar.ports_of(node.symbol, node.branches):
            if port in taken:
                yield port, self.nodes[taken[port]]

    def is_palm_part(self, node: Node) -> bool:
        return self.grammar.component_of(node.symbol).layer == "palm"

    # -- the palm as a whole (the parametric symbol P of the finger grammar) -------------------

    def palm_slots(self) -> list[Node]:
        """Palm parts that have the port the palm's parameter counts (the knuckles)."""
        port = self.grammar.palm.counts
        return [
            n
            for n in self.nodes.values()
            if self.is_palm_part(n) and self.grammar.port_spec(n.symbol, port) is not None
        ]

    def free_palm_slots(self) -> list[Node]:
        port = self.grammar.palm.counts
        return [n for n in self.palm_slots() if port not in self.children.get(n.id, {})]

    def palm_blockers(self) -> list[Node]:
        """Nodes whose symbols keep the palm from forming (open connectors)."""
        blocking = set(self.grammar.palm.forms_without)
        return [n for n in self.nodes.values() if n.symbol in blocking]

    def palm_symbol(self) -> str:
        """``P`` while the palm is open or formed, ``p`` once closed."""
        palm = self.grammar.palm
        return palm.closed if self.palm_closed else palm.symbol

    # -- summaries ---------------------------------------------------------------------------

    def open_symbols(self) -> list[str]:
        """Names of what is still non-terminal, the palm (``P``) included while it is open."""
        names = [n.name for n in self.nodes.values() if not is_terminal(n.symbol)]
        if not self.palm_closed:
            names.append(self.grammar.palm.symbol)
        return names

    @property
    def complete(self) -> bool:
        return self.palm_closed and all(is_terminal(n.symbol) for n in self.nodes.values())

    def counts(self) -> dict[str, int]:
        """Component instances by symbol, in the grammar's symbol order."""
        counted = Counter(n.symbol for n in self.nodes.values())
        return {s: counted[s] for s in self.grammar.spec.symbols if counted[s]}

    def fingertips(self) -> list[Node]:
        """Finger parts at the end of a finger: leaves that are not caps."""
        return [
            n
            for n in self.nodes.values()
            if not self.is_palm_part(n)
            and not self.children.get(n.id)
            and not self.grammar.component_of(n.symbol).cap
        ]

    def cumulative_turn(self, node: Node) -> int:
        """The turn of a part about the finger axis, summed from its palm part, mod 360."""
        total = 0
        current: Node | None = node
        while current is not None and not self.is_palm_part(current):
            total += current.turn
            current = self.nodes[current.parent] if current.parent is not None else None
        return total % 360

    def joints(self) -> list[Joint]:
        """Degrees of freedom in node order, with their type and whether a motor drives them."""
        joints = []
        for n in self.nodes.values():
            kind = self.grammar.component_of(n.symbol).joint
            if kind is None:
                continue
            if kind == "knuckle adduction":
                type_: JointType = "knuckle adduction"
            elif self.cumulative_turn(n) % 180 == 0:
                type_ = "pin flexion"
            else:
                type_ = "pin ab/adduction"
            joints.append(Joint(node=n.name, type=type_, driven=not self.is_fixed(n)))
        return joints

    def moves_nothing(self, node: Node) -> bool:
        """True for a joint whose distal side carries only caps (a knuckle closed by Rf1): there
        is nothing for it to move, so it is built fused and no motor drives it. An open joint,
        with nothing attached yet, may still carry a finger."""
        stack = [self.nodes[c] for c in self.children.get(node.id, {}).values()]
        if not stack:
            return False
        while stack:
            current = stack.pop()
            if not self.grammar.component_of(current.symbol).cap:
                return False
            stack.extend(self.nodes[c] for c in self.children.get(current.id, {}).values())
        return True

    def is_fixed(self, node: Node) -> bool:
        """A joint that does not turn: locked by the designer, or moving nothing."""
        return node.id in self.locked or self.moves_nothing(node)

    # -- the canonical key -------------------------------------------------------------------

    def key(self) -> str:
        """The exact canonical form: equal for two derivations of the same assembly only.

        The tree is written depth-first with children in port order, each node as its symbol
        (a fork with its branch count) and each edge as its parent port (with ``@turn`` when
        turned). Node ids and the order of derivation do not appear. The child's port is not
        written: it follows from the parent port and the child's component (a palm part enters
        through the side facing its parent, a finger part through its proximal end). Symbols
        are letters and port names identifiers, so the text parses back uniquely: no two trees
        share a key.
        """
        parts: list[str] = []
        stack: list[Node | str] = [self.nodes[ROOT]]
        while stack:
            item = stack.pop()
            if isinstance(item, str):
                parts.append(item)
                continue
            parts.append(item.symbol + (str(item.branches) if item.branches is not None else ""))
            kids = list(self.ordered_children(item))
            if not kids:
                continue
            pending: list[Node | str] = ["("]
            for i, (port, child) in enumerate(kids):
                turn = f"@{child.turn}" if child.turn else ""
                pending += [("," if i else "") + f"{port}{turn}:", child]
            pending.append(")")
            stack.extend(reversed(pending))
        return "".join(parts) + (f";{self.palm_symbol()}" if self.palm_closed else "")

    def to_networkx(self) -> object:
        """The design graph as a ``networkx.DiGraph`` (parent → child), for analysis tools."""
        import networkx as nx

        graph = nx.DiGraph()
        for n in self.nodes.values():
            graph.add_node(
                n.name,
                symbol=n.symbol,
                component=self.grammar.component_id(n.symbol),
                terminal=is_terminal(n.symbol),
                cell=n.cell,
                branches=n.branches,
            )
            if n.parent is not None:
                graph.add_edge(
                    self.nodes[n.parent].name,
                    n.name,
                    parent_port=n.parent_port,
                    child_port=n.child_port,
                    turn=n.turn,
                )
        return graph


def with_locks(design: Design, locked: frozenset[int]) -> Design:
    """``design`` with these joints locked; ids that are not (or no longer) joints are dropped."""
    joints = frozenset(
        i
        for i in locked
        if i in design.nodes and design.grammar.component_of(design.nodes[i].symbol).joint
    )
    return replace(design, locked=joints)


def empty_design(grammar: Grammar) -> Design:
    """The start of every derivation: the grammar's start symbol alone, on grid cell (0, 0)."""
    root = Node(id=ROOT, symbol=grammar.spec.start, cell=(0, 0))
    reserved = dict(kept_clear(grammar, root))
    return Design(
        grammar=grammar, nodes={ROOT: root}, children={}, cells={(0, 0): ROOT}, reserved=reserved
    )


def port_facing(grammar: Grammar, node: Node, port: str) -> Side | None:
    """The side a palm part's port faces on the grid."""
    spec = grammar.port_spec(node.symbol, port)
    if spec is None or node.cell is None:
        return None
    if spec.facing == "outward":
        return node.facing
    if spec.facing is not None:
        return spec.facing
    return port if is_side(port) else None  # type: ignore[return-value]


def kept_clear(grammar: Grammar, node: Node) -> Iterator[tuple[Cell, tuple[int, str]]]:
    """The cells a palm part keeps clear in front of its keep-clear ports."""
    if node.cell is None:
        return
    for port in grammar.component_of(node.symbol).ports:
        facing = port_facing(grammar, node, port.name)
        if port.keep_clear and facing is not None:
            yield step(node.cell, facing), (node.id, port.name)
