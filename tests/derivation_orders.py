"""Test helper: replay a design's derivation in another valid order.

Steps are tied to their targets by the target's path of ports from the root, which does not
depend on the order of derivation; steps on one node keep their relative order, and the palm
grammar's steps come before the finger grammar's, as the grammar requires.
"""

from __future__ import annotations

import random
import re
from dataclasses import replace

from handloom.grammar.derivation import apply_step, check_step
from handloom.grammar.design import Design, Step, empty_design

Path = tuple[str, ...]


def node_paths(design: Design) -> dict[int, Path]:
    paths: dict[int, Path] = {0: ()}
    for node in sorted(design.nodes.values(), key=lambda n: n.id):
        if node.parent is not None:
            paths[node.id] = (*paths[node.parent], str(node.parent_port))
    return paths


def _target_path(design: Design, step: Step, paths: dict[int, Path]) -> Path | None:
    if step.at == design.grammar.palm.symbol:
        return None
    number = re.search(r"\d+$", step.at)
    assert number is not None
    return paths[int(number.group())]  # the id, not the name: names change with relabels


def _name_at(design: Design, path: Path | None) -> str | None:
    if path is None:
        return design.grammar.palm.symbol
    node = design.nodes[0]
    for port in path:
        child = design.children.get(node.id, {}).get(port)
        if child is None:
            return None
        node = design.nodes[child]
    return node.name


def reordered(design: Design, rng: random.Random) -> Design:
    """The same assembly, derived in a random other order."""
    paths = node_paths(design)
    grammar = design.grammar
    phases = {"palm": [], "finger": []}  # type: dict[str, list[tuple[Path | None, Step]]]
    for step in design.steps:
        phases[grammar.rules[step.rule].grammar].append((_target_path(design, step, paths), step))
    current = empty_design(grammar)
    for phase in ("palm", "finger"):
        remaining = phases[phase]
        while remaining:
            heads: dict[Path | None, int] = {}
            for index, (path, _) in enumerate(remaining):
                heads.setdefault(path, index)
            order = list(heads.values())
            rng.shuffle(order)
            for index in order:
                path, step = remaining[index]
                name = _name_at(current, path)
                if name is None:
                    continue
                moved = replace(step, at=name)
                if check_step(current, moved) is None:
                    current, _ = apply_step(current, moved)
                    del remaining[index]
                    break
            else:
                raise AssertionError(f"no remaining step applies: {remaining}")
    return current
