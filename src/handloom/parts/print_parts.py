"""Assembly → printed parts: each rigid body's pieces fused into one solid with manifold3d.

Pieces are built once per (model, channels) and moved into place; pins are stock dowel pins,
kept as solids so the checks can see them, but not printed.
"""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np
import trimesh

from handloom.parts import solids
from handloom.parts.assembly import Assembly
from handloom.parts.cables import Routing, route_cables
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import Matrix


@dataclass(frozen=True)
class PrintPart:
    """A printed part in the hand's frame, with the nodes it is made of."""

    name: str
    solid: manifold3d.Manifold
    nodes: tuple[str, ...]
    # A deformed part keeps its mapped mesh as it is: rebuilding a manifold from it lets
    # manifold3d collapse short edges, which can fold a nearly flat surface.
    surface: trimesh.Trimesh | None = None

    def mesh(self) -> trimesh.Trimesh:
        """The surface as the part's STL file holds it: what is checked is what is written."""
        if self.surface is not None:
            return self.surface.copy()
        return to_trimesh(solids.rounded_to_float32(self.solid))


@dataclass(frozen=True)
class StockPin:
    joint: str
    solid: manifold3d.Manifold
    length: float
    diameter: float


@dataclass(frozen=True)
class PartsResult:
    parts: tuple[PrintPart, ...]
    pins: tuple[StockPin, ...]
    routing: Routing


def to_trimesh(solid: manifold3d.Manifold) -> trimesh.Trimesh:
    mesh = solid.to_mesh()
    return trimesh.Trimesh(
        vertices=np.asarray(mesh.vert_properties)[:, :3],
        faces=np.asarray(mesh.tri_verts),
        process=False,
    )


def _place(solid: manifold3d.Manifold, placement: Matrix) -> manifold3d.Manifold:
    return solid.transform(np.asarray(placement)[:3, :].tolist())


def placed_pieces(
    assembly: Assembly, routing: Routing | None = None
) -> dict[tuple[int, str], manifold3d.Manifold]:
    """Every piece of every component, with its cable channels, in the hand's frame."""
    channels = routing.channels if routing is not None else {}
    out: dict[tuple[int, str], manifold3d.Manifold] = {}
    for node_id, placed in assembly.placed.items():
        for piece in placed.model.pieces(channels.get(node_id, ())):
            out[(node_id, piece.label)] = solids.evaluated(_place(piece.solid, placed.placement))
    return out


def print_parts(assembly: Assembly) -> PartsResult:
    """The printed parts (one per rigid body) and the stock pins of a complete design."""
    routing = route_cables(assembly)
    pieces = placed_pieces(assembly, routing)
    names = {node_id: p.name for node_id, p in assembly.placed.items()}
    parts = []
    for body in assembly.bodies:
        solid = solids.union(pieces[key] for key in body.pieces)
        nodes = tuple(dict.fromkeys(names[node_id] for node_id, _ in body.pieces))
        parts.append(PrintPart(body.name, solid, nodes))
    pins = []
    for (node_id, label), solid in pieces.items():
        if label == "pin":
            pins.append(
                StockPin(names[node_id], solid, DIMENSIONS.finger_width, DIMENSIONS.pin_diameter)
            )
    return PartsResult(tuple(parts), tuple(pins), routing)
