"""The paper's sensor covers for its four hands (the paper's Fig. 5: sensors shaded red).

Each cover wraps the left, palmar and right sides and the tip of one finger; the sensing points
are an even grid on the palmar side, where the hand touches the object:

* egg: six (3 × 2) on the inner surface of each of the four fingers;
* wing screw: nine (3 × 3) on the contact face of the fingertip solid;
* water bottle: six on each of the three fingers (the lower two weigh the bottle);
* scissors: six on the thumb.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from handloom.design_file import CoverRecord, SensorsRecord, ShapeRecord
from handloom.grammar.design import Design
from handloom.knit.cover import knit_points
from handloom.knit.programs import cover_mesh
from handloom.knit.sensor_selection import grid_selection
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record

WRAP: Final = ("left", "palmar", "right", "tip")


@dataclass(frozen=True)
class PaperCover:
    name: str
    start: str
    grid: tuple[int, int]
    on: tuple[str, ...] = ()  # the components the grid lies on (all of the cover's if empty)


PAPER_COVERS: Final[dict[str, tuple[PaperCover, ...]]] = {
    "egg": tuple(
        PaperCover(f"finger{i + 1}", start, (3, 2))
        for i, start in enumerate(("j7", "j10", "j14", "j17"))
    ),
    "wing_screw": (PaperCover("finger", "s2", (3, 3), on=("s4",)),),
    "water_bottle": (
        PaperCover("upper", "s8", (3, 2)),
        PaperCover("lower-left", "j12", (3, 2)),
        PaperCover("lower-right", "j18", (3, 2)),
    ),
    "scissors": (PaperCover("thumb", "j6", (3, 2)),),
}


def paper_sensors_record(name: str, design: Design, shape: ShapeRecord | None) -> SensorsRecord:
    assembly = assemble(design)
    points = knit_points(assembly, shape_from_record(assembly, shape, name))
    covers = []
    for paper in PAPER_COVERS[name]:
        record = CoverRecord(name=paper.name, start=paper.start, sides=WRAP)
        mesh = cover_mesh(assembly, points, record)
        chosen = grid_selection(mesh, *paper.grid, side="palmar", on=paper.on)
        covers.append(record.model_copy(update={"sensing": tuple(chosen)}))
    return SensorsRecord(covers=tuple(covers))
