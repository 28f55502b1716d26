"""A cover's stitch mesh on the 3D hand: every stitch face mapped back through the pattern,
coloured by kind and with its sensing points marked, as a mesh a viewer shows."""

from __future__ import annotations

from typing import Final

import numpy as np
import trimesh

from handloom.knit.cover import pattern_points_to_hand
from handloom.knit.programs import CoverKnit

LIFT: Final = 0.6  # mm off the knitting mesh, so the cover shows over the parts
RGBA: Final = {
    "knit": (235, 235, 235, 255),
    "increase": (142, 202, 230, 255),
    "decrease": (255, 183, 3, 255),
    "sensing": (208, 0, 0, 255),
    "unasked": (157, 78, 221, 255),
}


def cover_trimesh(knit: CoverKnit) -> trimesh.Trimesh:
    """The stitch faces (fan-triangulated) on the hand, lifted along their normals."""
    corners = np.vstack([s.polygon for s in knit.mesh.stitches])
    _, positions, normals = pattern_points_to_hand(knit.pattern, corners)
    vertices = positions + LIFT * normals
    sensing = {knit.matrix.crossing_stitch(i, j) for i, j in knit.matrix.points}
    faces, colours, owners, start = [], [], [], 0
    for stitch in knit.mesh.stitches:
        count = len(stitch.polygon)
        key = (stitch.course, stitch.needle)
        kind: str = stitch.kind
        if key in sensing:
            kind = "sensing" if key in knit.matrix.asked else "unasked"
        for k in range(1, count - 1):
            faces.append((start, start + k, start + k + 1))
            colours.append(RGBA[kind])
            owners.append(stitch.id)
        start += count
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=False)
    # the pattern's faces wind one way; make them face out of the hand
    if np.mean(np.einsum("ij,ij->i", mesh.face_normals, normals[mesh.faces[:, 0]])) < 0:
        mesh.invert()
    mesh.visual = trimesh.visual.ColorVisuals(mesh, face_colors=np.array(colours, np.uint8))
    mesh.metadata["stitch_of_face"] = np.array(owners, dtype=np.int64)  # for picking stitches
    return mesh
