"""What the Studio draws, as plain data: one mesh per component (non-terminals green, terminals
yellow, as in the paper), in the hand's frame and shape, so a view can redraw only the components
an update names."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handloom.hand_model import hand_meshes
from handloom.render import GREEN
from handloom.studio_state import StudioState


@dataclass(frozen=True)
class ComponentMesh:
    node: str
    vertices: NDArray[np.float64]  # mm
    faces: NDArray[np.int64]
    colour: tuple[int, int, int]
    terminal: bool


def component_meshes(state: StudioState, only: frozenset[str] | None = None) -> list[ComponentMesh]:
    """The hand's components as meshes (all of them, or the nodes in ``only``)."""
    assembly = state.assembly
    shape = state.shape if state.current.shape is not None else None
    out = []
    for name, mesh, colour in hand_meshes(assembly, shape=shape):
        node = name.split()[0]
        if only is not None and node not in only:
            continue
        terminal = colour != GREEN
        rgb = (round(colour[0] * 255), round(colour[1] * 255), round(colour[2] * 255))
        vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        out.append(ComponentMesh(name, vertices, faces, rgb, terminal))
    return out
