"""Design graph → assembly: placed components, one shared set of cage control points, the
rigid bodies between joints and the kinematic tree.

Placement follows the ports: a palm cell sits on its grid cell, a knuckle on its parent's face,
and a finger part on its parent's port, turned about the finger axis by its turn. Mating faces are
checked to coincide and their vertices become one control point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from handloom.errors import HandloomError
from handloom.grammar.design import ROOT, Design, Node
from handloom.grammar.rules import is_terminal
from handloom.parts.catalog import model_for
from handloom.parts.component_model import ComponentModel, Kinematics
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import Matrix, apply, apply_direction, attach, translation

MATING_TOLERANCE = 1e-6  # mm


class MatingError(HandloomError):
    """Two mating faces do not coincide."""


@dataclass(frozen=True)
class Placed:
    """One component instance where it sits: ``placement`` maps its frame to the hand's."""

    node: Node
    name: str
    model: ComponentModel
    placement: Matrix
    entry: str | None  # the port it mates with its parent by

    @property
    def terminal(self) -> bool:
        return is_terminal(self.node.symbol)


@dataclass(frozen=True)
class Body:
    """A rigid body: the pieces fused into one printed part. ``name`` is ``palm`` or
    ``segment-<joint>`` (what moves after that joint)."""

    name: str
    pieces: tuple[tuple[int, str], ...]  # (node id, piece label)


@dataclass(frozen=True)
class KinematicJoint:
    node: str
    type: str
    parent: str  # body names
    child: str
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]
    range: tuple[float, float]
    driven: bool


@dataclass(frozen=True)
class SharedVertices:
    """Cage (or knitting) vertices of all components, merged where mating faces meet (and, for
    the cage, wherever the vertices of two components coincide).

    ``points`` (n, 3) are the control points; ``index[node]`` maps each of a component's own
    vertices to its control point; ``cells`` lists (node id, 8 control-point indices)."""

    points: NDArray[np.float64]
    index: dict[int, NDArray[np.int64]]
    cells: tuple[tuple[int, tuple[int, ...]], ...]


@dataclass(frozen=True)
class Assembly:
    design: Design
    placed: dict[int, Placed]
    cage: SharedVertices
    knit: SharedVertices
    bodies: tuple[Body, ...]
    joints: tuple[KinematicJoint, ...]
    body_of: dict[tuple[int, str], str] = field(default_factory=dict)


def entry_port(model: ComponentModel, node: Node) -> str | None:
    if node.parent is None:
        return None
    if node.child_port in model.ports:
        return node.child_port
    return "palm" if "palm" in model.ports else "proximal"


def _placements(design: Design) -> dict[int, Placed]:
    placed: dict[int, Placed] = {}
    pitch = DIMENSIONS.palm_pitch
    order = [design.nodes[ROOT]]
    while order:
        node = order.pop(0)
        locked = node.id in design.locked
        model = model_for(design.grammar, node.symbol, node.branches, locked)
        entry = entry_port(model, node)
        if node.parent is None or (
            node.cell is not None and entry in ("up", "down", "left", "right")
        ):
            assert node.cell is not None
            placement = translation((node.cell[0] * pitch, node.cell[1] * pitch, 0.0))
        else:
            parent = placed[node.parent]
            assert node.parent_port is not None and entry is not None
            port = parent.placement @ parent.model.ports[node.parent_port].frame
            placement = attach(
                port, model.ports[entry].frame, node.turn if node.cell is None else 0
            )
        placed[node.id] = Placed(node, node.name, model, placement, entry)
        order.extend(child for _, child in design.ordered_children(node))
    return placed


class _UnionFind:
    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


def _share(placed: dict[int, Placed], which: str) -> SharedVertices:
    offsets: dict[int, int] = {}
    world: list[NDArray[np.float64]] = []
    total = 0
    for node_id, p in placed.items():
        local = p.model.cage_vertices if which == "cage" else p.model.knit_vertices
        offsets[node_id] = total
        world.append(apply(p.placement, local))
        total += len(local)
    points = np.vstack(world)
    uf = _UnionFind(total)
    for node_id, p in placed.items():
        if p.node.parent is None or p.entry is None:
            continue
        parent = placed[p.node.parent]
        assert p.node.parent_port is not None
        mine = _face(p.model, p.entry, which)
        theirs = _face(parent.model, p.node.parent_port, which)
        a = [offsets[node_id] + i for i in mine]
        b = [offsets[parent.node.id] + i for i in theirs]
        for i in a:
            distances = np.linalg.norm(points[b] - points[i], axis=1)
            j = int(np.argmin(distances))
            if distances[j] > MATING_TOLERANCE:
                raise MatingError(
                    f"{p.name}'s {which} face '{p.entry}' does not meet {parent.name}'s face "
                    f"'{p.node.parent_port}': a vertex is {distances[j]:.4g} mm from the nearest "
                    "one (mating faces must have the same four vertices)"
                )
            uf.union(i, b[j])
    if which == "cage":
        # Cells that touch without being parent and child (a 2 × 2 palm block, a finger beside
        # a cell) meet at coincident vertices too: each such place is one control point, or
        # moving one copy would open a crack between cells of one printed part.
        owner = np.repeat(np.arange(len(world)), [len(w) for w in world])
        for i, j in cKDTree(points).query_pairs(MATING_TOLERANCE):
            if owner[i] != owner[j]:
                uf.union(int(i), int(j))
    roots = sorted({uf.find(i) for i in range(total)})
    number = {r: k for k, r in enumerate(roots)}
    merged = np.array([points[r] for r in roots])
    index = {
        node_id: np.array(
            [number[uf.find(offsets[node_id] + i)] for i in range(len(w))], dtype=np.int64
        )
        for (node_id, w) in zip(placed, world, strict=True)
    }
    cells = tuple(
        (node_id, tuple(int(index[node_id][v]) for v in cell))
        for node_id, p in placed.items()
        for cell in (p.model.cage_cells if which == "cage" else p.model.knit_cells)
    )
    return SharedVertices(merged, index, cells)


def _face(model: ComponentModel, port: str, which: str) -> tuple[int, int, int, int]:
    spec = model.ports[port]
    return spec.cage_face if which == "cage" else spec.knit_face


def _bodies(
    design: Design, placed: dict[int, Placed]
) -> tuple[list[Body], list[KinematicJoint], dict[tuple[int, str], str]]:
    members: dict[str, list[tuple[int, str]]] = {"palm": []}
    body_of: dict[tuple[int, str], str] = {}
    joints: list[KinematicJoint] = []
    joint_types = {j.node: j.type for j in design.joints()}  # turns decide flexion or ab/adduction
    stack: list[tuple[Node, str]] = [(design.nodes[ROOT], "palm")]
    while stack:
        node, body = stack.pop()
        p = placed[node.id]
        outgoing = body
        labels = [piece_label for piece_label in _labels(p.model)]
        if "distal" in labels:
            outgoing = f"segment-{p.name}"
            members[outgoing] = []
            kin: Kinematics | None = p.model.kinematics
            assert kin is not None
            joints.append(
                KinematicJoint(
                    node=p.name,
                    type=joint_types.get(p.name, kin.type),
                    parent=body,
                    child=outgoing,
                    origin=apply(p.placement, kin.origin[None, :])[0],
                    axis=apply_direction(p.placement, kin.axis[None, :])[0],
                    range=kin.range,
                    driven=node.id not in design.locked,
                )
            )
        for label in labels:
            target = {"body": body, "proximal": body, "distal": outgoing, "pin": "pins"}[label]
            if target != "pins":
                members[target].append((node.id, label))
            body_of[(node.id, label)] = target
        for _, child in reversed(list(design.ordered_children(node))):
            stack.append((child, outgoing))
    bodies = [Body(name, tuple(pieces)) for name, pieces in members.items() if pieces]
    return bodies, joints, body_of


def _labels(model: ComponentModel) -> list[str]:
    """The piece labels a model has (without building its geometry)."""
    if model.kinematics is None:
        return ["body"]
    return ["proximal", "pin", "distal"]


def assemble(design: Design) -> Assembly:
    """Place every component of ``design``, find its bodies and joints (partial designs too)."""
    placed = _placements(design)
    bodies, joints, body_of = _bodies(design, placed)
    return Assembly(
        design=design,
        placed=placed,
        cage=_share(placed, "cage"),
        knit=_share(placed, "knit"),
        bodies=tuple(bodies),
        joints=tuple(joints),
        body_of=body_of,
    )
