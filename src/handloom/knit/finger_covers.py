"""A sensor cover on every finger of a design, as a designer makes them with ``handloom sensors``.

Each fingertip gets one cover, the paper's way (its Fig. 5 and ``paper/sensors.py``): from the
finger's first part after its knuckle (or after a fork, whose branches each get their own) down
to the tip, wrapping the left, palmar and right sides and the tip, at the cover's default gauge,
with an even grid of sensing points on the palmar side. A finger that is its tip alone starts on
its knuckle instead, so the cover is more than a cap. If a start cannot be knitted, the next part
down is tried; if the grid does not fit a finger (too few courses or stitches) or the read-out
(too few channels for all covers), every cover gets the next smaller grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from handloom.design_file import CoverRecord, ReadoutRecord, SensorsRecord
from handloom.knit.cover import CoverError, Side, knit_points
from handloom.knit.programs import cover_mesh
from handloom.knit.sensor_edits import checked
from handloom.knit.sensor_selection import grid_selection
from handloom.knit.stitch_mesh import StitchMesh
from handloom.parts.assembly import Assembly
from handloom.shape.control_points import Shape

WRAP: Final[tuple[Side, ...]] = ("left", "palmar", "right", "tip")
DEFAULT_GRID = (3, 2)  # the paper's grid on each finger of the egg and bottle hands


@dataclass(frozen=True)
class _Finger:
    name: str
    tip: str
    starts: tuple[str, ...]  # where its cover may start, the preferred first


def _single(assembly: Assembly, node_id: int) -> bool:
    """A part a finger cover can run through: a finger part with one knitting cell, no fork."""
    placed = assembly.placed[node_id]
    return (
        not placed.model.hollow
        and len(placed.model.knit_cells) == 1
        and len(assembly.design.children.get(node_id, {})) <= 1
    )


def _fingers(assembly: Assembly) -> list[_Finger]:
    design = assembly.design
    tips = sorted(design.fingertips(), key=lambda n: n.id)
    fingers = []
    for number, tip in enumerate(tips, start=1):
        chain = [tip]  # tip first, up toward the palm while the finger runs on unbranched
        while True:
            parent_id = design.nodes[chain[-1].id].parent
            if parent_id is None:
                break
            parent = design.nodes[parent_id]
            if design.is_palm_part(parent) or not _single(assembly, parent.id):
                break
            chain.append(parent)
        starts = [n.name for n in reversed(chain)]
        knuckle = design.nodes[chain[-1].id].parent
        if len(chain) == 1 and knuckle is not None:
            above = design.nodes[knuckle]
            if _single(assembly, above.id):  # a knuckle part that is not a palm cell
                starts.insert(0, above.name)
        fingers.append(_Finger(f"finger{number}", tip.name, tuple(starts)))
    return fingers


def _smaller(grid: tuple[int, int]) -> tuple[int, int] | None:
    rows, columns = grid
    if rows == columns == 1:
        return None
    return (rows - 1, columns) if rows >= columns else (rows, columns - 1)


def _meshes(
    assembly: Assembly, shape: Shape | None, fingers: list[_Finger], gauge: tuple[float, float]
) -> list[tuple[CoverRecord, StitchMesh]]:
    points = knit_points(assembly, shape)
    made = []
    for finger in fingers:
        reasons = []
        for start in finger.starts:
            record = CoverRecord(
                name=finger.name, start=start, end=finger.tip, sides=WRAP, gauge=gauge
            )
            try:
                made.append((record, cover_mesh(assembly, points, record)))
                break
            except CoverError as error:
                reasons.append(str(error))
        else:
            raise CoverError(f"{finger.name} (tip {finger.tip}) cannot be covered: {reasons[-1]}")
    return made


def cover_every_finger(
    assembly: Assembly,
    shape: Shape | None = None,
    grid: tuple[int, int] = DEFAULT_GRID,
    readout: ReadoutRecord | None = None,
    gauge: tuple[float, float] = (55.0, 80.0),
) -> SensorsRecord:
    """A sensor section with a cover on every finger of ``assembly`` (named finger1, finger2, …
    by fingertip) and a ``grid`` (rows × columns, or the largest smaller one that fits every
    finger and the read-out) of palmar sensing points each; checked as a build makes it."""
    readout = readout or ReadoutRecord(rows=32, columns=32)
    fingers = _fingers(assembly)
    if not fingers:
        raise CoverError("the design has no fingertips, so there is no finger to cover")
    meshes = _meshes(assembly, shape, fingers, gauge)
    size: tuple[int, int] | None = grid
    last = ""
    while size is not None:
        try:
            covers = tuple(
                record.model_copy(update={"sensing": tuple(grid_selection(mesh, *size))})
                for record, mesh in meshes
            )
            sensors = SensorsRecord(readout=readout, covers=covers)
            checked(assembly, shape, sensors)
            return sensors
        except CoverError as error:
            last = str(error)
        size = _smaller(size)
    raise CoverError(f"no grid of sensing points fits every finger: {last}")
