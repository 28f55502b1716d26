"""The hands the simulation tests run on, each computed and exported once per test process:
the four paper hands (shaped, with their covers) and two random complete designs."""

from __future__ import annotations

import functools
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from handloom.design_file import SensorsRecord, load_design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.knit.programs import knit_covers
from handloom.knit.sensor_map import sensor_map
from handloom.make.build import shaped_parts
from handloom.parts.assembly import Assembly
from handloom.parts.fitting_steps import collision_of
from handloom.parts.joint_ranges import free_ranges
from handloom.parts.print_parts import PartsResult
from handloom.shape.record import shape_from_record
from handloom.sim.export import write_sim
from handloom.sim.from_design import sim_model
from handloom.sim.model import SimModel

ROOT = Path(__file__).resolve().parent.parent
PAPER = ("egg", "wing_screw", "water_bottle", "scissors")
RANDOM_SEEDS = (3, 11)
HANDS = (*PAPER, *(f"random-{s}" for s in RANDOM_SEEDS))
OUT = Path(tempfile.mkdtemp(prefix="handloom-sim-tests-"))


@dataclass(frozen=True)
class ExportedHand:
    name: str
    assembly: Assembly
    parts: PartsResult
    ranges: dict[str, tuple[float, float]]
    mapping: dict[str, Any] | None
    model: SimModel
    xml: Path

    @property
    def urdf(self) -> Path:
        return self.xml.with_name("hand.urdf")


def design_of(name: str) -> tuple[Any, Any, SensorsRecord | None]:
    if name.startswith("random-"):
        seed = int(name.removeprefix("random-"))
        design = random_design(
            reference_grammar(),
            seed,
            size=14,
            veto=collision_of,
        )
        return design, None, None
    design, record = load_design(ROOT / "examples" / f"{name}.json")
    from handloom.parts.assembly import assemble

    shape = shape_from_record(assemble(design), record.shape, name) if record.shape else None
    return design, shape, record.sensors


@functools.cache
def exported(name: str) -> ExportedHand:
    design, shape, sensors = design_of(name)
    assembly, _, parts = shaped_parts(design, shape)
    ranges = free_ranges(assembly, parts)
    covers = knit_covers(assembly, shape, sensors, title=name)
    mapping = sensor_map(assembly, covers, sensors.readout, shape) if covers and sensors else None
    points = shape.points if shape is not None and shape.moved(assembly) else assembly.cage.points
    model = sim_model(assembly, parts, ranges, np.asarray(points), mapping, title=name)
    xml = write_sim(model, OUT / name)
    return ExportedHand(name, assembly, parts, ranges, mapping, model, xml)
