"""A knitted cover's flat pattern: the deformed knitting mesh of a chain of components, unfolded.

A finger cover runs along a chain of components (root first, each entering the next by its
proximal face) and wraps some of its four long sides (left −x, palmar +z, right +x, dorsal −z,
in the first component's frame) and, optionally, its tip. The sides are unrolled around the
chain: at each ring (a face between two components' knitting cells) the chosen sides' edges are
laid out side by side, centred; rings stack up by the mean length of the edges between them. The
tip is a flap on the end of one side (palmar if chosen, else dorsal, else the middle one). A palm
cover lays the palmar (or dorsal) faces of palm cells flat as they lie in the hand's plane.

The pattern is a set of patches: each a planar trapezoid (horizontal bottom and top) matched to
a quad on the 3D knitting mesh, so any pattern point maps back to the hand bilinearly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

import numpy as np
from numpy.typing import NDArray

from handloom.discrete import first_least
from handloom.errors import HandloomError, UnknownNode
from handloom.parts.assembly import Assembly
from handloom.shape.cage_map import bind
from handloom.shape.control_points import Shape

Array = NDArray[np.float64]
Side = Literal["left", "palmar", "right", "dorsal", "tip"]
SIDES: Final[tuple[str, ...]] = ("left", "palmar", "right", "dorsal", "tip")
AROUND: Final[tuple[str, ...]] = ("left", "palmar", "right", "dorsal")  # in order around a finger
# Ring corners in the cell's (u, w): going around, side i runs from corner i to corner i + 1.
_RING_UW: Final = ((0, 0), (0, 1), (1, 1), (1, 0))


class CoverError(HandloomError):
    """A cover cannot be laid out: the message names the cover and what is wrong."""


@dataclass(frozen=True)
class CoverSpec:
    """What a designer chose: a chain of components (by node name, root first: ``start`` to
    ``end``, or ``palm`` cells) and the sides it wraps."""

    name: str
    sides: tuple[str, ...]
    start: str | None = None
    end: str | None = None
    palm: tuple[str, ...] = ()


@dataclass(frozen=True)
class Patch:
    """A trapezoid of the flat pattern and the 3D quad it is.

    ``flat`` (4, 2): bottom-left, bottom-right, top-right, top-left (bottom and top horizontal);
    ``quad`` (4, 3): the matching points on the knitting mesh; ``inside`` a point inside the
    knitting cell, to orient normals outward; ``corners`` the quad's knitting-mesh point ids
    (so the same place can be found on the hand at rest)."""

    node: str
    side: str
    flat: Array
    quad: Array
    inside: Array
    corners: tuple[int, ...] = ()


@dataclass(frozen=True)
class Pattern:
    cover: CoverSpec
    patches: tuple[Patch, ...]
    nodes: tuple[str, ...]

    @property
    def height(self) -> float:
        return float(max(p.flat[:, 1].max() for p in self.patches))


def _node_by_name(assembly: Assembly, name: str, cover: str) -> int:
    try:
        return assembly.design.node(name).id
    except UnknownNode as error:
        raise CoverError(f"cover {cover}: {error}") from error


def chain_nodes(assembly: Assembly, spec: CoverSpec) -> list[int]:
    """The chain from ``start`` down to ``end`` (by default, to the tip below ``start``)."""
    design = assembly.design
    assert spec.start is not None
    first = _node_by_name(assembly, spec.start, spec.name)
    if assembly.placed[first].model.hollow:
        raise CoverError(
            f"cover {spec.name}: {spec.start} is a palm cell; a finger cover starts on a finger "
            "part (cover palm cells with --palm)"
        )
    chain = [first]
    if spec.end is None:
        while True:
            children = [c for _, c in design.ordered_children(design.nodes[chain[-1]])]
            if not children:
                break
            if len(children) > 1:
                names = ", ".join(c.name for c in children)
                raise CoverError(
                    f"cover {spec.name}: {design.nodes[chain[-1]].name} branches "
                    f"({names}): say where the cover ends, or start it on one branch"
                )
            chain.append(children[0].id)
    else:
        last = _node_by_name(assembly, spec.end, spec.name)
        path = [last]
        while path[-1] != first:
            parent = design.nodes[path[-1]].parent
            if parent is None:
                raise CoverError(
                    f"cover {spec.name}: {spec.end} is not below {spec.start} in the design"
                )
            path.append(parent)
        chain = path[::-1]
    for node_id in chain:
        placed = assembly.placed[node_id]
        if placed.model.hollow:
            raise CoverError(
                f"cover {spec.name}: {placed.name} is a palm cell; a finger cover runs along "
                "finger parts (use --palm for palm cells)"
            )
        if len(placed.model.knit_cells) != 1:
            raise CoverError(
                f"cover {spec.name}: {placed.name} splits into branches; a cover runs along one "
                "branch, so start it after the fork"
            )
    return chain


def knit_points(assembly: Assembly, shape: Shape | None = None) -> Array:
    """The knitting mesh's vertices, through the cage map of ``shape`` (at rest without one)."""
    points = assembly.knit.points
    if shape is None:
        return points
    cells = np.array([cell for _, cell in assembly.cage.cells], dtype=np.int64)
    return bind(points, assembly.cage.points, cells).apply(shape.points)


def _knit_cells(assembly: Assembly) -> dict[int, tuple[int, ...]]:
    return {node_id: cell for node_id, cell in assembly.knit.cells}


def _chosen_run(spec: CoverSpec) -> list[int]:
    """The chosen long sides as a run of indices into AROUND (going around, wrapping)."""
    chosen = [i for i, s in enumerate(AROUND) if s in spec.sides]
    if not chosen:
        raise CoverError(
            f"cover {spec.name}: choose at least one of {', '.join(AROUND)} (the tip alone "
            "has nothing to hang from)"
        )
    if len(chosen) == 4:
        return [0, 1, 2, 3]  # the seam runs between dorsal and left
    start = next(i for i in chosen if (i - 1) % 4 not in chosen)
    run = [(start + k) % 4 for k in range(len(chosen))]
    if sorted(run) != chosen:
        raise CoverError(
            f"cover {spec.name}: the sides {', '.join(AROUND[i] for i in chosen)} are not next "
            "to each other, so one cover cannot wrap them"
        )
    return run


def unfold(assembly: Assembly, knit_points: Array, spec: CoverSpec) -> Pattern:
    """The flat pattern of ``spec`` on the knitting mesh at ``knit_points`` (deformed)."""
    unknown = [s for s in spec.sides if s not in SIDES]
    if unknown:
        raise CoverError(
            f"cover {spec.name}: unknown side {unknown[0]!r}; sides are {', '.join(SIDES)}"
        )
    if spec.palm:
        return _unfold_palm(assembly, knit_points, spec)
    chain = chain_nodes(assembly, spec)
    cells = _knit_cells(assembly)
    run = _chosen_run(spec)
    # Rings of control-point ids, in the first cell's around-order, carried through each
    # component's proximal face (a turned joint permutes them).
    rings: list[list[int]] = []
    owners: list[int] = []
    for position, node_id in enumerate(chain):
        cell = cells[node_id]
        proximal = {(u, w): cell[u + 4 * w] for u in (0, 1) for w in (0, 1)}
        distal = {(u, w): cell[u + 2 + 4 * w] for u in (0, 1) for w in (0, 1)}
        if position == 0:
            rings.append([proximal[uw] for uw in _RING_UW])
        ring = rings[-1]
        by_id = {pid: uw for uw, pid in proximal.items()}
        if any(pid not in by_id for pid in ring):
            name = assembly.placed[node_id].name
            raise CoverError(
                f"cover {spec.name}: {name} does not continue the chain through its proximal "
                "face, so the cover cannot run on along it"
            )
        rings.append([distal[by_id[pid]] for pid in ring])
        owners.append(node_id)
    corners = [run[0]] + [(i + 1) % 4 for i in run]  # ring corners along the unrolled sides
    xs: list[Array] = []
    ys = [0.0]
    for j, ring in enumerate(rings):
        pts = knit_points[[ring[c] for c in corners]]
        x = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        xs.append(x - x[-1] / 2)
        if j:
            prev = knit_points[[rings[j - 1][c] for c in corners]]
            ys.append(ys[-1] + float(np.linalg.norm(pts - prev, axis=1).mean()))
    patches = []
    for j, node_id in enumerate(owners):
        inside = knit_points[list(cells[node_id])].mean(axis=0)
        name = assembly.placed[node_id].name
        for k, side in enumerate(run):
            a, b = corners[k], corners[k + 1]
            flat = np.array(
                [[xs[j][k], ys[j]], [xs[j][k + 1], ys[j]], [xs[j + 1][k + 1], ys[j + 1]],
                 [xs[j + 1][k], ys[j + 1]]]
            )  # fmt: skip
            ids = (rings[j][a], rings[j][b], rings[j + 1][b], rings[j + 1][a])
            patches.append(Patch(name, AROUND[side], flat, knit_points[list(ids)], inside, ids))
    if "tip" in spec.sides:
        last = assembly.design.nodes[chain[-1]]
        if assembly.design.children.get(last.id):
            raise CoverError(
                f"cover {spec.name}: it ends at {last.name}, which is not a fingertip, so it has "
                "no tip to wrap: leave out 'tip' or run the cover to the end of the finger"
            )
        patches.append(_tip_flap(assembly, knit_points, spec, run, corners, rings, xs, ys, owners))
    names = tuple(assembly.placed[n].name for n in chain)
    return Pattern(spec, tuple(patches), names)


def _tip_flap(
    assembly: Assembly,
    knit_points: Array,
    spec: CoverSpec,
    run: list[int],
    corners: list[int],
    rings: list[list[int]],
    xs: list[Array],
    ys: list[float],
    owners: list[int],
) -> Patch:
    """The end face, hung from the distal edge of one chosen side."""
    names = [AROUND[i] for i in run]
    host = next((s for s in ("palmar", "dorsal") if s in names), names[len(names) // 2])
    k = names.index(host)
    side = run[k]
    ring = rings[-1]
    a, b = ring[side], ring[(side + 1) % 4]
    # across the end face, each corner of the host edge faces the corner of the opposite side
    b_far, a_far = ring[(side + 2) % 4], ring[(side + 3) % 4]
    pa, pb, pa_far, pb_far = knit_points[[a, b, a_far, b_far]]
    depth = float((np.linalg.norm(pa_far - pa) + np.linalg.norm(pb_far - pb)) / 2)
    x0, x1 = xs[-1][k], xs[-1][k + 1]
    half = float(np.linalg.norm(pb_far - pa_far)) / 2
    mid = (x0 + x1) / 2
    y0 = ys[-1]
    flat = np.array([[x0, y0], [x1, y0], [mid + half, y0 + depth], [mid - half, y0 + depth]])
    quad = np.array([pa, pb, pb_far, pa_far])
    node_id = owners[-1]
    cell = _knit_cells(assembly)[node_id]
    inside = knit_points[list(cell)].mean(axis=0)
    ids = (a, b, b_far, a_far)
    return Patch(assembly.placed[node_id].name, "tip", flat, quad, inside, ids)


def _unfold_palm(assembly: Assembly, knit_points: Array, spec: CoverSpec) -> Pattern:
    sides = set(spec.sides)
    if not sides <= {"palmar", "dorsal"} or len(sides) != 1:
        raise CoverError(f"cover {spec.name}: a palm cover wraps one face: palmar or dorsal")
    w = 1 if "palmar" in sides else 0
    mirror = 1.0 if w == 1 else -1.0  # the dorsal face is laid out as seen from the back
    cells = _knit_cells(assembly)
    patches = []
    ids = [_node_by_name(assembly, name, spec.name) for name in spec.palm]
    for node_id in ids:
        placed = assembly.placed[node_id]
        if not placed.model.hollow:
            raise CoverError(f"cover {spec.name}: {placed.name} is not a palm cell")
    # Rows of the palm lie at different heights: the pattern keeps each cell's own outline and
    # straightens every row to a common height so courses run straight across.
    for node_id in ids:
        cell = cells[node_id]
        face = [cell[0 + 4 * w], cell[1 + 4 * w], cell[3 + 4 * w], cell[2 + 4 * w]]
        if mirror < 0:
            face = [face[1], face[0], face[3], face[2]]
        quad = knit_points[face]
        bottom, top = quad[:2, 1].mean(), quad[2:, 1].mean()
        flat = np.array([[mirror * q[0], bottom if i < 2 else top] for i, q in enumerate(quad)])
        inside = knit_points[list(cell)].mean(axis=0)
        patches.append(Patch(assembly.placed[node_id].name, "palmar" if w else "dorsal", flat,
                             quad, inside, tuple(face)))  # fmt: skip
    low = min(p.flat[:, 1].min() for p in patches)
    shifted = tuple(
        Patch(p.node, p.side, p.flat - np.array([0.0, low]), p.quad, p.inside, p.corners)
        for p in patches
    )
    names = tuple(assembly.placed[n].name for n in ids)
    return Pattern(spec, shifted, names)


def pattern_points_to_hand(
    pattern: Pattern, points: Array, knit_mesh: Array | None = None
) -> tuple[NDArray[np.int64], Array, Array]:
    """For flat points (n, 2): the index of the patch each lies in (the nearest, for a point
    just outside all), and its points and outward normals on the hand (n, 3): on the knitting
    mesh the pattern was unfolded from, or, given ``knit_mesh`` (its points in another shape,
    such as at rest), at the same place on that."""
    x, y = points[:, 0], points[:, 1]
    n = len(pattern.patches)
    strays = np.full((len(points), n), np.inf)  # mm outside each patch (0 inside)
    us, vs = np.zeros((len(points), n)), np.zeros((len(points), n))
    for i, patch in enumerate(pattern.patches):
        (x0, y0), (x1, _), (x2, y2), (x3, _) = patch.flat
        if y2 - y0 <= 1e-12:
            continue
        v = (y - y0) / (y2 - y0)
        left, right = x0 + v * (x3 - x0), x1 + v * (x2 - x1)
        width = right - left
        u = np.where(np.abs(width) > 1e-12, (x - left) / np.where(width == 0, 1, width), 0.5)
        across, up = np.abs(width), y2 - y0
        strays[:, i] = np.maximum.reduce(
            [np.zeros_like(u), -u * across, (u - 1) * across, -v * up, (v - 1) * up]
        )
        us[:, i], vs[:, i] = u, v

    def what(row: int) -> str:
        return f"cover {pattern.cover.name}: the patch of the point {points[row].tolist()}"

    # a point on the line between two patches (a stitch centred on the edge of a side) is a
    # tie, whichever side of the line the last bit puts it: it goes to the patch nearer the
    # middle of the pattern across (the palmar side of left, palmar, right), then the first
    middle = np.array([abs(float(p.flat[:, 0].mean())) for p in pattern.patches])
    best = first_least(strays, what, prefer=middle)
    rows = np.arange(len(points))
    best_u, best_v = us[rows, best], vs[rows, best]
    u, v = np.clip(best_u, 0, 1)[:, None], np.clip(best_v, 0, 1)[:, None]
    if knit_mesh is None:
        quads = np.array([p.quad for p in pattern.patches])[best]  # (n, 4, 3)
        insides = np.array([p.inside for p in pattern.patches])[best]
    else:
        quads = np.array([knit_mesh[list(p.corners)] for p in pattern.patches])[best]
        # the inside point keeps its offset from the quad's centre: it only orients normals
        offsets = np.array([p.inside - p.quad.mean(axis=0) for p in pattern.patches])[best]
        insides = quads.mean(axis=1) + offsets
    q0, q1, q2, q3 = quads[:, 0], quads[:, 1], quads[:, 2], quads[:, 3]
    position = (1 - u) * (1 - v) * q0 + u * (1 - v) * q1 + u * v * q2 + (1 - u) * v * q3
    du = (1 - v) * (q1 - q0) + v * (q2 - q3)
    dv = (1 - u) * (q3 - q0) + u * (q2 - q1)
    normal = np.cross(du, dv)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(length > 1e-12, normal / np.where(length == 0, 1, length), 0.0)
    flip = np.einsum("ij,ij->i", normal, position - insides) < 0
    normal[flip] *= -1
    return best, position, normal


def pattern_point_to_hand(pattern: Pattern, point: Array) -> tuple[Patch, Array, Array]:
    """The patch a flat point lies in, and the point and outward normal on the hand."""
    index, position, normal = pattern_points_to_hand(pattern, np.asarray(point, float)[None, :2])
    return pattern.patches[int(index[0])], position[0], normal[0]
