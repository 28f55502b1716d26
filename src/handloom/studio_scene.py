"""What the Studio draws, as plain data: one mesh per component piece (non-terminals green,
terminals yellow, as in the paper), in the hand's frame and shape, so a view can redraw only the
components an update names.

Each piece's rest mesh is refined and bound to its component's cage once, and kept while the
component is the same kind in the same place: redrawing after a shape edit is then one sparse
product per piece, and after a rule only the new or changed components are built.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.cage_map import CageMap, bind
from handloom.print_parts import _place, to_trimesh
from handloom.render import GREEN, GREY, YELLOW
from handloom.studio_state import StudioState

REFINE = 3.0  # mm: edges short enough that the cage map bends them smoothly


@dataclass(frozen=True)
class ComponentMesh:
    node: str  # "j7 body", "j7 pin", …
    vertices: NDArray[np.float64]  # mm
    faces: NDArray[np.int64]
    colour: tuple[int, int, int]
    terminal: bool


@dataclass
class SceneCache:
    """Rest meshes and their cage bindings, by what makes them (component, placement, cage)."""

    bound: dict[tuple[object, ...], tuple[NDArray[np.int64], CageMap]] = field(default_factory=dict)

    def meshes(self, state: StudioState, only: frozenset[str] | None = None) -> list[ComponentMesh]:
        assembly = state.assembly
        points = state.shape.points
        out = []
        keep: set[tuple[object, ...]] = set()
        for node_id, placed in assembly.placed.items():
            if only is not None and placed.name not in only:
                continue
            index = assembly.cage.index[node_id]
            # bound to the component's own control points, whose order stays put when other
            # components come and go (the hand's numbering does not)
            local = {int(g): i for i, g in enumerate(index)}
            cells = np.array(
                [[local[int(g)] for g in c] for n, c in assembly.cage.cells if n == node_id],
                dtype=np.int64,
            )
            rest = assembly.cage.points[index]
            model = placed.model
            for piece in model.pieces(()):
                key = (placed.name, piece.label, id(model), placed.placement.tobytes(),
                       assembly.cage.points[index].tobytes())  # fmt: skip
                keep.add(key)
                if key not in self.bound:
                    mesh = to_trimesh(_place(piece.solid, placed.placement))
                    fine = mesh.subdivide_to_size(REFINE)
                    assert isinstance(fine, trimesh.Trimesh)
                    cage_map = bind(np.asarray(fine.vertices), rest, cells)
                    self.bound[key] = (np.asarray(fine.faces), cage_map)
                faces, cage_map = self.bound[key]
                colour = GREY if piece.label == "pin" else (YELLOW if placed.terminal else GREEN)
                rgb = (round(colour[0] * 255), round(colour[1] * 255), round(colour[2] * 255))
                vertices = cage_map.apply(points[index])
                name = f"{placed.name} {piece.label}"
                out.append(ComponentMesh(name, vertices, faces, rgb, placed.terminal))
        if only is None:  # forget what the design no longer has
            self.bound = {k: v for k, v in self.bound.items() if k in keep}
        return out
