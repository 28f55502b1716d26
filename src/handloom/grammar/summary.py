"""Plain-data summaries of a design, for ``handloom show`` and anything else that reports on one."""

from __future__ import annotations

from typing import Any

from handloom.grammar.derivation import Change
from handloom.grammar.design import Design
from handloom.grammar.palm_grid import Cell
from handloom.grammar.rules import is_terminal


def summarize(design: Design) -> dict[str, Any]:
    """A JSON-ready summary: completeness, canonical key, counts, fingertips, joints, nodes."""
    grammar = design.grammar
    nodes = []
    for n in design.nodes.values():
        entry: dict[str, Any] = {
            "name": n.name,
            "symbol": n.symbol,
            "component": grammar.component_id(n.symbol),
            "terminal": is_terminal(n.symbol),
            "parent": design.nodes[n.parent].name if n.parent is not None else None,
            "parent_port": n.parent_port,
            "child_port": n.child_port,
            "turn": n.turn,
        }
        if n.cell is not None:
            entry["cell"] = list(n.cell)
        if n.branches is not None:
            entry["branches"] = n.branches
        nodes.append(entry)
    return {
        "grammar": grammar.name,
        "complete": design.complete,
        "key": design.key(),
        "counts": design.counts(),
        "fingers": len(design.fingertips()),
        "joints": [
            {
                "node": j.node,
                "type": j.type,
                "driven": j.driven,
                "caps_only": design.moves_nothing(design.node(j.node)),
            }
            for j in design.joints()
        ],
        "open": design.open_symbols(),
        "palm": {
            "symbol": design.palm_symbol(),
            "formed": design.palm_formed,
            "free_knuckles": [n.name for n in design.free_palm_slots()],
        },
        "steps": len(design.steps),
        "nodes": nodes,
    }


def palm_map(design: Design) -> list[str]:
    """The palm grid as lines of text, distal side up: each cell shows its part's name."""
    cells: dict[Cell, str] = {n.cell: n.name for n in design.nodes.values() if n.cell is not None}
    xs = [c[0] for c in cells]
    ys = [c[1] for c in cells]
    width = max(len(name) for name in cells.values()) + 2
    lines = []
    for y in range(max(ys), min(ys) - 1, -1):
        row = ""
        for x in range(min(xs), max(xs) + 1):
            row += cells.get((x, y), "·").center(width)
        lines.append(row.rstrip())
    return lines


def change_summary(design: Design, change: Change) -> dict[str, Any]:
    """What one rule application did, JSON-ready; ``design`` is the design after it."""
    step = change.step
    return {
        "step": {"rule": step.rule, "at": step.at, **step.options()},
        "added": [design.nodes[i].name for i in change.added],
        "relabelled": [
            {"node": design.nodes[i].name, "from": old, "to": new}
            for i, old, new in change.relabelled
        ],
        "removed": list(map(str, change.removed)),
        "palm_closed": change.palm_closed,
        "complete": design.complete,
        "key": design.key(),
    }
