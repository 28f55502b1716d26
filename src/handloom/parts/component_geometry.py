"""What the built-in components share: the section sizes taken from the dimension table, and the
small builders of ports, cable channels and channel cuts in a component's own frame."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from handloom.parts import solids
from handloom.parts.cage import CELL_FACES
from handloom.parts.component_model import (
    Channel,
    Lane,
    Port,
    Route,
)
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.frames import frame

Point = tuple[float, float, float]
Z = np.array([0.0, 0.0, 1.0])
HALF = D.finger_width / 2  # printed half-section of a finger
CAGE_HALF = D.cage_width / 2
PALM_HALF = D.palm_pitch / 2
PALM_Z = D.palm_thickness / 2
CHANNEL_R = D.channel_diameter / 2
START = -D.mating_overlap  # where a finger piece begins: just inside the part before it
PIN_HOLE_R = D.pin_hole_diameter / 2
PIN_R = D.pin_diameter / 2
# The designed walls around cable lanes: from a lane's channel to the surface, and to a pin hole.
WALL_AT_LANES = HALF - D.lane_offsets[1] - CHANNEL_R
WALL_AT_PIN = D.lane_offsets[0] - CHANNEL_R - PIN_HOLE_R


def face_vertices(cell: int, name: str, cells: NDArray[np.int64]) -> tuple[int, int, int, int]:
    a, b, c, d = (int(cells[cell][i]) for i in CELL_FACES[name])
    return (a, b, c, d)


def make_port(
    origin: NDArray[np.float64],
    y_axis: NDArray[np.float64],
    cage_face: tuple[int, int, int, int],
    knit_face: tuple[int, int, int, int],
) -> Port:
    return Port(frame(origin, y_axis, Z), cage_face, knit_face)


def as_point(v: NDArray[np.float64]) -> Point:
    return (float(v[0]), float(v[1]), float(v[2]))


def make_channel(start: Point, end: Point, anchor: bool = False) -> Channel:
    return Channel(start, end, anchor)


def cut_channels(
    solid: solids.Solid, channels: tuple[Channel, ...], extend: float = 1.0
) -> solids.Solid:
    cutters = []
    for ch in channels:
        a, b = np.array(ch.start), np.array(ch.end)
        direction = (b - a) / np.linalg.norm(b - a)
        start = a - extend * direction
        end = b if ch.anchor else b + extend * direction
        cutters.append(solids.cylinder(start, end, CHANNEL_R, 12))
    return solids.subtract(solid, cutters)


def lane_route(
    length: float, anchor_at: float | None = None
) -> Callable[[str, str | None, Lane | None], Route]:
    """The cable route of a straight shaft: each lane runs the length, or ends at its anchor."""

    def route(entry: str, exit: str | None, lane: Lane | None) -> Route:
        assert lane is not None
        x, z = lane
        end_y = length if exit is not None else (anchor_at if anchor_at is not None else length)
        points: tuple[Point, ...] = ((x, 0.0, z), (x, end_y, z))
        return Route(points, (make_channel(points[0], points[1], anchor=exit is None),))

    return route
