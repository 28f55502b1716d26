"""A part too large for the printer (a palm, or a finger's long rigid run) → the fewest pieces
that fit, cut along the cage faces where its cells meet and joined by steel dowel pins glued into
holes in both faces.

The search works on the part's units (``split_faces.part_units``): every piece is a connected
group of units, every group must fit the printer (the caller says what fits: the rest part, or the
part through the cage map of a shaped design), and among the partitions with the fewest pieces
the one that cuts the fewest faces wins. Each cut face carries two pins; inside each hollow cell a
solid boss round each pin's hole gives it depth, clear of the cables and the bushing holes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.parts import solids
from handloom.parts.assembly import Assembly
from handloom.parts.cables import Routing
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.print_parts import PrintPart, placed_pieces
from handloom.parts.split_faces import (
    BOSS_TO_WALL,
    CutFace,
    boss_outward,
    cut_faces,
    part_units,
    pin_axis,
)

MAX_PIECES = 12  # beyond this many pieces a palm is better redesigned than glued

Fits = Callable[[solids.Solid, tuple[str, ...]], bool]  # (rest solid, its components) → fits?


class UnsplittablePart(HandloomError):
    """A part too large for the printer that no split along its cells' faces makes fit."""


@dataclass(frozen=True)
class JoiningPin:
    """A dowel pin glued into both pieces across a cut face, in the hand's frame."""

    between: tuple[str, str]  # the two pieces
    cells: tuple[str, str]  # the two components whose shared face it crosses
    solid: solids.Solid
    centre: NDArray[np.float64]  # where its axis crosses the face
    axis: NDArray[np.float64]  # the face normal, from the first piece into the second
    diameter: float
    length: float


@dataclass(frozen=True)
class PartSplit:
    """A part printed as ``pieces``, joined at ``faces`` (piece, piece, cell, cell) by ``pins``."""

    part: str
    pieces: tuple[PrintPart, ...]
    faces: tuple[tuple[str, str, str, str], ...]
    pins: tuple[JoiningPin, ...]


def split_part(assembly: Assembly, part: PrintPart, routing: Routing, fits: Fits) -> PartSplit:
    """Split ``part`` (at rest) into the fewest pieces ``fits`` accepts, pinned across the cuts.

    Raises :class:`UnsplittablePart` naming the cells when one alone is too large, when the part
    has no cells to cut between, or when no partition into at most ``MAX_PIECES`` pieces fits."""
    body = next(b for b in assembly.bodies if b.name == part.name)
    units = part_units(assembly, body)
    names = {i: p.name for i, p in assembly.placed.items()}
    if len(units) < 2:
        raise UnsplittablePart(
            f"part {part.name} ({' '.join(part.nodes)}) has no two palm cells or finger shafts "
            "to cut between"
        )
    faces = cut_faces(assembly, units, routing.cables)
    blocks = _blocks(list(units), faces)
    pieces = placed_pieces(assembly, routing)
    labels = {node: label for node, label in body.pieces}

    def members(group: frozenset[int]) -> list[int]:
        return [n for g in sorted(group) for n in units[g]]

    cache: dict[frozenset[int], bool] = {}

    def group_fits(group: frozenset[int]) -> bool:
        if group not in cache:
            nodes = members(group)
            preview = solids.union(pieces[(n, labels[n])] for n in nodes)
            cache[group] = fits(preview, tuple(names[n] for n in nodes))
        return cache[group]

    too_large = [b for b in blocks if not group_fits(b)]
    if too_large:
        described = "; ".join(_describe(members(b), names) for b in too_large)
        raise UnsplittablePart(
            f"part {part.name} cannot be split into pieces that fit: {described} alone "
            "does not fit (a part is cut only between its palm cells or its finger shafts)"
        )
    pinned = [f for f in faces if f.pins]
    partition = _fewest_pieces(blocks, pinned, group_fits)
    if partition is None:
        raise UnsplittablePart(
            f"part {part.name} does not fit in {MAX_PIECES} pieces or fewer cut between its cells"
        )
    return _build(assembly, part, partition, pinned, units, pieces, labels, names)


BOSS_SET_IN = 0.5  # mm: bosses start inside the face wall, so no face of theirs is coplanar
HULL_SHRINK = 0.98  # bosses stay inside the cell's outline (about 0.4 mm in from a 40 mm cell)


def _boss(
    centre: NDArray[np.float64],
    face: CutFace,
    into: NDArray[np.float64],
    reach: float,
    own: solids.Solid,
) -> solids.Solid:
    """A solid column round a pin hole inside one cell, from just inside the face wall to beyond
    the hole's bottom, widened toward the nearer side wall (so it crosses into that wall rather
    than touching it along a line), and kept inside the cell's outline."""
    ends = [centre + into * BOSS_SET_IN, centre + into * reach]
    shift = boss_outward(centre, face.centre, face.normal) * BOSS_TO_WALL
    columns = [solids.cylinder(ends[0], ends[1], D.split_pin_boss / 2)]
    columns.append(solids.cylinder(ends[0] + shift, ends[1] + shift, D.split_pin_boss / 2))
    lo, hi = np.array(own.bounding_box()).reshape(2, 3)
    middle = (lo + hi) / 2
    outline = own.hull().translate(list(-middle)).scale(HULL_SHRINK).translate(list(middle))
    return solids.Manifold.batch_hull(columns) ^ outline


def _describe(nodes: list[int], names: dict[int, str]) -> str:
    first, rest = names[nodes[0]], [names[n] for n in nodes[1:]]
    return f"cell {first}" + (f" (with {' '.join(rest)})" if rest else "")


def _blocks(units: list[int], faces: list[CutFace]) -> list[frozenset[int]]:
    """Units that must print together: those whose shared face has no room for pins."""
    root = {u: u for u in units}

    def find(u: int) -> int:
        while root[u] != u:
            u = root[u]
        return u

    for face in faces:
        if not face.pins:
            root[find(face.b)] = find(face.a)
    groups: dict[int, set[int]] = {}
    for u in units:
        groups.setdefault(find(u), set()).add(u)
    return sorted((frozenset(g) for g in groups.values()), key=min)


# The exact search tries every partition into connected groups: fine for the palms people
# draw, exponential for the largest the grammar grows (23 cells: millions of connected sets).
# Past this many connected sets or new groups to fit, the pieces are grown greedily instead.
SEARCH_BUDGET = 3000


class _OverBudget(Exception):
    pass


def _fewest_pieces(
    blocks: list[frozenset[int]],
    faces: list[CutFace],
    fits: Callable[[frozenset[int]], bool],
    budget: int = SEARCH_BUDGET,
) -> list[frozenset[int]] | None:
    """The partition of the blocks into the fewest connected groups that all fit; among those,
    the one cutting the fewest faces (then the first found). A part too large for that search
    (``budget``) is cut greedily (:func:`_grown_pieces`): every piece still fits and is whole,
    but there may be more pieces than the fewest."""
    neighbours: dict[frozenset[int], set[frozenset[int]]] = {b: set() for b in blocks}
    block_of = {u: b for b in blocks for u in b}
    for face in faces:
        a, b = block_of[face.a], block_of[face.b]
        if a != b:
            neighbours[a].add(b)
            neighbours[b].add(a)

    def cuts(partition: list[frozenset[int]]) -> int:
        group_of = {u: i for i, g in enumerate(partition) for u in g}
        return sum(1 for f in faces if group_of[f.a] != group_of[f.b])

    spent = [0]
    tried: set[frozenset[int]] = set()

    def counted_fits(units: frozenset[int]) -> bool:
        if units not in tried:
            tried.add(units)
            spent[0] += 1
            if spent[0] > budget:
                raise _OverBudget
        return fits(units)

    try:
        for count in range(1, min(len(blocks), MAX_PIECES) + 1):
            found = list(_partitions(frozenset(blocks), count, neighbours, counted_fits, spent,
                                     budget))  # fmt: skip
            if found:
                return min(found, key=cuts)
    except _OverBudget:
        grown = _grown_pieces(blocks, neighbours, fits)
        return grown if len(grown) <= MAX_PIECES else None
    return None


def _grown_pieces(
    blocks: list[frozenset[int]],
    neighbours: dict[frozenset[int], set[frozenset[int]]],
    fits: Callable[[frozenset[int]], bool],
) -> list[frozenset[int]]:
    """Pieces grown one at a time from the lowest block left: each takes on neighbouring blocks
    (lowest first) for as long as the piece still fits. Every block fits alone (checked before)."""
    remaining = set(blocks)
    pieces: list[frozenset[int]] = []
    while remaining:
        first = min(remaining, key=min)
        group = {first}
        remaining.discard(first)
        grew = True
        while grew:
            grew = False
            border = sorted({n for b in group for n in neighbours[b] if n in remaining}, key=min)
            for block in border:
                units = frozenset(u for b in group | {block} for u in b)
                if fits(units):
                    group.add(block)
                    remaining.discard(block)
                    grew = True
        pieces.append(frozenset(u for b in group for u in b))
    return pieces


def _partitions(
    remaining: frozenset[frozenset[int]],
    count: int,
    neighbours: dict[frozenset[int], set[frozenset[int]]],
    fits: Callable[[frozenset[int]], bool],
    spent: list[int],
    budget: int,
) -> Iterator[list[frozenset[int]]]:
    if not remaining:
        yield []
        return
    if count == 0:
        return
    first = min(remaining, key=min)
    for group in _connected_sets(first, remaining, neighbours, spent, budget):
        units = frozenset(u for b in group for u in b)
        if fits(units):
            for rest in _partitions(remaining - group, count - 1, neighbours, fits, spent,
                                    budget):  # fmt: skip
                yield [units, *rest]


def _connected_sets(
    start: frozenset[int],
    within: frozenset[frozenset[int]],
    neighbours: dict[frozenset[int], set[frozenset[int]]],
    spent: list[int],
    budget: int,
) -> Iterator[frozenset[frozenset[int]]]:
    """Every connected set of blocks in ``within`` that contains ``start``, largest first; each
    set found counts against the search's ``budget`` (``spent``)."""
    seen: set[frozenset[frozenset[int]]] = set()
    frontier = [frozenset([start])]
    while frontier:
        seen.update(frontier)
        spent[0] += len(frontier)
        if spent[0] > budget:
            raise _OverBudget
        grown = []
        for group in frontier:
            for block in group:
                for other in neighbours[block] & within:
                    bigger = group | {other}
                    if other not in group and bigger not in seen:
                        seen.add(bigger)
                        grown.append(bigger)
        frontier = grown
    yield from sorted(seen, key=lambda g: (-len(g), sorted(min(b) for b in g)))


def _build(
    assembly: Assembly,
    part: PrintPart,
    partition: list[frozenset[int]],
    faces: list[CutFace],
    units: dict[int, tuple[int, ...]],
    pieces: dict[tuple[int, str], solids.Solid],
    labels: dict[int, str],
    names: dict[int, str],
) -> PartSplit:
    """The pieces' solids: each group's components, trimmed off its neighbours' cells, with a
    boss round every pin hole on its side and the holes drilled; and the pins themselves."""
    order = sorted(partition, key=lambda g: min(units[min(g)]))
    piece_name = {u: f"{part.name}-{i}" for i, g in enumerate(order, 1) for u in g}
    cells = {n: solids.hull(assembly.cage.points[list(c)]) for n, c in assembly.cage.cells}
    hole_reach = D.split_pin_length / 2 + D.split_pin_hole_extra
    boss_reach = hole_reach + 1.5
    cut = [f for f in faces if piece_name[f.a] != piece_name[f.b]]
    bosses: dict[str, list[solids.Solid]] = {}
    holes = []
    pins = []
    for face in cut:
        for centre in face.pins:
            for side, sign in ((face.a, -1.0), (face.b, 1.0)):
                own = pieces[(side, labels[side])]
                boss = _boss(centre, face, sign * face.normal, boss_reach, own)
                bosses.setdefault(piece_name[side], []).append(boss)
            a, b = pin_axis(centre, face.normal, hole_reach)
            holes.append(solids.cylinder(a, b, D.split_pin_hole_diameter / 2))
            a, b = pin_axis(centre, face.normal, D.split_pin_length / 2)
            pins.append(
                JoiningPin(
                    (piece_name[face.a], piece_name[face.b]),
                    (names[face.a], names[face.b]),
                    solids.cylinder(a, b, D.split_pin_diameter / 2),
                    centre,
                    face.normal,
                    D.split_pin_diameter,
                    D.split_pin_length,
                )
            )
    printed = []
    for group in order:
        name = piece_name[min(group)]
        nodes = [n for g in sorted(group, key=lambda g: units[g][0]) for n in units[g]]
        nodes.sort(key=lambda n: part.nodes.index(names[n]))
        others = [cells[g] for g in units if g not in group]
        solid = solids.subtract(solids.union(pieces[(n, labels[n])] for n in nodes), others)
        solid = solids.subtract(solids.union([solid, *bosses.get(name, [])]), holes)
        printed.append(PrintPart(name, solid, tuple(names[n] for n in nodes)))
    return PartSplit(
        part.name,
        tuple(printed),
        tuple((piece_name[f.a], piece_name[f.b], names[f.a], names[f.b]) for f in cut),
        tuple(pins),
    )
