"""The shape of a hand: its cage control points, and the error every refused edit raises.

A shape is one array of control point positions, indexed like ``assembly.cage.points``; edits
(``edits``) propose new points, joints are settled (``joints``) and the result is checked
(``checks``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.parts.assembly import Assembly

Array = NDArray[np.float64]
# mm: a cage closer to rest than this has not moved. Settling the joints after an edit leaves
# the cages next to it off by ~1e-6 mm of round-off; a design file should not record those.
MOVED = 1e-4


class ShapeRefused(HandloomError):
    """An edit would make the hand unprintable or break a joint; the message says why."""


@dataclass(frozen=True)
class Shape:
    """Control point positions, indexed like ``assembly.cage.points``."""

    points: Array

    def moved(self, assembly: Assembly) -> list[int]:
        """The nodes whose cage differs from rest (by more than round-off)."""
        out = []
        for node_id, index in assembly.cage.index.items():
            if not np.allclose(self.points[index], assembly.cage.points[index], rtol=0,
                               atol=MOVED):  # fmt: skip
                out.append(node_id)
        return out


def rest_shape(assembly: Assembly) -> Shape:
    return Shape(assembly.cage.points.copy())
