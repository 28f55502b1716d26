"""Derivation: which rules apply to a design, and applying one.

``apply_step`` returns a new design and what changed; the old design is untouched. A rule that
does not apply raises :class:`RuleNotApplicable` with the reason, for example
``Rp4 at C1 side up: cell (-1, 2) is taken by k3``. ``applicable_steps`` lists exactly the steps
that ``apply_step`` accepts: both run the same checks.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import Any

from handloom.errors import RuleNotApplicable, UnknownNode
from handloom.grammar.design import Design, Node, Step, empty_design, kept_clear, port_facing
from handloom.grammar.palm_grid import OPPOSITE, Side, format_cell, step
from handloom.grammar.rules import PORT_NEXT_FREE, PORT_SIDE, Grammar, RuleSpec, is_terminal

OPTION_NAMES = ("side", "turn", "branches")
PROXIMAL = "proximal"


@dataclass(frozen=True)
class Change:
    """What a rule application changed, by node id: enough for an editor to update its view."""

    step: Step
    added: tuple[int, ...]
    relabelled: tuple[tuple[int, str, str], ...]  # (node id, old symbol, new symbol)
    removed: tuple[int, ...] = ()  # no rule of the reference grammar removes a part
    palm_closed: bool = False


def changed_parts(change: Change) -> tuple[int, ...]:
    """The nodes whose geometry a change touched: those added and those relabelled (a new
    symbol may have a different model)."""
    return (*change.added, *(i for i, _, _ in change.relabelled))


@dataclass(frozen=True)
class Application:
    """A step that applies to a design, with a one-line description for a designer."""

    step: Step
    description: str


@dataclass(frozen=True)
class _Plan:
    step: Step
    relabels: tuple[Node, ...]
    added: tuple[Node, ...]
    forms_palm: bool
    closes_palm: bool


def _names(nodes: Iterable[Node]) -> str:
    return ", ".join(n.name for n in nodes)


class _Planner:
    """Checks one step against a design and works out its effect without building anything."""

    def __init__(self, design: Design, step: Step) -> None:
        self.design = design
        self.grammar: Grammar = design.grammar
        self.step = step
        self.where = step.describe()

    def refuse(self, reason: str) -> RuleNotApplicable:
        return RuleNotApplicable(f"{self.where}: {reason}")

    def plan(self) -> _Plan:
        grammar = self.grammar
        rule = grammar.rules.get(self.step.rule)
        if rule is None:
            known = ", ".join(grammar.rules)
            raise RuleNotApplicable(f"{self.step.rule}: no such rule; the grammar has {known}")
        options = self._options(rule)
        self._check_phase(rule)
        if rule.lhs == grammar.palm.symbol:
            return self._plan_on_palm(rule)
        target = self._target_node(rule)
        self.step = replace(self.step, at=target.name)
        self.where = self.step.describe()
        return self._plan_on_node(rule, target, options)

    def _options(self, rule: RuleSpec) -> dict[str, int | str]:
        chosen: dict[str, int | str] = {}
        for name in OPTION_NAMES:
            value = getattr(self.step, name)
            if name not in rule.options:
                if value is not None:
                    raise self.refuse(f"{rule.id} takes no {name} option")
                continue
            values = self.grammar.option_values(name)
            if value is None:
                value = self.grammar.option_default(name)
                if value is None:
                    raise self.refuse(f"choose a {name}: {', '.join(map(str, values))}")
            if value not in values:
                raise self.refuse(f"{name} {value} is not one of {', '.join(map(str, values))}")
            chosen[name] = value
        self.step = replace(self.step, **chosen)  # type: ignore[arg-type]
        self.where = self.step.describe()
        return chosen

    def _check_phase(self, rule: RuleSpec) -> None:
        design = self.design
        if rule.grammar == "palm" and design.palm_formed:
            raise self.refuse("the palm grammar is over: finger rules have been applied")
        if rule.grammar == "finger" and not design.palm_formed:
            blockers = design.palm_blockers()
            if blockers:
                raise self.refuse(f"finger rules wait for the palm: {_names(blockers)} still open")
            if not design.palm_slots():
                raise self.refuse("finger rules wait for the palm: it has no knuckle yet")

    def _target_node(self, rule: RuleSpec) -> Node:
        try:
            target = self.design.node(self.step.at)
        except UnknownNode as error:
            raise self.refuse(str(error)) from None
        if target.symbol != rule.lhs:
            what = "a terminal" if is_terminal(target.symbol) else f"a {target.symbol}"
            raise self.refuse(f"{target.name} is {what}; {rule.id} rewrites {rule.lhs}")
        free = self.design.free_ports(target)
        if rule.when == "k+" and not free:
            raise self.refuse(f"{target.name} has k = 0: no free port left")
        if rule.when == "k0" and free:
            raise self.refuse(f"{target.name} has k = {len(free)}: {', '.join(free)} still free")
        return target

    def _plan_on_palm(self, rule: RuleSpec) -> _Plan:
        design, palm = self.design, self.grammar.palm
        if design.palm_closed:
            raise self.refuse(f"the palm is closed ({palm.closed}) already")
        free = design.free_palm_slots()
        if rule.when == "k0" and free:
            raise self.refuse(f"{palm.symbol} has k = {len(free)}: {_names(free)} still free")
        if rule.when == "k+" and not free:
            raise self.refuse(f"{palm.symbol} has k = 0: every knuckle is taken")
        if not rule.attach:
            if self.step.at not in (palm.symbol, ""):
                raise self.refuse(f"{rule.id} rewrites the palm as a whole: use --at {palm.symbol}")
            self.step = replace(self.step, at=palm.symbol)
            self.where = self.step.describe()
            return _Plan(self.step, (), (), not design.palm_formed, rule.becomes == palm.closed)
        try:
            target = design.node(self.step.at)
        except UnknownNode as error:
            raise self.refuse(str(error)) from None
        self.step = replace(self.step, at=target.name)
        self.where = self.step.describe()
        if target not in design.palm_slots():
            raise self.refuse(
                f"{target.name} has no {palm.counts} port: {rule.id} targets a knuckle"
            )
        taken = design.children.get(target.id, {}).get(palm.counts)
        if taken is not None:
            raise self.refuse(f"{target.name} carries {design.nodes[taken].name} already")
        added = self._chain(rule, target, palm.counts, {})
        return _Plan(self.step, (), added, not design.palm_formed, False)

    def _plan_on_node(self, rule: RuleSpec, target: Node, options: dict[str, int | str]) -> _Plan:
        grammar = self.grammar
        head_symbol = rule.becomes or rule.lhs
        changed: dict[str, Any] = {"symbol": head_symbol}  # one copy of the node (a hot path)
        if "turn" in options:
            changed["turn"] = int(options["turn"])
        head_is_fork = grammar.component_of(head_symbol).branch_ports
        if not head_is_fork:
            changed["branches"] = None
        elif "branches" in options and not self._fork_in_chain(rule):
            changed["branches"] = int(options["branches"])
        elif target.branches is None:
            changed["branches"] = int(grammar.option_default("branches") or 0)
        head = replace(target, **changed)
        added: tuple[Node, ...] = ()
        if rule.attach:
            port = self._first_port(rule, head, options)
            added = self._chain(rule, head, port, options)
        relabels = (head,) if head != target else ()
        return _Plan(self.step, relabels, added, False, False)

    def _fork_in_chain(self, rule: RuleSpec) -> bool:
        return any(self.grammar.component_of(s).branch_ports for s in rule.attach)

    def _first_port(self, rule: RuleSpec, head: Node, options: dict[str, int | str]) -> str:
        design = self.design
        ports = self.grammar.ports_of(head.symbol, head.branches)
        taken = design.children.get(head.id, {})
        if rule.port == PORT_SIDE:
            side = str(options["side"])
            if side not in ports:
                spec = self.grammar.port_spec(head.symbol, side)
                why = f" (its {spec.kind})" if spec is not None else ""
                raise self.refuse(f"{head.name} has no side {side} to attach to{why}")
            port = side
        elif rule.port == PORT_NEXT_FREE:
            free = [p for p in ports if p not in taken]
            if not free:
                raise self.refuse(f"{head.name} has no free branch")
            return free[0]
        else:
            port = str(rule.port)
        if port == head.child_port and head.parent is not None:
            parent = design.nodes[head.parent].name
            raise self.refuse(f"{head.name}'s {port} side is where it joins its parent {parent}")
        if port in taken:
            where = "side" if rule.port == PORT_SIDE else "port"
            raise self.refuse(
                f"{head.name}'s {port} {where} carries {design.nodes[taken[port]].name}"
            )
        return port

    def _chain(
        self, rule: RuleSpec, parent: Node, port: str, options: dict[str, int | str]
    ) -> tuple[Node, ...]:
        design, grammar = self.design, self.grammar
        added: list[Node] = []
        next_id = design.next_id
        for offset, symbol in enumerate(rule.attach):
            component = grammar.component_of(symbol)
            branches = None
            if component.branch_ports:
                branches = int(options.get("branches") or grammar.option_default("branches") or 0)
            node = Node(
                id=next_id + offset,
                symbol=symbol,
                parent=parent.id,
                parent_port=port,
                child_port=PROXIMAL,
                branches=branches,
            )
            if component.layer == "palm":
                node = self._place(node, parent, port)
            added.append(node)
            parent, port = node, "distal"
        return tuple(added)

    def _place(self, node: Node, parent: Node, port: str) -> Node:
        """Put a palm part on the grid cell its parent's port faces, if the grid allows it."""
        design = self.design
        side: Side | None = port_facing(self.grammar, parent, port)
        if side is None or parent.cell is None:
            raise self.refuse(f"{parent.name}'s {port} port is not on the palm grid")
        cell = step(parent.cell, side)
        if cell in design.cells:
            raise self.refuse(
                f"cell {format_cell(cell)} is taken by {design.nodes[design.cells[cell]].name}"
            )
        if cell in design.reserved:
            keeper, keeper_port = design.reserved[cell]
            raise self.refuse(
                f"cell {format_cell(cell)} is kept clear in front of "
                f"{design.nodes[keeper].name}'s {keeper_port}"
            )
        placed = replace(node, cell=cell, facing=side, child_port=OPPOSITE[side])
        for ahead, (_, own_port) in kept_clear(self.grammar, placed):
            if ahead in design.cells:
                other = design.nodes[design.cells[ahead]].name
                raise self.refuse(
                    f"the new {node.symbol}'s {own_port} would face cell {format_cell(ahead)}, "
                    f"taken by {other}"
                )
            if ahead in design.reserved:
                keeper, keeper_port = design.reserved[ahead]
                raise self.refuse(
                    f"the new {node.symbol}'s {own_port} would face cell {format_cell(ahead)}, "
                    f"kept clear for {design.nodes[keeper].name}'s {keeper_port}"
                )
        return placed


def _commit(design: Design, plan: _Plan) -> tuple[Design, Change]:
    nodes = dict(design.nodes)
    children = dict(design.children)
    cells, reserved = design.cells, design.reserved
    relabelled: list[tuple[int, str, str]] = []
    for node in plan.relabels:
        if node.symbol != nodes[node.id].symbol:
            relabelled.append((node.id, nodes[node.id].symbol, node.symbol))
        nodes[node.id] = node
    if plan.forms_palm:
        on_form = design.grammar.palm.on_form
        for node in design.nodes.values():
            if node.symbol in on_form:
                nodes[node.id] = replace(node, symbol=on_form[node.symbol])
                relabelled.append((node.id, node.symbol, on_form[node.symbol]))
    for node in plan.added:
        nodes[node.id] = node
        assert node.parent is not None and node.parent_port is not None
        children[node.parent] = {**children.get(node.parent, {}), node.parent_port: node.id}
        if node.cell is not None:
            cells = {**cells, node.cell: node.id}
            reserved = {**reserved, **dict(kept_clear(design.grammar, node))}
    new = Design(
        grammar=design.grammar,
        nodes=nodes,
        children=children,
        cells=cells,
        reserved=reserved,
        steps=(*design.steps, plan.step),
        palm_formed=design.palm_formed or plan.forms_palm,
        palm_closed=design.palm_closed or plan.closes_palm,
        locked=design.locked,
    )
    change = Change(
        step=plan.step,
        added=tuple(n.id for n in plan.added),
        relabelled=tuple(relabelled),
        palm_closed=plan.closes_palm,
    )
    return new, change


def apply_step(design: Design, step: Step) -> tuple[Design, Change]:
    """Apply one step; raise :class:`RuleNotApplicable` with the reason if it does not apply."""
    return _commit(design, _Planner(design, step).plan())


def check_step(design: Design, step: Step) -> str | None:
    """Why ``step`` does not apply to ``design``, or None if it does."""
    try:
        _Planner(design, step).plan()
    except RuleNotApplicable as error:
        return str(error)
    return None


def _candidate_targets(design: Design, rule: RuleSpec) -> list[str]:
    palm = design.grammar.palm
    if rule.lhs == palm.symbol:
        return [n.name for n in design.free_palm_slots()] if rule.attach else [palm.symbol]
    return [n.name for n in design.nodes.values() if n.symbol == rule.lhs]


def candidate_steps(design: Design) -> list[Step]:
    """Every (rule, target, options) worth trying: targets of the rule's symbol, all options."""
    grammar = design.grammar
    steps = []
    for rule in grammar.spec.rules:
        domains = [grammar.option_values(o) for o in rule.options]
        for at in _candidate_targets(design, rule):
            for combo in itertools.product(*domains):
                chosen = dict(zip(rule.options, combo, strict=True))
                steps.append(Step(rule=rule.id, at=at, **chosen))  # type: ignore[arg-type]
    return steps


def applicable_steps(design: Design) -> list[Application]:
    """The steps that apply to ``design``, each with a description."""
    applications = []
    for candidate in candidate_steps(design):
        try:
            plan = _Planner(design, candidate).plan()
        except RuleNotApplicable:
            continue
        applications.append(Application(plan.step, _describe(design, plan)))
    return applications


def _describe(design: Design, plan: _Plan) -> str:
    rule = design.grammar.rules[plan.step.rule]
    text = rule.description
    placed = [n for n in plan.added if n.cell is not None]
    if placed:
        text += f": {placed[0].symbol} on cell {format_cell(placed[0].cell)}"  # type: ignore[arg-type]
    return text


def derive(grammar: Grammar, steps: Iterable[Step]) -> Design:
    """Replay a derivation from the start symbol."""
    design = empty_design(grammar)
    for s in steps:
        design, _ = apply_step(design, s)
    return design
