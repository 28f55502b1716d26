"""The paper's guarantee: every design the grammar offers builds. What ``rules`` lists is exactly
what applies; a step that would collide is never offered; a joint that moves nothing gets no
motor; no part leaves a sealed void; turned joints keep their walls."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import handloom
from geometry_helpers import check_design
from handloom.grammar.derivation import applicable_steps, apply_step, derive
from handloom.grammar.design import Design, Step, empty_design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import assemble
from handloom.parts.fitting_steps import (
    StepCollides,
    apply_fitting_step,
    collision_of,
    fitting_steps,
)
from handloom.parts.print_parts import print_parts, to_trimesh

GRAMMAR = reference_grammar()


def _derive(*steps: Step) -> Design:
    design = empty_design(GRAMMAR)
    for step in steps:
        design, _ = apply_step(design, step)
    return design


def _turned_fork_hand(first: int, second: int, third: int) -> Design:
    """One finger on a no-adduction knuckle: a joint turned ``first``, a fork, and on each
    branch a joint (turned ``second``, ``third``) with a square tip, as the issue found it."""
    return _derive(
        Step("Rp3", "W0", side="up"),
        Step("Rf3", "n1"),
        Step("Rf6", "B2", turn=first),
        Step("Rf10", "F3"),
        Step("Rf8", "B4", turn=second),
        Step("Rf12", "Q5"),
        Step("Rf10", "F3"),
        Step("Rf8", "B7", turn=third),
        Step("Rf12", "Q8"),
        Step("Rf11", "F3"),
        Step("Rf2", "P"),
    )


def test_a_fork_behind_a_turned_joint_keeps_its_walls():
    """Before: the fork's cable cuts ran 1 mm into its hollow and gouged its slanted side skin
    next to a turned joint's outer lane (0.76 mm and 0.68 mm walls)."""
    for turns in ((90, 0, 0), (270, 90, 90)):
        checked = check_design(_turned_fork_hand(*turns))
        assert checked.problems() == [], turns


def test_a_knuckle_that_carries_only_a_cap_is_fixed_not_driven():
    # two knuckles beside the wrist: one carries a finger, the other only a cap (Rf1)
    design = _derive(
        Step("Rp2", "W0", side="left"),
        Step("Rp2", "W0", side="up"),
        Step("Rf1", "k1"),
        Step("Rf3", "k2"),
        Step("Rf4", "B4"),
        Step("Rf2", "P"),
    )
    assert design.complete
    joints = {j.node: j.driven for j in design.joints()}
    assert joints == {"k1": False, "k2": True}
    assembly = assemble(design)
    assert [j.node for j in assembly.joints if j.driven] == ["k2"]
    parts = print_parts(assembly)
    assert [pin.joint for pin in parts.pins] == ["k2"]  # the capped knuckle is built fused
    assert {cable.joint for cable in parts.routing.cables} == {"k2"}


def test_a_fork_no_cable_crosses_is_solid_not_a_sealed_void():
    design = _derive(
        Step("Rp3", "W0", side="up"),
        Step("Rf3", "n1"),
        Step("Rf6", "B2"),
        Step("Rf10", "F3"),
        Step("Rf4", "B4"),
        Step("Rf10", "F3"),
        Step("Rf4", "B5"),
        Step("Rf11", "F3"),
        Step("Rf2", "P"),
    )
    checked = check_design(design)
    assert checked.problems() == []
    for part, report in zip(checked.parts.parts, checked.reports, strict=True):
        shells = part.mesh().split(only_watertight=False)
        assert len(shells) == report.bodies == 1, part.name  # counted as trimesh counts
        assert report.voids == ()


def test_a_sealed_void_is_counted_as_trimesh_counts_it_and_reported():
    from handloom.parts import solids
    from handloom.parts.checks import check_part
    from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS

    hollow = solids.subtract(
        solids.box((0, 0, 0), (20, 20, 20)), [solids.box((5, 5, 5), (15, 15, 15))]
    )
    mesh = to_trimesh(hollow)
    report = check_part("box", hollow, mesh, PRINTERS[DEFAULT_PRINTER])
    assert report.bodies == len(mesh.split(only_watertight=False)) == 2
    assert report.voids and abs(report.voids[0] - 1000) < 1
    assert any("sealed void" in p for p in report.problems)


def test_rules_never_offers_a_step_that_collides():
    """On the egg, part-way, the grammar allows a three-branch fork that would overlap the
    other finger; the library (and so ``rules`` and the Studio) does not offer it."""
    steps = PAPER_HANDS["egg"].design().steps
    design = derive(GRAMMAR, steps[:14])
    offered = {a.step for a in fitting_steps(design)}
    colliding = Step("Rf9", "B10", branches=3)
    assert colliding in {a.step for a in applicable_steps(design)}  # the grammar alone allows it
    assert colliding not in offered
    try:
        handloom.apply_step(design, colliding)
    except StepCollides as error:
        assert "would overlap" in str(error)
    else:
        raise AssertionError("the public apply_step accepted a colliding step")
    assert handloom.check_step(design, colliding) is not None
    assert {a.step for a in handloom.applicable_steps(design)} == offered


@st.composite
def partial_designs(draw: st.DrawFn) -> Design:
    """A prefix of a random derivation (random turns and branch counts included)."""
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    full = random_design(GRAMMAR, seed, size=draw(st.integers(min_value=6, max_value=30)))
    return derive(GRAMMAR, full.steps[: draw(st.integers(0, len(full.steps)))])


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(partial_designs())
def test_whatever_rules_offers_applies_and_nothing_else_does(design: Design) -> None:
    offered = {a.step for a in fitting_steps(design)}
    for application in applicable_steps(design):
        step = application.step
        if step in offered:
            apply_fitting_step(design, step)  # raises if the offer was wrong
        else:
            updated, change = apply_step(design, step)
            assert collision_of(updated, change) is not None, step


# That every complete design drawn from what rules offers builds with every check passing is
# tests/test_build_properties.py's property (random turns and branch counts included).
