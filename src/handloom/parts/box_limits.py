"""What no motor box can take, checked on a design before any part is built, so that the steps
``rules`` offers are exactly those whose hand gets a box (``parts/fitting_steps``): at most as
many driven joints as the guide passes cables for, and nothing of the hand in the column under
the wrist face that the box's neck needs (``parts/box_mount``). Both are cheap: a count, and the
bounds of the new parts' cage cells."""

from __future__ import annotations

import numpy as np

from handloom.errors import HandloomError
from handloom.grammar.design import Design
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.box_layout import most_servos
from handloom.parts.box_mount import NECK_DROP, NECK_HALF_X, neck_blocked_by
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.frames import apply

MOST_SERVOS = most_servos()


def too_many_servos(design: Design) -> str | None:
    """Why ``design`` drives more joints than the box has servos for, or None."""
    driven = sum(j.driven for j in design.joints())
    if driven <= MOST_SERVOS:
        return None
    return (
        f"the hand would have {driven} driven joints, {2 * driven} cables: the motor box "
        f"drives at most {MOST_SERVOS} ({2 * MOST_SERVOS} cables, {MOST_SERVOS} side by side "
        f"on each rounded edge of the guide under the wrist's {D.mount_cable_hole:g} mm cable "
        "hole); lock a joint first or end the finger without one"
    )


def blocks_the_neck(assembly: Assembly, added: tuple[int, ...]) -> str | None:
    """Why a part in ``added`` would stand where the box's neck goes, or None."""
    wrist = next(p for p in assembly.placed.values() if p.node.parent is None)
    to_wrist = np.linalg.inv(np.asarray(wrist.placement, dtype=np.float64))
    bounds = {}
    for node_id in added:
        placed = assembly.placed.get(node_id)
        if placed is None or placed.node.parent is None:
            continue
        for k, cell in enumerate(placed.model.cage_cells):
            corners = apply(to_wrist, apply(placed.placement, placed.model.cage_vertices[cell]))
            bounds[f"{placed.name} {k}"] = (corners.min(axis=0), corners.max(axis=0))
    blocked = neck_blocked_by(bounds)
    if blocked is None:
        return None
    return (
        f"{blocked.split()[0]} would reach into the column under the wrist face "
        f"(|x| < {NECK_HALF_X:g} mm, {NECK_DROP:.0f} mm down) that the motor box's neck needs "
        "to carry the cables to the box behind the palm"
    )


def box_limit(design: Design, assembly: Assembly, added: tuple[int, ...]) -> str | None:
    """Why the hand ``design`` (assembled) cannot get a motor box once ``added`` are there."""
    return too_many_servos(design) or blocks_the_neck(assembly, added)


class BeyondTheMotorBox(HandloomError):
    """A design no motor box can drive: too many driven joints, or a part where its neck goes."""


def require_a_motor_box(design: Design, where: str, assembly: Assembly | None = None) -> None:
    """Raise :class:`BeyondTheMotorBox` (naming ``where``) for a design that no motor box can
    drive, before anything is built: what ``build`` and ``task run`` refuse alike."""
    assembly = assembly or assemble(design)
    reason = box_limit(design, assembly, tuple(assembly.placed))
    if reason is not None:
        raise BeyondTheMotorBox(f"{where}: {reason}")
