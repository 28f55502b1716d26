"""Is every cable's way clear? A thin tube along each routed path must not cut any part."""

from __future__ import annotations

from itertools import pairwise

import manifold3d
import numpy as np

from handloom.parts import solids
from handloom.parts.cables import Cable
from handloom.parts.checks import INTERSECTION_TOLERANCE

PROBE_RADIUS = 0.3  # mm: well inside a channel (0.9) or a bushing hole (3)


def cable_tube(cable: Cable) -> manifold3d.Manifold:
    """A thin tube along the cable's path, stopping just short of its anchor."""
    path = cable.path.copy()
    tail = path[-1] - path[-2]
    path[-1] = path[-1] - tail / np.linalg.norm(tail) * 0.1
    segments = [solids.cylinder(a, b, PROBE_RADIUS, 8) for a, b in pairwise(path)]
    joints = [solids.sphere(p, PROBE_RADIUS, 8) for p in path[1:-1]]
    return solids.union([*segments, *joints])


def blocked_cables(
    cables: tuple[Cable, ...], parts: dict[str, manifold3d.Manifold]
) -> list[tuple[str, str, str, float]]:
    """(joint, side, part, volume) for every cable whose path runs through a part's material."""
    found = []
    boxes = {name: np.array(s.bounding_box()) for name, s in parts.items()}
    for cable in cables:
        tube = cable_tube(cable)
        box = np.array(tube.bounding_box())
        for name, solid in parts.items():
            lo = np.maximum(box[:3], boxes[name][:3])
            hi = np.minimum(box[3:], boxes[name][3:])
            if np.any(lo >= hi):
                continue
            volume = float((tube ^ solid).volume())
            if volume > INTERSECTION_TOLERANCE:
                found.append((cable.joint, cable.side, name, volume))
    return found
