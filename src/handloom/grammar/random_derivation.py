"""Random complete derivations from a seed, for tests and for exploring the design space.

At each step the draw either finishes (takes one of the applications that close the most
non-terminals and add the fewest parts) or grows (takes one of the others), then picks a rule
uniformly and one of its applications. The chance to finish is the design's part count over
``size``, so small designs grow, large ones close, and every run ends. A palm that can no longer
get a knuckle is a dead end: the draw starts again.
"""

from __future__ import annotations

import random
from collections.abc import Callable

from handloom.grammar.derivation import Application, Change, applicable_steps, apply_step
from handloom.grammar.design import Design, empty_design
from handloom.grammar.rules import Grammar, RuleSpec, is_terminal


def _opened(rule: RuleSpec) -> int:
    """How many non-terminals a rule leaves minus how many it rewrites."""
    head = rule.becomes or rule.lhs
    return int(not is_terminal(head)) + sum(not is_terminal(s) for s in rule.attach) - 1


def _split(
    grammar: Grammar, options: list[Application]
) -> tuple[list[Application], list[Application]]:
    """(finishing, growing): those that close the most and add the fewest parts, and the rest."""

    def cost(app: Application) -> tuple[int, int]:
        rule = grammar.rules[app.step.rule]
        return _opened(rule), len(rule.attach)

    best = min(cost(a) for a in options)
    finishing = [a for a in options if cost(a) == best]
    return finishing, [a for a in options if cost(a) != best]


Veto = Callable[[Design, Change], str | None]  # why a step's result is refused, or None


def random_design(
    grammar: Grammar,
    seed: int,
    *,
    size: int = 24,
    max_steps: int = 400,
    attempts: int = 100,
    veto: Veto | None = None,
) -> Design:
    """A complete design drawn at random; the same seed gives the same design.

    ``veto`` refuses steps whose result it objects to (for example, parts that collide); the
    draw then picks again among the rest.
    """
    for attempt in range(attempts):
        rng = random.Random(seed * 1_000_003 + attempt)
        design = empty_design(grammar)
        for _ in range(max_steps):
            if design.complete:
                return design
            options = applicable_steps(design)
            if not options:
                break
            finishing, growing = _split(grammar, options)
            finish = rng.random() < len(design.nodes) / size
            options = finishing if finish or not growing else growing
            picked = _pick(grammar, design, options, rng, veto)
            if picked is None:
                break
            design = picked
        if design.complete:
            return design
    raise RuntimeError(f"no complete design after {attempts} attempts from seed {seed}")


def _pick(
    grammar: Grammar,
    design: Design,
    options: list[Application],
    rng: random.Random,
    veto: Veto | None,
) -> Design | None:
    """Apply a random one of ``options`` (a rule uniformly, then one of its applications) that
    the veto accepts; None if it accepts none."""
    options = list(options)
    while options:
        rules = sorted({a.step.rule for a in options}, key=list(grammar.rules).index)
        rule = rng.choice(rules)
        choice = rng.choice([a for a in options if a.step.rule == rule])
        result, change = apply_step(design, choice.step)
        if veto is None or veto(result, change) is None:
            return result
        options.remove(choice)
    return None
