"""Rest parts → deformed parts: every printed part, pin and cable path through the cage map.

A part's mesh is first refined (no edge longer than ``REFINE`` mm) so the curved trilinear map
is followed, then each vertex is bound to the cage cell that holds it among the part's own
components' cells and moved by the shape's control points.
"""

from __future__ import annotations

from dataclasses import replace

import manifold3d
import numpy as np
import trimesh

from handloom.parts.assembly import Assembly, KinematicJoint
from handloom.parts.cables import Cable, Routing
from handloom.parts.print_parts import PartsResult, PrintPart, StockPin, to_trimesh
from handloom.shape.cage_map import bind
from handloom.shape.control_points import Shape

REFINE = 3.0  # mm


def _cells_of(assembly: Assembly, names: tuple[str, ...] | None) -> np.ndarray:
    wanted = None if names is None else set(names)
    return np.array(
        [
            cell
            for node_id, cell in assembly.cage.cells
            if wanted is None or assembly.placed[node_id].name in wanted
        ],
        dtype=np.int64,
    )


def deform_solid(
    solid: manifold3d.Manifold, assembly: Assembly, shape: Shape, names: tuple[str, ...]
) -> tuple[manifold3d.Manifold, trimesh.Trimesh]:
    """The solid (for overlap volumes) and the exact mapped mesh (for everything else)."""
    mesh = to_trimesh(solid.refine_to_length(REFINE))
    cage_map = bind(np.asarray(mesh.vertices), assembly.cage.points, _cells_of(assembly, names))
    moved = trimesh.Trimesh(cage_map.apply(shape.points), mesh.faces, process=False)
    data = manifold3d.Mesh(
        vert_properties=np.asarray(moved.vertices, dtype=np.float32),
        tri_verts=np.asarray(moved.faces, dtype=np.uint32),
    )
    return manifold3d.Manifold(data), moved


def deform_parts(
    assembly: Assembly, parts: PartsResult, shape: Shape
) -> tuple[PartsResult, tuple[KinematicJoint, ...]]:
    """The parts, pins and cables of ``parts`` under ``shape``, and the joints' new axes."""
    deformed = []
    for p in parts.parts:
        solid, surface = deform_solid(p.solid, assembly, shape, p.nodes)
        deformed.append(PrintPart(p.name, solid, p.nodes, surface))
    pins = tuple(
        StockPin(
            q.joint, deform_solid(q.solid, assembly, shape, (q.joint,))[0], q.length, q.diameter
        )
        for q in parts.pins
    )
    all_cells = _cells_of(assembly, None)
    cables = []
    for cable in parts.routing.cables:
        cage_map = bind(cable.path, assembly.cage.points, all_cells)
        cables.append(Cable(cable.joint, cable.side, cage_map.apply(shape.points), cable.nodes))
    routing = Routing(tuple(cables), parts.routing.channels, parts.routing.bushings)
    joints = []
    for joint in assembly.joints:
        ends = np.array([joint.origin, joint.origin + joint.axis])
        cage_map = bind(
            ends,
            assembly.cage.points,
            _cells_of(assembly, (joint.node,)),
        )
        origin, tip = cage_map.apply(shape.points)
        joints.append(
            replace(joint, origin=origin, axis=(tip - origin) / np.linalg.norm(tip - origin))
        )
    return PartsResult(tuple(deformed), pins, routing), tuple(joints)
