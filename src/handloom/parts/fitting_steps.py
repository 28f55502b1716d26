"""The steps a designer may take: the grammar's rules, and the parts they add must fit.

The grammar alone (``handloom.grammar.derivation``) knows nothing of geometry, so a rule can be
legal there and still put a part inside another (a ninth finger on a full 3 × 3 palm). These
functions are the one check the CLI, the Studio and the public API (``handloom.apply_step``)
share: what :func:`fitting_steps` lists is exactly what :func:`apply_fitting_step` accepts.
"""

from __future__ import annotations

from collections.abc import Collection

from handloom.errors import RuleNotApplicable
from handloom.grammar.derivation import (
    Application,
    Change,
    applicable_steps,
    apply_step,
    changed_parts,
    check_step,
)
from handloom.grammar.design import Design, Step
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.box_limits import box_limit
from handloom.parts.collisions import change_collides


class StepCollides(RuleNotApplicable):
    """The rule applies, but the parts it adds would overlap parts already there, or leave the
    hand with no motor box that can drive it."""


def collision_of(updated: Design, change: Change, assembly: Assembly | None = None) -> str | None:
    """Why the parts ``change`` made would not fit in ``updated`` (they collide, or no motor box
    could drive the hand: ``parts/box_limits``), or None (``assembly``: the updated design's,
    if it is already assembled). Also the veto of a random derivation that keeps to what
    ``rules`` offers."""
    added = changed_parts(change)
    if not added:
        return None
    assembly = assembly or assemble(updated)
    return change_collides(updated, added, assembly) or box_limit(updated, assembly, added)


def refuse_collision(updated: Design, change: Change, assembly: Assembly | None = None) -> None:
    """Raise :class:`StepCollides` if the parts ``change`` made would not fit in ``updated``."""
    collision = collision_of(updated, change, assembly)
    if collision is not None:
        raise StepCollides(f"{change.step.describe()}: {collision}")


def apply_fitting_step(design: Design, step: Step) -> tuple[Design, Change]:
    """Apply one step; raise :class:`RuleNotApplicable` if the grammar refuses it and
    :class:`StepCollides` if its parts would not fit."""
    updated, change = apply_step(design, step)
    refuse_collision(updated, change)
    return updated, change


def check_fitting_step(design: Design, step: Step) -> str | None:
    """Why ``step`` cannot be taken (the grammar's reason, or the collision), or None."""
    reason = check_step(design, step)
    if reason is not None:
        return reason
    try:
        apply_fitting_step(design, step)
    except StepCollides as error:
        return str(error)
    return None


def fitting_steps(design: Design, at: Collection[str] | None = None) -> list[Application]:
    """The steps that apply to ``design`` and whose parts fit (``at``: only those at these
    targets, as the design names them, in any case)."""
    wanted = None if at is None else {name.lower() for name in at}
    found = []
    for application in applicable_steps(design):
        if wanted is not None and application.step.at.lower() not in wanted:
            continue
        updated, change = apply_step(design, application.step)
        if collision_of(updated, change) is None:
            found.append(application)
    return found
