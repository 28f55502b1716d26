"""Where a cover's points lie on the printed hand.

A cover is laid out on the knitting mesh: coarse cuboid cells around each component, which stand
off a rounded fingertip or a joint's clevis by millimetres. Pulled on, the knitted fabric lies on
the printed part. So a point of the cover is found on the hand as the printed parts are: at rest,
its place on the rest knitting mesh is taken to the nearest point of its component's printed
surface, and that point goes through the cage map, bound to the part's own cells, exactly as the
part's vertices do (``shape.deformed_parts``). Its normal is the printed surface's, carried by
the same map. A sensing point is where the two knitted layers cross: one layer's thickness out
from the surface.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.discrete import first_least
from handloom.knit.cover import Array, Pattern, pattern_points_to_hand
from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import print_parts
from handloom.shape.cage_map import bind
from handloom.shape.control_points import Shape

# One knitted layer's thickness: our estimate for single jersey at 15 gauge (about two yarn
# diameters of a 2/48 Nm acrylic); not measured. The sensing layers cross one layer out.
LAYER_THICKNESS: Final = 0.8  # mm
_TANGENT_STEP: Final = 0.01  # mm, to carry a normal through the cage map


class PrintedSurface:
    """The printed parts at rest and the shape that moves them."""

    def __init__(self, assembly: Assembly, shape: Shape | None = None) -> None:
        self.assembly = assembly
        self.shape = shape
        self.parts = [(set(p.nodes), p.mesh()) for p in print_parts(assembly).parts]

    def _cells(self, nodes: set[str]) -> NDArray[np.int64]:
        cage = self.assembly.cage
        names = {n.lower() for n in nodes}
        chosen = [c for nid, c in cage.cells if self.assembly.placed[nid].name.lower() in names]
        return np.array(chosen, dtype=np.int64)

    def place(self, node: str, rest_points: Array, outward: Array) -> tuple[Array, Array]:
        """The points of ``node``'s cover at ``rest_points`` (on the rest knitting mesh) on its
        printed surface in the shape, and the surface's normals there, turned to ``outward``
        (the knitting mesh's normals in the shape)."""
        holding = [(nodes, mesh) for nodes, mesh in self.parts if node in nodes]
        if not holding:
            raise ValueError(f"no printed part holds {node}")
        found = [
            trimesh.proximity.closest_point(mesh, rest_points)  # type: ignore[no-untyped-call]
            for _, mesh in holding
        ]
        # a point as near two parts (where they meet) goes to the first, whatever the last bit
        part_of = first_least(
            np.column_stack([distance for _, distance, _ in found]),
            lambda row: f"cover point {rest_points[row].tolist()} of {node}: its printed part",
        )
        rows = np.arange(len(rest_points))
        on_rest = np.stack([closest for closest, _, _ in found], axis=1)[rows, part_of]
        rest_normals = np.stack(
            [
                mesh.face_normals[triangle]
                for (_, mesh), (_, _, triangle) in zip(holding, found, strict=True)
            ],
            axis=1,
        )[rows, part_of]
        positions, normals = on_rest.copy(), rest_normals.copy()
        if self.shape is not None:
            for i, (nodes, _) in enumerate(holding):
                mine = np.flatnonzero(part_of == i)
                if len(mine):
                    positions[mine], normals[mine] = self._carry(
                        nodes, on_rest[mine], rest_normals[mine]
                    )
        flip = np.einsum("ij,ij->i", normals, outward) < 0
        normals[flip] *= -1
        return positions, normals

    def _carry(self, nodes: set[str], points: Array, normals: Array) -> tuple[Array, Array]:
        """Rest surface points and normals through the cage map of the part with ``nodes``."""
        assert self.shape is not None
        # two tangents of the surface at each point, moved with it, give the moved normal
        helper = np.where(np.abs(normals[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        first = np.cross(normals, helper)
        first /= np.linalg.norm(first, axis=1, keepdims=True)
        second = np.cross(normals, first)
        stacked = np.vstack(
            [points, points + _TANGENT_STEP * first, points + _TANGENT_STEP * second]
        )
        cage_map = bind(stacked, self.assembly.cage.points, self._cells(nodes))
        moved = cage_map.apply(self.shape.points).reshape(3, len(points), 3)
        normal = np.cross(moved[1] - moved[0], moved[2] - moved[0])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return moved[0], normal

    def cover_points(
        self, pattern: Pattern, flat: Array, layers: float = 1.0
    ) -> tuple[Array, Array]:
        """Flat pattern points (n, 2) on the printed hand, ``layers`` knitted layers out from its
        surface, with outward normals."""
        patch_of, _, outward = pattern_points_to_hand(pattern, flat)
        _, rest, _ = pattern_points_to_hand(pattern, flat, self.assembly.knit.points)
        positions, normals = np.zeros_like(rest), np.zeros_like(rest)
        nodes = np.array([pattern.patches[int(i)].node for i in patch_of])
        for node in set(nodes.tolist()):
            mine = np.flatnonzero(nodes == node)
            positions[mine], normals[mine] = self.place(node, rest[mine], outward[mine])
        return positions + layers * LAYER_THICKNESS * normals, normals
