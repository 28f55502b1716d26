"""How far each joint can really turn: the part it moves (and everything after it) is turned
toward each end of the joint's range until it would hit another part. Checking only the rest
pose misses fingers that collide as they move."""

from __future__ import annotations

from collections.abc import Sequence

import manifold3d
import numpy as np

from handloom.parts.assembly import Assembly, KinematicJoint
from handloom.parts.checks import INTERSECTION_TOLERANCE
from handloom.parts.print_parts import PartsResult

BISECTIONS = 7  # the free angle to within range / 2⁷ (under 0.25° for a 30° end)


def _turn(solid: manifold3d.Manifold, joint: KinematicJoint, degrees: float) -> manifold3d.Manifold:
    axis = joint.axis / np.linalg.norm(joint.axis)
    angle = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rotation = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)
    offset = joint.origin - rotation @ joint.origin
    return solid.transform(np.hstack([rotation, offset[:, None]]).tolist())


def _downstream(assembly: Assembly, joint: KinematicJoint) -> set[str]:
    """The bodies that move when ``joint`` turns: its child and every body after it."""
    children: dict[str, list[str]] = {}
    for j in assembly.joints:
        children.setdefault(j.parent, []).append(j.child)
    moving, stack = set(), [joint.child]
    while stack:
        body = stack.pop()
        moving.add(body)
        stack.extend(children.get(body, []))
    return moving


def _hits(
    joint: KinematicJoint,
    degrees: float,
    moving: list[manifold3d.Manifold],
    still: list[manifold3d.Manifold],
) -> bool:
    """Whether the moving solids, turned by ``degrees``, overlap any still one."""
    for solid in moving:
        turned = _turn(solid, joint, degrees)
        box_a = np.array(turned.bounding_box())
        for other in still:
            box_b = np.array(other.bounding_box())
            if np.any(np.maximum(box_a[:3], box_b[:3]) >= np.minimum(box_a[3:], box_b[3:])):
                continue
            if (turned ^ other).volume() > INTERSECTION_TOLERANCE:
                return True
    return False


def _free_end(
    joint: KinematicJoint,
    end: float,
    moving: list[manifold3d.Manifold],
    still: list[manifold3d.Manifold],
) -> float:
    """How far toward ``end`` the joint turns before it hits (bisection), or ``end`` itself."""
    if end == 0 or not _hits(joint, end, moving, still):
        return float(end)
    free, blocked = 0.0, float(end)
    for _ in range(BISECTIONS):
        middle = (free + blocked) / 2
        free, blocked = (free, middle) if _hits(joint, middle, moving, still) else (middle, blocked)
    return round(free, 2)


def free_ranges(
    assembly: Assembly, parts: PartsResult, fixed: Sequence[manifold3d.Manifold] = ()
) -> dict[str, tuple[float, float]]:
    """Each joint's range, narrowed to where its moving parts hit nothing (the others at rest,
    and ``fixed``: what the hand is mounted on, its motor box)."""
    bodies = {p.name: p.solid for p in parts.parts}
    pin_body = {j.node: j.parent for j in assembly.joints}
    result = {}
    for joint in assembly.joints:
        moving_bodies = _downstream(assembly, joint)
        other_pins = [p for p in parts.pins if p.joint != joint.node]
        moving = [bodies[b] for b in moving_bodies]
        moving += [p.solid for p in other_pins if pin_body[p.joint] in moving_bodies]
        # Everything else stays, the joint's own parent body included (its plates, its socket).
        still = [s for name, s in bodies.items() if name not in moving_bodies]
        still += [p.solid for p in other_pins if pin_body[p.joint] not in moving_bodies]
        still += list(fixed)
        low, high = (_free_end(joint, end, moving, still) for end in joint.range)
        result[joint.node] = (low, high)
    return result
