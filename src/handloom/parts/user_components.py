"""A user's own component: a print mesh (STL/OBJ) and a small spec file (TOML) beside it.

The spec says how long the component's cage is (or gives its 8 vertices), which meshes are its
pieces and, for a joint, its axis and range. Finger components only: they mate through the
standard finger section, so the cage's end faces must be that section. Everything is checked
on load, and each error names the file and what is wrong.
"""

from __future__ import annotations

import tomllib
from functools import cache
from pathlib import Path
from typing import Literal

import manifold3d
import numpy as np
import trimesh
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, ValidationError

from handloom.errors import HandloomError
from handloom.files import read_text
from handloom.grammar.rules import ComponentSpec
from handloom.parts.cage import CELL_FACES, box_cell, inside_cell
from handloom.parts.component_geometry import CAGE_HALF, HALF, cut_channels, lane_route
from handloom.parts.component_model import Channel, ComponentModel, Kinematics, Piece, Port
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import frame

Vector = tuple[float, float, float]
CONTAINMENT_TOLERANCE = 0.01  # mm


class ComponentSpecError(HandloomError):
    """A user component's spec or mesh is wrong: the message names the file and the problem."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class CageSpec(_Strict):
    length: float | None = None  # a standard finger cage this long along +y
    vertices: tuple[Vector, ...] | None = None  # or the 8 corners, in cell order


class PieceSpec(_Strict):
    label: Literal["body", "proximal", "pin", "distal"]
    mesh: str


class JointSpec(_Strict):
    origin: Vector
    axis: Vector
    range: tuple[float, float]


class UserComponentSpec(_Strict):
    schema_version: Literal[1] = 1
    mesh: str | None = None  # the whole print mesh as one piece, or list pieces
    pieces: tuple[PieceSpec, ...] = ()
    cage: CageSpec
    knit_half_width: float = HALF
    joint: JointSpec | None = None


def load_user_component(
    path: Path, component: str, grammar_spec: ComponentSpec, locked: bool = False
) -> ComponentModel:
    if not path.is_file():
        raise ComponentSpecError(
            f"{path}: the component spec of '{component}' is missing (the grammar's model = ...)"
        )
    if locked:
        raise ComponentSpecError(
            f"{path}: '{component}' is a joint from your own meshes, which has no locked form; "
            "unlock it (handloom lock DESIGN NODE --unlock)"
        )
    return _load(path.resolve(), component, grammar_spec, path.stat().st_mtime_ns)


@cache
def _load(path: Path, component: str, grammar_spec: ComponentSpec, _mtime: int) -> ComponentModel:
    where = str(path)
    text = read_text(path, "component spec", ComponentSpecError)
    try:
        spec = UserComponentSpec.model_validate(tomllib.loads(text))
    except tomllib.TOMLDecodeError as error:
        raise ComponentSpecError(f"{where}: not valid TOML: {error}") from error
    except ValidationError as error:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in error.errors()
        )
        raise ComponentSpecError(f"{where}: {problems}") from None
    if grammar_spec.layer != "finger":
        raise ComponentSpecError(f"{where}: only finger components can come from a mesh so far")
    cage = _cage(spec, where)
    length = float(cage[:, 1].max())
    pieces = _pieces(spec, path.parent, where)
    corners = cage
    for label, mesh in pieces:
        outside = ~inside_cell(corners, mesh.vertices, CONTAINMENT_TOLERANCE)
        if outside.any():
            worst = mesh.vertices[outside][np.argmax(np.abs(mesh.vertices[outside]).max(axis=1))]
            raise ComponentSpecError(
                f"{where}: piece '{label}': {int(outside.sum())} of {len(mesh.vertices)} mesh "
                f"vertices lie outside the cage, e.g. {np.round(worst, 3).tolist()}: the cage "
                "must enclose the whole mesh (mesh units are mm, the proximal face on y = 0)"
            )
    has_distal = any(p.name == "distal" for p in grammar_spec.ports)
    lowest = min(float(mesh.vertices[:, 1].min()) for _, mesh in pieces)
    highest = max(float(mesh.vertices[:, 1].max()) for _, mesh in pieces)
    if lowest > 0.1:
        raise ComponentSpecError(
            f"{where}: the mesh starts at y = {lowest:.2f} mm: it must reach the cage's proximal "
            "face (y = 0) to join the part before it"
        )
    if has_distal and highest < length - 0.1:
        raise ComponentSpecError(
            f"{where}: the mesh ends at y = {highest:.2f} mm but the cage at {length:.2f} mm: it "
            "must reach the distal face to join the part after it"
        )
    wants_joint = grammar_spec.joint is not None
    labels = [label for label, _ in pieces]
    if wants_joint != (spec.joint is not None):
        raise ComponentSpecError(
            f"{where}: the grammar says component '{component}' "
            + (
                "is a joint: give [joint] and proximal, pin, distal pieces"
                if wants_joint
                else "is no joint: remove [joint]"
            )
        )
    if wants_joint and sorted(labels) != ["distal", "pin", "proximal"]:
        raise ComponentSpecError(
            f"{where}: a joint's pieces are proximal, pin and distal; found {labels}"
        )
    if not wants_joint and labels != ["body"]:
        raise ComponentSpecError(f"{where}: a component that is no joint has one piece, 'body'")
    cells = np.arange(8)[None, :]
    knit = box_cell(
        (-spec.knit_half_width, 0.0, -spec.knit_half_width),
        (spec.knit_half_width, length, spec.knit_half_width),
    )
    if not np.isclose(spec.knit_half_width, HALF):
        raise ComponentSpecError(
            f"{where}: knit_half_width must be {HALF:g} (the finger's knitting section) so the "
            "cover has no step where this component meets the next"
        )
    face = {"proximal": (0, "-y", (0.0, -1.0, 0.0)), "distal": (length, "+y", (0.0, 1.0, 0.0))}
    ports = {}
    for name in ("proximal", "distal") if has_distal else ("proximal",):
        y, side, normal = face[name]
        a, b, c, d = (int(i) for i in cells[0][list(CELL_FACES[side])])
        ports[name] = Port(
            frame(np.array([0.0, y, 0.0]), np.array(normal), np.array([0.0, 0.0, 1.0])),
            (a, b, c, d),
            (a, b, c, d),
        )
    solids_by_label = {label: _to_manifold(mesh) for label, mesh in pieces}

    def build(channels: tuple[Channel, ...]) -> list[Piece]:
        return [
            Piece(label, solid if label == "pin" else cut_channels(solid, channels))  # type: ignore[arg-type]
            for label, solid in solids_by_label.items()
        ]

    kinematics = None
    if spec.joint is not None:
        axis = np.array(spec.joint.axis, dtype=float)
        if np.linalg.norm(axis) < 1e-9:
            raise ComponentSpecError(f"{where}: joint.axis must not be zero")
        low, high = spec.joint.range
        if not -180.0 <= low < high <= 180.0:
            raise ComponentSpecError(
                f"{where}: joint.range must be [low, high] degrees, low < high, within ±180; "
                f"found [{low:g}, {high:g}]"
            )
        kinematics = Kinematics(
            "pin flexion",
            np.array(spec.joint.origin, dtype=float),
            axis / np.linalg.norm(axis),
            spec.joint.range,
        )
    return ComponentModel(
        component=component,
        cage_vertices=cage,
        cage_cells=cells,
        knit_vertices=knit,
        knit_cells=cells,
        ports=ports,
        build_pieces=build,
        route=lane_route(
            length, anchor_at=length - DIMENSIONS.anchor_depth if wants_joint else None
        ),
        kinematics=kinematics,
    )


def _cage(spec: UserComponentSpec, where: str) -> NDArray[np.float64]:
    if (spec.cage.length is None) == (spec.cage.vertices is None):
        raise ComponentSpecError(f"{where}: cage: give either length or vertices")
    if spec.cage.length is not None:
        if spec.cage.length <= 0:
            raise ComponentSpecError(f"{where}: cage.length must be positive")
        return box_cell((-CAGE_HALF, 0.0, -CAGE_HALF), (CAGE_HALF, spec.cage.length, CAGE_HALF))
    vertices = np.array(spec.cage.vertices, dtype=float)
    if vertices.shape != (8, 3):
        raise ComponentSpecError(
            f"{where}: cage.vertices must be 8 points [x, y, z], found {len(vertices)}"
        )
    standard = box_cell((-CAGE_HALF, 0.0, -CAGE_HALF), (CAGE_HALF, 1.0, CAGE_HALF))
    proximal = vertices[list(CELL_FACES["-y"])]
    expected = standard[list(CELL_FACES["-y"])]
    if not np.allclose(proximal, expected, atol=1e-6):
        raise ComponentSpecError(
            f"{where}: cage.vertices: the proximal face (vertices 0, 1, 4, 5) must be the finger "
            f"section {expected.round(3).tolist()} to mate with the part before it; found "
            f"{proximal.round(3).tolist()}"
        )
    distal = vertices[list(CELL_FACES["+y"])]
    length = distal[:, 1].mean()
    if not np.allclose(distal, expected + np.array([0.0, length, 0.0]), atol=1e-6):
        raise ComponentSpecError(
            f"{where}: cage.vertices: the distal face (vertices 2, 3, 6, 7) must be the finger "
            "section moved along +y, so the next part mates with it"
        )
    return vertices


def _pieces(spec: UserComponentSpec, folder: Path, where: str) -> list[tuple[str, trimesh.Trimesh]]:
    listed = list(spec.pieces)
    if spec.mesh is not None:
        listed.insert(0, PieceSpec(label="body", mesh=spec.mesh))
    if not listed:
        raise ComponentSpecError(f'{where}: give mesh = "file.stl" or [[pieces]]')
    out: list[tuple[str, trimesh.Trimesh]] = []
    for piece in listed:
        file = folder / piece.mesh
        if not file.is_file():
            raise ComponentSpecError(f"{where}: piece '{piece.label}': mesh file {file} not found")
        try:
            mesh = trimesh.load_mesh(file, force="mesh")
        except Exception as error:  # trimesh raises many kinds for a bad file
            raise ComponentSpecError(
                f"{where}: piece '{piece.label}': cannot read {file.name}: {error}"
            ) from error
        if len(mesh.faces) == 0:
            raise ComponentSpecError(
                f"{where}: piece '{piece.label}': {file.name} has no triangles (not a mesh file?)"
            )
        if not mesh.is_watertight:
            open_edges = int(len(mesh.edges_unique) * 2 - len(mesh.edges)) if len(mesh.edges) else 0
            raise ComponentSpecError(
                f"{where}: piece '{piece.label}': {file.name} is not watertight ({open_edges} open "
                "edges): a printed part must be a closed surface"
            )
        if not mesh.is_winding_consistent or mesh.volume <= 0:
            raise ComponentSpecError(
                f"{where}: piece '{piece.label}': {file.name} is inside out or inconsistently wound"
            )
        out.append((piece.label, mesh))
    return out


def _to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    data = manifold3d.Mesh(
        vert_properties=np.asarray(mesh.vertices, dtype=np.float32),
        tri_verts=np.asarray(mesh.faces, dtype=np.uint32),
    )
    return manifold3d.Manifold(data)
