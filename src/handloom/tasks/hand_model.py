"""A hand for trials: its MJCF and its sensor map, from a design file (computed and written
into a folder) or from a build folder (``sim/hand.xml`` and ``sensor_map.json``)."""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from handloom.design_file import SensorsRecord, ShapeRecord, load_design
from handloom.errors import HandloomError
from handloom.grammar.design import Design
from handloom.knit.programs import knit_covers
from handloom.knit.sensor_map import sensor_map
from handloom.make.build import hand_ranges, shaped_parts
from handloom.parts.assembly import assemble
from handloom.parts.box_limits import require_a_motor_box
from handloom.shape.record import shape_from_record
from handloom.sim.export import write_sim
from handloom.sim.from_design import sim_model
from handloom.tasks.scene import HandInfo


class TaskHandError(HandloomError):
    """A design that cannot be run in a task: the message says what it lacks."""


@dataclass(frozen=True)
class HandFiles:
    name: str
    xml: Path
    sensor_map: dict[str, Any]

    @property
    def info(self) -> HandInfo:
        return HandInfo(self.name, self.sensor_map)


def _from_build(folder: Path) -> HandFiles:
    xml, mapping = folder / "sim" / "hand.xml", folder / "sensor_map.json"
    for needed in (xml, mapping):
        if not needed.exists():
            raise TaskHandError(f"{folder}: a build folder needs {needed.relative_to(folder)}")
    return HandFiles(folder.name, xml, json.loads(mapping.read_text(encoding="utf-8")))


def hand_files(design: Path, folder: Path | None = None, cache: Path | None = None) -> HandFiles:
    """The hand of ``design`` (a design file, or a build folder) with its MJCF in ``folder``
    (a fresh temporary folder if None)."""
    design = Path(design)
    if design.is_dir():
        return _from_build(design)
    loaded, record = load_design(design)
    return design_hand(loaded, record.shape, record.sensors, design.stem, str(design), folder,
                       cache)  # fmt: skip


def design_hand(design: Design, shape_record: ShapeRecord | None, sensors: SensorsRecord | None,
                name: str, where: str, folder: Path | None = None, cache: Path | None = None
                ) -> HandFiles:  # fmt: skip
    """The hand of a design held in memory (as the Studio holds it), named ``name``; errors
    name ``where`` it came from."""
    if sensors is None or not sensors.covers:
        raise TaskHandError(f"{where}: the design has no sensors, so no controller can feel")
    if not design.complete:
        raise TaskHandError(
            f"{where}: the design is not complete ({len(design.open_symbols())} open parts): "
            "only a finished hand can be simulated"
        )
    assembly = assemble(design)
    require_a_motor_box(design, where, assembly)  # what `build` refuses, before simulating
    shape = shape_from_record(assembly, shape_record, where) if shape_record else None
    assembly, _, parts = shaped_parts(design, shape)
    covers = knit_covers(assembly, shape, sensors, title=name)
    mapping = sensor_map(assembly, covers, sensors.readout, shape)
    if not mapping["points"]:
        raise TaskHandError(f"{where}: its covers have no sensing points")
    cage = np.asarray(
        shape.points if shape is not None and shape.moved(assembly) else assembly.cage.points,
        dtype=np.float64,
    )
    model = sim_model(assembly, parts, hand_ranges(assembly, parts), cage, mapping, name, cache)
    out = Path(folder) if folder else Path(tempfile.mkdtemp(prefix=f"handloom-task-{name}-"))
    return HandFiles(name, write_sim(model, out / "sim"), mapping)
