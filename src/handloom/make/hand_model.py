"""A viewable 3D model of any design, partial or complete: non-terminals green, terminals yellow
(as in the paper), stock pins grey."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from handloom.make.render import GREEN, GREY, YELLOW, Colour
from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import PartsResult, placed_pieces, to_trimesh
from handloom.parts.solids import Solid
from handloom.shape.control_points import Shape


def hand_meshes(
    assembly: Assembly,
    parts: PartsResult | None = None,
    shape: Shape | None = None,
    stock: Sequence[Solid] = (),
) -> list[tuple[str, trimesh.Trimesh, Colour]]:
    """Named, coloured meshes: the printed parts and pins if given, else every component (in
    ``shape``, if given: each piece through the cage map of its own component); ``stock`` adds
    more stock parts in grey (the pins that join a split part's pieces)."""
    if parts is not None:
        named = [(p.name, p.mesh(), YELLOW) for p in parts.parts]
        named += [(f"pin {q.joint}", to_trimesh(q.solid), GREY) for q in parts.pins]
        named += [(f"joining pin {i}", to_trimesh(q), GREY) for i, q in enumerate(stock, 1)]
        return named
    out = []
    pieces = placed_pieces(assembly)
    for (node_id, label), solid in pieces.items():
        placed = assembly.placed[node_id]
        colour = GREY if label == "pin" else (YELLOW if placed.terminal else GREEN)
        mesh = to_trimesh(solid)
        if shape is not None and shape.moved(assembly):
            mesh = _through_cage(assembly, shape, node_id, mesh)
        out.append((f"{placed.name} {label}", mesh, colour))
    return out


def _through_cage(
    assembly: Assembly, shape: Shape, node_id: int, mesh: trimesh.Trimesh
) -> trimesh.Trimesh:
    from handloom.shape.cage_map import bind

    cells = np.array([cell for n, cell in assembly.cage.cells if n == node_id], dtype=np.int64)
    fine = mesh.subdivide_to_size(3.0)
    assert isinstance(fine, trimesh.Trimesh)
    cage_map = bind(np.asarray(fine.vertices), assembly.cage.points, cells)
    return trimesh.Trimesh(cage_map.apply(shape.points), fine.faces, process=False)


def hand_scene(
    assembly: Assembly,
    parts: PartsResult | None = None,
    *,
    cage: bool = False,
    knit: bool = False,
    shape: Shape | None = None,
    stock: Sequence[Solid] = (),
    extra: Sequence[tuple[str, trimesh.Trimesh, Colour]] = (),
) -> trimesh.Scene:
    """The hand as a scene; with ``cage`` and ``knit``, also its cage (translucent blue) and its
    knitting mesh (translucent red); ``extra`` adds more named, coloured meshes (the motor
    box)."""
    scene = trimesh.Scene()
    overlays = []
    if cage:
        overlays.append(("cage", cage_mesh(assembly, shape), (0.25, 0.45, 0.95, 0.25)))
    if knit:
        overlays.append(("knitting mesh", knitting_mesh(assembly, shape), (0.9, 0.3, 0.3, 0.45)))
    for name, mesh, overlay_rgba in overlays:
        colours = np.tile((np.array(overlay_rgba) * 255).astype(np.uint8), (len(mesh.faces), 1))
        mesh.visual = trimesh.visual.ColorVisuals(mesh, face_colors=colours)
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    for name, mesh, colour in [*hand_meshes(assembly, parts, shape, stock), *extra]:
        mesh = mesh.copy()
        rgba = np.array([*colour, 1.0]) * 255
        mesh.visual = trimesh.visual.ColorVisuals(
            mesh, face_colors=np.tile(rgba.astype(np.uint8), (len(mesh.faces), 1))
        )
        scene.add_geometry(mesh, node_name=name, geom_name=name)
    return scene


def _cell_faces(
    cells: list[tuple[int, tuple[int, ...]]], skip: set[frozenset[int]]
) -> list[list[int]]:
    """The faces of hexahedral cells (as triangles), leaving out shared and ``skip`` faces."""
    from handloom.parts.cage import CELL_FACES

    counts: dict[frozenset[int], int] = {}
    quads = []
    for _, cell in cells:
        for face in CELL_FACES.values():
            quad = [cell[i] for i in face]
            key = frozenset(quad)
            counts[key] = counts.get(key, 0) + 1
            quads.append(quad)
    triangles = []
    for quad in quads:
        key = frozenset(quad)
        if counts[key] > 1 or key in skip or len(key) < 3:
            continue
        triangles += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
    return triangles


def cage_mesh(assembly: Assembly, shape: Shape | None = None) -> trimesh.Trimesh:
    """The hand's cage: every cell's faces on the shared control points (inner faces dropped)."""
    faces = _cell_faces(list(assembly.cage.cells), set())
    points = shape.points if shape is not None else assembly.cage.points
    return trimesh.Trimesh(points, faces, process=False)


def knitting_mesh(assembly: Assembly, shape: Shape | None = None) -> trimesh.Trimesh:
    """The coarse knitting surface: the outer faces of every component's knitting cells, with
    mating faces left open so the surface runs on from one component to the next; in ``shape``,
    its vertices go through the cage map like everything else."""
    mating: set[frozenset[int]] = set()
    for node_id, placed in assembly.placed.items():
        for port in placed.model.ports.values():
            mating.add(frozenset(int(assembly.knit.index[node_id][i]) for i in port.knit_face))
    faces = _cell_faces(list(assembly.knit.cells), mating)
    from handloom.knit.cover import knit_points

    return trimesh.Trimesh(knit_points(assembly, shape), faces, process=False)
