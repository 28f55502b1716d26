"""What a build computes → a SimModel: the deformed parts, pins and cables, the joints' free
ranges and the sensor map, taken as they are (never a second description of the hand)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from handloom.design_file import SensorsRecord
from handloom.grammar.design import Design
from handloom.knit.programs import CoverKnit, knit_covers
from handloom.knit.sensor_map import sensor_map
from handloom.make.build import hand_ranges, shaped_parts
from handloom.make.package import BuildResult, Progress
from handloom.parts.assembly import Assembly
from handloom.parts.print_parts import PartsResult
from handloom.shape.control_points import Shape
from handloom.sim.cables import tendons_and_motors
from handloom.sim.collision import convex_pieces
from handloom.sim.model import MM, SimModel, hinges, rigid_bodies
from handloom.sim.touch import touch_sites


def sim_model(
    assembly: Assembly,
    parts: PartsResult,
    ranges: dict[str, tuple[float, float]],
    cage_points: np.ndarray,
    mapping: dict[str, Any] | None,
    title: str = "hand",
    cache: Path | None = None,
) -> SimModel:
    """The simulation model of a built hand; ``cage_points`` are the shaped control points
    (the assembly's own when unshaped), ``mapping`` the sensor map (None: no covers)."""
    pieces = convex_pieces(assembly, parts, cage_points, cache)
    hulls = {name: tuple(p * MM for p in ps) for name, ps in pieces.items()}
    bodies = rigid_bodies(assembly, parts, hulls)
    joints, fixed = hinges(assembly, ranges)
    palm = next(b.name for b in bodies if b.parent is None)
    tendons, motors, _ = tendons_and_motors(assembly, parts.routing.cables, joints, palm)
    touches = touch_sites(mapping, bodies) if mapping and mapping["points"] else ()
    readout = (
        (int(mapping["readout"]["rows"]), int(mapping["readout"]["columns"]))
        if mapping
        else (32, 32)
    )
    return SimModel(title, bodies, joints, tendons, motors, touches, readout, fixed)


def _cage_points(assembly: Assembly, shape: Shape | None) -> np.ndarray:
    if shape is not None and shape.moved(assembly):
        return np.asarray(shape.points, dtype=np.float64)
    return np.asarray(assembly.cage.points, dtype=np.float64)


def design_sim_model(
    design: Design,
    shape: Shape | None = None,
    sensors: SensorsRecord | None = None,
    title: str = "hand",
    cache: Path | None = None,
    progress: Progress | None = None,
) -> SimModel:
    """A complete design's simulation model, computing only what the model needs of a build
    (no part checks, no files)."""
    tell = progress or (lambda what, done, total: None)
    assembly, _, parts = shaped_parts(design, shape, tell)
    tell("joint ranges", 0, 1)
    ranges = hand_ranges(assembly, parts)
    tell("joint ranges", 1, 1)
    covers: list[CoverKnit] = knit_covers(assembly, shape, sensors, title=title)
    mapping = sensor_map(assembly, covers, sensors.readout, shape) if covers and sensors else None
    return sim_model(assembly, parts, ranges, _cage_points(assembly, shape), mapping, title, cache)


def build_sim_model(
    result: BuildResult,
    shape: Shape | None,
    sensors: SensorsRecord | None,
    title: str = "hand",
    cache: Path | None = None,
) -> SimModel:
    """The simulation model of what ``build`` made (its parts, free ranges and covers)."""
    covers = list(result.knitting)
    mapping = (
        sensor_map(result.assembly, covers, sensors.readout, shape) if covers and sensors else None
    )
    # A palm printed in pieces is glued into one rigid body: simulate the part it was cut from.
    parts = shaped_parts(result.assembly.design, shape)[2] if result.splits else result.parts
    return sim_model(
        result.assembly,
        parts,
        result.free_ranges,
        _cage_points(result.assembly, shape),
        mapping,
        title,
        cache,
    )
