"""A viewable 3D model of any design, partial or complete: non-terminals green, terminals yellow
(as in the paper), stock pins grey."""

from __future__ import annotations

import numpy as np
import trimesh

from handloom.assembly import Assembly
from handloom.print_parts import PartsResult, placed_pieces, to_trimesh
from handloom.render import GREEN, GREY, YELLOW, Colour


def hand_meshes(
    assembly: Assembly, parts: PartsResult | None = None
) -> list[tuple[str, trimesh.Trimesh, Colour]]:
    """Named, coloured meshes: the printed parts and pins if given, else every component."""
    if parts is not None:
        named = [(p.name, p.mesh(), YELLOW) for p in parts.parts]
        named += [(f"pin {q.joint}", to_trimesh(q.solid), GREY) for q in parts.pins]
        return named
    out = []
    pieces = placed_pieces(assembly)
    for (node_id, label), solid in pieces.items():
        placed = assembly.placed[node_id]
        colour = GREY if label == "pin" else (YELLOW if placed.terminal else GREEN)
        out.append((f"{placed.name} {label}", to_trimesh(solid), colour))
    return out


def hand_scene(assembly: Assembly, parts: PartsResult | None = None) -> trimesh.Scene:
    scene = trimesh.Scene()
    for name, mesh, colour in hand_meshes(assembly, parts):
        mesh = mesh.copy()
        rgba = np.array([*colour, 1.0]) * 255
        mesh.visual = trimesh.visual.ColorVisuals(
            mesh, face_colors=np.tile(rgba.astype(np.uint8), (len(mesh.faces), 1))
        )
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    return scene
