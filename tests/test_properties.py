"""Property-based tests of the derivation engine, the canonical key and design files."""

from __future__ import annotations

import itertools
import random
from dataclasses import replace

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derivation_orders import reordered
from handloom.design_file import format_record, load_design, record_from_design, save_design
from handloom.errors import RuleNotApplicable
from handloom.grammar.derivation import applicable_steps, apply_step, derive
from handloom.grammar.design import Design, Step
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.paper.hands import PAPER_HANDS

GRAMMAR = reference_grammar()
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

seeds = st.integers(min_value=0, max_value=2**32 - 1)
sizes = st.integers(min_value=3, max_value=40)


@st.composite
def complete_designs(draw: st.DrawFn) -> Design:
    return random_design(GRAMMAR, draw(seeds), size=draw(sizes))


@st.composite
def partial_designs(draw: st.DrawFn) -> Design:
    """A design part way through a random derivation."""
    design = draw(complete_designs())
    keep = draw(st.integers(min_value=0, max_value=len(design.steps)))
    return derive(GRAMMAR, design.steps[:keep])


def every_candidate(design: Design) -> list[Step]:
    """Every rule at every node (and at the palm) with every option value the rule takes."""
    names = [n.name for n in design.nodes.values()] + [GRAMMAR.palm.symbol]
    steps = []
    for rule in GRAMMAR.spec.rules:
        domains = [GRAMMAR.option_values(o) for o in rule.options]
        for at, combo in itertools.product(names, itertools.product(*domains)):
            steps.append(Step(rule=rule.id, at=at, **dict(zip(rule.options, combo, strict=True))))
    return steps


@SETTINGS
@given(partial_designs())
def test_listed_rules_apply_and_every_other_rule_says_why_not(design):
    listed = {a.step for a in applicable_steps(design)}
    accepted = set()
    for step in every_candidate(design):
        try:
            _, change = apply_step(design, step)
        except RuleNotApplicable as error:
            message = str(error)
            assert message.startswith(f"{step.describe()}: "), message
            assert len(message) > len(step.describe()) + 10, message
            continue
        accepted.add(change.step)
    assert accepted == listed


@SETTINGS
@given(complete_designs())
def test_random_complete_designs_round_trip_through_their_files(tmp_path_factory, design):
    assert design.complete
    assert applicable_steps(design) == []
    path = tmp_path_factory.mktemp("designs") / "d.json"
    save_design(path, design)
    loaded, _ = load_design(path)
    assert loaded.key() == design.key()
    assert format_record(record_from_design(loaded)) == path.read_text()


@SETTINGS
@given(complete_designs(), st.randoms(use_true_random=False))
def test_another_derivation_order_gives_the_same_key(design, rng):
    other = reordered(design, rng)
    assert other.complete
    assert other.key() == design.key()


def test_paper_hands_keep_their_key_in_any_order():
    for hand in PAPER_HANDS.values():
        design = hand.design()
        for seed in range(5):
            other = reordered(design, random.Random(seed))
            assert other.key() == design.key()
            if seed == 0 and len(design.steps) > 7:
                assert other.steps != design.steps


def _labelled(design: Design) -> nx.DiGraph:
    graph = design.to_networkx()
    for name, data in graph.nodes(data=True):
        data["label"] = (data["symbol"], data["branches"], name == design.nodes[0].name)
    for _, _, data in graph.edges(data=True):
        data["label"] = (data["parent_port"], data["child_port"], data["turn"])
    return graph


@settings(max_examples=40, deadline=None)
@given(st.lists(partial_designs(), min_size=2, max_size=6))
def test_equal_keys_exactly_when_the_labelled_trees_are_isomorphic(designs):
    for a, b in itertools.combinations(designs, 2):
        same_tree = nx.is_isomorphic(
            _labelled(a),
            _labelled(b),
            node_match=lambda x, y: x["label"] == y["label"],
            edge_match=lambda x, y: x["label"] == y["label"],
        )
        same_state = a.palm_closed == b.palm_closed
        assert (a.key() == b.key()) == (same_tree and same_state)


def _isomorphic(a: Design, b: Design) -> bool:
    return bool(
        nx.is_isomorphic(
            _labelled(a),
            _labelled(b),
            node_match=lambda x, y: x["label"] == y["label"],
            edge_match=lambda x, y: x["label"] == y["label"],
        )
    )


@SETTINGS
@given(complete_designs(), st.randoms(use_true_random=False))
def test_near_misses_get_other_keys_and_reorders_the_same(design, rng):
    """Pairs that differ in one joint turn of one step, and pairs that differ only in order."""
    other = reordered(design, rng)
    assert other.key() == design.key() and _isomorphic(other, design)
    turned = [i for i, step in enumerate(design.steps) if step.turn is not None]
    if not turned:  # no joint to turn: the reorder above is the whole check
        return
    # A turn never decides whether a later step applies, so the changed derivation replays.
    index = rng.choice(turned)
    step = design.steps[index]
    turn = rng.choice([v for v in GRAMMAR.option_values("turn") if v != step.turn])
    steps = list(design.steps)
    steps[index] = replace(step, turn=turn)
    variant = derive(GRAMMAR, steps)
    assert variant.key() != design.key()
    assert not _isomorphic(variant, design)
