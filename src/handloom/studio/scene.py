"""What the Studio draws, as plain data: one mesh per component piece (non-terminals green,
terminals yellow, as in the paper), in the hand's frame and shape, each with a version that
changes exactly when its mesh does, so a view sends only what changed.

Each component's rest pieces are refined and bound to its cage once, and kept while the
component is the same kind in the same place: redrawing after a shape edit is then one sparse
product per piece, and after a rule only the new or changed components are built.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field

import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.make.render import GREEN, GREY, YELLOW
from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import _place, to_trimesh
from handloom.shape.cage_map import CageMap, bind

SCALE = 0.001  # the hand is in mm; viser's camera is set for metres
REFINE = 5.0  # mm: edges short enough that the cage map bends them smoothly, few enough
# (about 85,000 triangles for a paper hand) that a browser without a GPU keeps up


@dataclass(frozen=True)
class ComponentMesh:
    node: str  # "j7 body", "j7 pin", …
    faces: NDArray[np.int64]
    colour: tuple[int, int, int]
    version: Hashable  # equal versions, equal meshes
    cage_map: CageMap
    cage_points: NDArray[np.float64]  # the component's control points now

    @property
    def vertices(self) -> NDArray[np.float64]:  # mm; computed only for a mesh that is sent
        return np.asarray(self.cage_map.apply(self.cage_points), dtype=np.float64)


def _rgb(colour: tuple[float, float, float]) -> tuple[int, int, int]:
    return (round(colour[0] * 255), round(colour[1] * 255), round(colour[2] * 255))


@dataclass
class SceneCache:
    """Each component's pieces, bound to its cage, by what makes them (name, model, placement,
    rest cage): (piece label, faces, cage map) for each piece."""

    bound: dict[tuple[object, ...], list[tuple[str, NDArray[np.int64], CageMap]]] = field(
        default_factory=dict
    )

    def meshes(
        self,
        assembly: Assembly,
        points: NDArray[np.float64],
        only: frozenset[str] | None = None,
        forget: bool = True,
    ) -> list[ComponentMesh]:
        """The pieces of every component (or of the nodes named in ``only``) in the shape
        ``points`` (the hand's control points). Drawing all of them forgets the bindings of
        components the hand no longer has, unless ``forget`` is false (a preview)."""
        out = []
        keep: set[tuple[object, ...]] = set()
        for node_id, placed in assembly.placed.items():
            if only is not None and placed.name not in only:
                continue
            index = assembly.cage.index[node_id]
            key = (placed.name, id(placed.model), placed.placement.tobytes(),
                   assembly.cage.points[index].tobytes())  # fmt: skip
            keep.add(key)
            if key not in self.bound:
                self.bound[key] = self._bind(assembly, node_id)
            now = points[index]
            version = (key, placed.terminal, now.tobytes())
            colour = _rgb(YELLOW if placed.terminal else GREEN)
            for label, faces, cage_map in self.bound[key]:
                out.append(ComponentMesh(
                    f"{placed.name} {label}", faces, _rgb(GREY) if label == "pin" else colour,
                    (version, label), cage_map, now,
                ))  # fmt: skip
        if only is None and forget:  # forget what the design no longer has
            self.bound = {k: v for k, v in self.bound.items() if k in keep}
        return out

    @staticmethod
    def _bind(assembly: Assembly, node_id: int) -> list[tuple[str, NDArray[np.int64], CageMap]]:
        placed = assembly.placed[node_id]
        index = assembly.cage.index[node_id]
        # bound to the component's own control points, whose order stays put when other
        # components come and go (the hand's numbering does not)
        local = {int(g): i for i, g in enumerate(index)}
        cells = np.array(
            [[local[int(g)] for g in c] for n, c in assembly.cage.cells if n == node_id],
            dtype=np.int64,
        )
        rest = assembly.cage.points[index]
        out: list[tuple[str, NDArray[np.int64], CageMap]] = []
        for piece in placed.model.pieces(()):
            fine = to_trimesh(_place(piece.solid, placed.placement)).subdivide_to_size(REFINE)
            assert isinstance(fine, trimesh.Trimesh)
            out.append(
                (piece.label, np.asarray(fine.faces), bind(np.asarray(fine.vertices), rest, cells))
            )
        return out
