"""Random complete derivations from a seed, for tests and for exploring the design space.

At each step a rule is drawn uniformly among the rules that apply, then one of its applications.
As the design grows past ``size`` parts the draw leans more and more toward the applications
that close non-terminals, so every run ends; a palm that can no longer get a knuckle is a dead
end and the draw starts again with the next seed.
"""

from __future__ import annotations

import random

from handloom.derivation import Application, applicable_steps, apply_step
from handloom.design import Design, empty_design
from handloom.grammar import Grammar, RuleSpec, is_terminal


def _opened(rule: RuleSpec) -> int:
    """How many non-terminals a rule leaves minus how many it rewrites."""
    head = rule.becomes or rule.lhs
    return int(not is_terminal(head)) + sum(not is_terminal(s) for s in rule.attach) - 1


def _finishing(grammar: Grammar, options: list[Application]) -> list[Application]:
    """The applications that close the most and add the fewest parts."""

    def cost(app: Application) -> tuple[int, int]:
        rule = grammar.rules[app.step.rule]
        return _opened(rule), len(rule.attach)

    best = min(cost(a) for a in options)
    return [a for a in options if cost(a) == best]


def random_design(
    grammar: Grammar, seed: int, *, size: int = 24, max_steps: int = 400, attempts: int = 100
) -> Design:
    """A complete design drawn at random; the same seed gives the same design."""
    for attempt in range(attempts):
        rng = random.Random(seed * 1_000_003 + attempt)
        design = empty_design(grammar)
        for _ in range(max_steps):
            if design.complete:
                return design
            options = applicable_steps(design)
            if not options:
                break
            if rng.random() < len(design.nodes) / size:
                options = _finishing(grammar, options)
            rules = sorted({a.step.rule for a in options}, key=list(grammar.rules).index)
            rule = rng.choice(rules)
            choice = rng.choice([a for a in options if a.step.rule == rule])
            design, _ = apply_step(design, choice.step)
        if design.complete:
            return design
    raise RuntimeError(f"no complete design after {attempts} attempts from seed {seed}")
