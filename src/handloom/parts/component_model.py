"""What a component is, geometrically: cage, ports, knitting cells, pieces and kinematics.

Everything is in the component's own frame. Finger parts have their proximal face centred on the
origin and grow along +y; palm cells are centred on their grid cell; knuckles start at the face
they share with their palm cell and point along +y. +z is palmar.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import manifold3d
import numpy as np
from numpy.typing import NDArray

from handloom.parts.frames import Matrix

PieceLabel = Literal["body", "proximal", "distal", "pin"]


@dataclass(frozen=True)
class Port:
    """A mating face: its frame (origin at the face centre, +y out of the component) and the
    indices of its four cage vertices and four knitting vertices."""

    frame: Matrix
    cage_face: tuple[int, int, int, int]
    knit_face: tuple[int, int, int, int]


@dataclass(frozen=True)
class Kinematics:
    """A joint's axis through ``origin``, its range in degrees, and what it is."""

    type: Literal["pin flexion", "knuckle adduction"]
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]
    range: tuple[float, float]


@dataclass(frozen=True)
class Channel:
    """A straight cable channel between two points; ``anchor`` marks where a cable ends."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    anchor: bool = False


@dataclass(frozen=True)
class Route:
    """How a cable crosses a component: waypoints in order, and the channels to cut for it."""

    points: tuple[tuple[float, float, float], ...]
    channels: tuple[Channel, ...] = ()


Lane = tuple[float, float]  # (x, z) across the section of the face a cable enters by
RouteFn = Callable[[str, "str | None", "Lane | None"], Route]


@dataclass(frozen=True)
class Piece:
    label: PieceLabel
    solid: manifold3d.Manifold


@dataclass(frozen=True)
class ComponentModel:
    """The meshes and data of one component kind (with its branch count and lock state).

    ``cage_cells`` (m, 8) index ``cage_vertices`` in trilinear order (see ``cage.py``).
    ``knit_cells`` do the same for the knitting envelope: the hand's knitting mesh is their
    outer faces. ``pieces(channels)`` builds the print mesh with these cable channels cut.
    ``route(entry, exit, lane)`` says how a cable entering by port ``entry`` leaves by port
    ``exit`` (``None``: it ends here, at this component's own joint). ``branch_order`` ranks a
    fork's branch ports from left to right: two channels at one height must keep that order, so
    they never cross.
    """

    component: str
    cage_vertices: NDArray[np.float64]
    cage_cells: NDArray[np.int64]
    knit_vertices: NDArray[np.float64]
    knit_cells: NDArray[np.int64]
    ports: dict[str, Port]
    build_pieces: Callable[[tuple[Channel, ...]], list[Piece]]
    route: RouteFn
    kinematics: Kinematics | None = None
    hollow: bool = False  # cables cross it between bushing holes, not in lanes
    # The thinnest wall of its print mesh (mm): without cable channels, and with every lane cut.
    # Shape checks bound how far a wall may thin from these; a test measures that they hold.
    thinnest_wall: tuple[float, float] = (1.0, 0.95)
    branch_order: dict[str, int] = field(default_factory=dict)

    def pieces(self, channels: tuple[Channel, ...] = ()) -> list[Piece]:
        return self.build_pieces(channels)
