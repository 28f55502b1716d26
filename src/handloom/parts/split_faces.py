"""Where a part can be cut: the cage faces at which two of its cells meet, and the dowel pins
that would join the two pieces there, placed clear of every cable and every hole.

A palm's *units* are its grid components (wrist, connectors, knuckles), each with the finger parts
that are fused to it (a knuckle's finger up to its first joint). A finger's rigid run (a solid
section of many segments, say) has one unit per long shaft, the short parts between fused to
the shaft before them. Two units that share a whole cage face can be printed apart and pinned
together through that face.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from handloom.parts.assembly import Assembly, Body
from handloom.parts.cables import Cable
from handloom.parts.cage import CELL_FACES
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.frames import apply

PALM_HALF = D.palm_pitch / 2
CLEARANCE = 0.8  # mm between a pin's boss and a hole or cable, beyond their own radii
UP = np.array([0.0, 0.0, 1.0])
BOSS_TO_WALL = 2.0  # mm: a pin's boss is widened this far toward the nearer side wall


@dataclass(frozen=True)
class Segment:
    """A straight keep-out: a cable's stretch or a hole's axis, with its radius."""

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    radius: float


@dataclass(frozen=True)
class CutFace:
    """A cage face where unit ``a`` meets unit ``b`` (grid node ids): its centre, its normal
    from ``a`` into ``b``, and the centres of the pins through it (on the face), if any fit."""

    a: int
    b: int
    centre: NDArray[np.float64]
    normal: NDArray[np.float64]
    pins: tuple[NDArray[np.float64], ...]


# The finger shafts: solid bars whose only inner features are their cable channels.
SHAFTS = frozenset(
    {"finger_body", "finger_phalanx", "solid_finger", "finger_adapter", "empty",
     "square_fingertip", "rounded_fingertip"}
)  # fmt: skip
# A shaft is cut at only if both shafts at the face hold a pin's hole and a wall beyond it.
SHORTEST_CUT_SHAFT = D.split_pin_length / 2 + D.split_pin_hole_extra + 2 * D.min_wall


def part_units(assembly: Assembly, body: Body) -> dict[int, tuple[int, ...]]:
    """The units a part can be cut into: a palm's cells (:func:`palm_units`), else a finger's
    long shafts (:func:`shaft_units`)."""
    return palm_units(assembly, body) or shaft_units(assembly, body)


def _long_shaft(assembly: Assembly, node_id: int) -> bool:
    model = assembly.placed[node_id].model
    if model.component not in SHAFTS:
        return False
    span = np.ptp(np.asarray(model.cage_vertices)[:, 1])
    return bool(span >= SHORTEST_CUT_SHAFT)


def shaft_units(assembly: Assembly, body: Body) -> dict[int, tuple[int, ...]]:
    """Long shaft id → the node ids printed with it (itself first), for a part with no grid
    cell: each long shaft whose parent is a long shaft of the same part starts a unit; every
    other node goes with the unit of its nearest such ancestor (or, at the part's proximal
    end, of its nearest such descendant)."""
    members = list(dict.fromkeys(node_id for node_id, _ in body.pieces))
    inside = set(members)
    if any(assembly.placed[n].node.cell is not None for n in members):
        return {}

    def parent(node_id: int) -> int | None:
        up = assembly.placed[node_id].node.parent
        return up if up in inside else None

    def starts(node_id: int) -> bool:
        up = parent(node_id)
        return _long_shaft(assembly, node_id) and up is not None and _long_shaft(assembly, up)

    owner: dict[int, int | None] = {}
    for node_id in members:  # body order: parents before children
        up = parent(node_id)
        if starts(node_id):
            owner[node_id] = node_id
        elif up is not None and owner.get(up) is not None:
            owner[node_id] = owner[up]
        else:
            owner[node_id] = node_id if _long_shaft(assembly, node_id) else None
    first = next((n for n in members if owner[n] is not None), None)
    if first is None:
        return {}
    units: dict[int, list[int]] = {}
    for node_id in members:
        key = owner[node_id] if owner[node_id] is not None else owner[first]
        assert key is not None
        units.setdefault(key, []).append(node_id)
    if len(units) < 2:
        return {}
    return {
        key: tuple(sorted(nodes, key=lambda n: (n != key, members.index(n))))
        for key, nodes in units.items()
    }


def palm_units(assembly: Assembly, body: Body) -> dict[int, tuple[int, ...]]:
    """Grid node id → the node ids fused to it (itself first), for the grid nodes of ``body``."""
    members = list(dict.fromkeys(node_id for node_id, _ in body.pieces))
    units: dict[int, list[int]] = {}
    for node_id in members:
        current: int | None = node_id
        while current is not None and assembly.placed[current].node.cell is None:
            current = assembly.placed[current].node.parent
        if current is None or current not in members:
            return {}  # a part with no grid cell of its own: not a palm
        units.setdefault(current, []).append(node_id)
    return {
        grid: tuple(sorted(nodes, key=lambda n: (n != grid, members.index(n))))
        for grid, nodes in units.items()
    }


def cut_faces(
    assembly: Assembly, units: dict[int, tuple[int, ...]], cables: tuple[Cable, ...]
) -> list[CutFace]:
    """Every whole cage face two units share, with the pins that fit through it."""
    faces_of: dict[frozenset[int], list[int]] = {}
    for node_id, cell in assembly.cage.cells:
        if node_id in units:
            for face in CELL_FACES.values():
                faces_of.setdefault(frozenset(cell[i] for i in face), []).append(node_id)
    keep_out = _cable_segments(cables) + [s for g in units for s in _holes(assembly, g)]
    found: list[CutFace] = []
    placed: list[Segment] = []
    for corners, owners in sorted(faces_of.items(), key=lambda item: sorted(item[1])):
        if len(owners) != 2 or len(corners) != 4 or owners[0] == owners[1]:
            continue
        a, b = sorted(owners)
        points = assembly.cage.points[sorted(corners)]
        centre = points.mean(axis=0)
        normal = _centre(assembly, b) - _centre(assembly, a)
        normal -= normal @ UP * UP
        normal /= np.linalg.norm(normal)
        known = splittable(assembly, a) and splittable(assembly, b)
        shafts = _shaft_face(assembly, a, b)
        pins = _place_pins(centre, normal, keep_out + placed, shafts) if known else ()
        placed += [seg for p in pins for seg in _boss_segments(p, centre, normal)]
        found.append(CutFace(a, b, centre, normal, pins))
    return found


def pin_axis(
    centre: NDArray[np.float64], normal: NDArray[np.float64], reach: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The two ends of a pin's axis, ``reach`` into each piece from the face."""
    return centre - normal * reach, centre + normal * reach


def _centre(assembly: Assembly, node_id: int) -> NDArray[np.float64]:
    cell = next(c for n, c in assembly.cage.cells if n == node_id)
    return np.asarray(assembly.cage.points[list(cell)].mean(axis=0), dtype=np.float64)


def _shaft_face(assembly: Assembly, a: int, b: int) -> bool:
    return all(assembly.placed[n].model.component in SHAFTS for n in (a, b))


# On a shaft's square face: off the centre by this much each way, inside its rounded corners.
SHAFT_PIN_OFFSET = D.finger_width / 2 - D.split_pin_boss / 2 - D.min_wall


def _place_pins(
    centre: NDArray[np.float64],
    normal: NDArray[np.float64],
    keep_out: list[Segment],
    shaft: bool = False,
) -> tuple[NDArray[np.float64], ...]:
    """Two pins as far apart as the face allows, each clear of every keep-out.

    Faces facing along y carry their pins above the palm's mid-plane and faces along x below it,
    so the pins of two faces that meet at one cell's corner never cross. A shaft's face (a
    finger's, 20 mm square) tries the corners and edge middles of a square inside it."""
    across = np.cross(UP, normal)
    if shaft:
        o = SHAFT_PIN_OFFSET
        offsets = [(o, o), (-o, -o), (o, -o), (-o, o), (o, 0.0), (-o, 0.0), (0.0, o), (0.0, -o)]
        candidates = [centre + across * lateral + UP * z for lateral, z in offsets]
    else:
        height = D.split_pin_height * (1 if abs(normal[1]) > abs(normal[0]) else -1)
        candidates = [
            centre + across * lateral + UP * z
            for z in (height, -height)
            for lateral in (D.split_pin_lateral, -D.split_pin_lateral, 9.0, -9.0, 5.0, -5.0)
        ]
    clear = [
        p
        for p in candidates
        if all(_clear(seg, keep_out) for seg in _boss_segments(p, centre, normal))
    ]
    best: tuple[NDArray[np.float64], ...] = ()
    for p, q in combinations(clear, 2):
        if not all(
            _clear(seg, _boss_segments(q, centre, normal))
            for seg in _boss_segments(p, centre, normal)
        ):
            continue  # their bosses would touch: keep them apart or merge them, never tangent
        if not best or np.linalg.norm(p - q) > np.linalg.norm(best[0] - best[1]) + 1e-9:
            best = (p, q)
    return best


def boss_outward(
    pin: NDArray[np.float64], face_centre: NDArray[np.float64], normal: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The way from a pin toward the nearer side wall of its face, along the face, for a pin
    near that wall (an inner pin's boss meets no side wall: zero)."""
    across = np.cross(UP, normal)
    lateral = float((pin - face_centre) @ across)
    if abs(lateral) < D.split_pin_lateral - 1e-6:
        return np.zeros(3)
    return np.asarray(across * (1.0 if lateral >= 0 else -1.0))


def _boss_segments(
    pin: NDArray[np.float64], face_centre: NDArray[np.float64], normal: NDArray[np.float64]
) -> list[Segment]:
    """The keep-out of a pin's boss: its axis, and the axis moved toward the side wall."""
    shift = boss_outward(pin, face_centre, normal) * BOSS_TO_WALL
    radius = D.split_pin_boss / 2
    return [_pin_segment(pin, normal, radius), _pin_segment(pin + shift, normal, radius)]


def _pin_segment(point: NDArray[np.float64], normal: NDArray[np.float64], radius: float) -> Segment:
    reach = D.split_pin_length / 2 + D.split_pin_hole_extra + D.min_wall
    a, b = pin_axis(point, normal, reach)
    return Segment(a, b, radius)


def _clear(pin: Segment, keep_out: list[Segment]) -> bool:
    return all(
        _segment_distance(pin, other) >= pin.radius + other.radius + CLEARANCE for other in keep_out
    )


def _segment_distance(s: Segment, t: Segment, step: float = 0.25) -> float:
    """The least distance between two segments, sampled every ``step`` mm (enough here)."""

    def samples(seg: Segment) -> NDArray[np.float64]:
        n = max(2, int(np.ceil(np.linalg.norm(seg.b - seg.a) / step)) + 1)
        return seg.a + np.linspace(0.0, 1.0, n)[:, None] * (seg.b - seg.a)

    p, q = samples(s), samples(t)
    return float(np.min(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2)))


def _cable_segments(cables: tuple[Cable, ...]) -> list[Segment]:
    radius = max(D.channel_diameter, D.cable_diameter) / 2
    return [
        Segment(a, b, radius)
        for cable in cables
        for a, b in zip(cable.path[:-1], cable.path[1:], strict=True)
    ]


def _holes(assembly: Assembly, node_id: int) -> list[Segment]:
    """The holes of a grid component, from the dimension table, in the hand's frame: a bushing
    hole in each palm cell wall and in a knuckle's palm face; the wrist's mounting holes."""
    placed = assembly.placed[node_id]
    component = placed.model.component
    local: list[tuple[tuple[float, float, float], tuple[float, float, float], float]] = []
    if component in ("wrist", "palm_connector"):
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            mount = component == "wrist" and (dx, dy) == (0, -1)
            radius = (D.mount_cable_hole if mount else D.bushing_hole) / 2
            outer = (dx * (PALM_HALF + 1), dy * (PALM_HALF + 1), 0.0)
            inner = (dx * (PALM_HALF - 8), dy * (PALM_HALF - 8), 0.0)
            local.append((outer, inner, radius))
        if component == "wrist":
            across, through = D.mount_hole_spacing
            for sx in (-1, 1):
                for sz in (-1, 1):
                    x, z = sx * across / 2, sz * through / 2
                    local.append(((x, -PALM_HALF - 1, z), (x, -PALM_HALF + 8, z), D.mount_hole / 2))
    elif component not in SHAFTS:  # a knuckle: its bushing hole, at the palm face (y = 0)
        local.append(((0.0, -1.0, 0.0), (0.0, D.palm_skin + 1.0, 0.0), D.bushing_hole / 2))
    out = []
    for a, b, radius in local:
        ends = apply(placed.placement, np.array([a, b], dtype=float))
        out.append(Segment(ends[0], ends[1], radius))
    return out


def splittable(assembly: Assembly, node_id: int) -> bool:
    """Whether the split knows this component's holes (the built-in palm components, and the
    finger shafts, which have none but their cable channels)."""
    return assembly.placed[node_id].model.component in SHAFTS | {
        "wrist",
        "palm_connector",
        "adduction_knuckle",
        "no_adduction_knuckle",
    }


__all__ = [
    "CutFace",
    "Segment",
    "cut_faces",
    "palm_units",
    "part_units",
    "pin_axis",
    "shaft_units",
    "splittable",
]
