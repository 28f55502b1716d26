"""A rule command's round trip through the design file: the shape and sensor sections that the
file held are kept for the components that remain, and a change that they cannot follow is refused
(or, for sensing stitches, reported) before anything is written."""

from __future__ import annotations

from pathlib import Path

from handloom.cli.app import err, fail
from handloom.design_file import (
    CoverRecord,
    SensorsRecord,
    ShapeRecord,
    kept_sensors,
    kept_shape,
    load_design,
    save_design,
)
from handloom.errors import HandloomError
from handloom.grammar.design import Design

# The shape section of the file each command loaded, so a command that changes the derivation
# keeps the shape of the components that remain (per path: one invocation, one design file).
loaded_shapes: dict[Path, ShapeRecord | None] = {}
loaded_sensors: dict[Path, SensorsRecord | None] = {}  # kept through rule commands


def load(path: Path) -> tuple[Design, str]:
    """The design in ``path``, checked whole (its shape made, its covers knitted) as a build
    would read it; a file that cannot be built as written is refused, whatever the command."""
    try:
        design, record = load_design(path)
    except HandloomError as error:
        fail(str(error))
    from handloom.make.design_check import check_design_file  # geometry: only for such files

    try:
        check_design_file(design, record, str(path))
    except HandloomError as error:
        fail(
            f"{error}\n  {path} cannot be built as written. Fix that section, or start it over: "
            f"handloom shape {path} reset, handloom sensors {path} remove NAME"
        )
    loaded_shapes[path] = record.shape
    loaded_sensors[path] = record.sensors
    return design, record.grammar


def save(path: Path, design: Design, grammar_ref: str) -> None:
    shape = loaded_shapes.get(path)
    if shape is not None and shape.cage:
        _check_shape_still_fits(path, design, shape)
    sensors = loaded_sensors.get(path)
    kept = kept_sensors(design, sensors)
    if sensors is not None and kept is not None:
        now = {cover.name: cover for cover in kept.covers}
        for cover in sensors.covers:
            after = now.get(cover.name)
            if after is None:
                err().print(
                    f"warning: sensor cover {cover.name} is dropped: a component it names is gone"
                )
            elif (after.start, after.end, after.palm) != (cover.start, cover.end, cover.palm):
                err().print(f"note: sensor cover {cover.name} follows its relabelled parts: "
                          f"{_cover_span(after)}")  # fmt: skip
        was = sensors.model_copy(update={"covers": tuple(c for c in sensors.covers
                                                         if c.name in now)})  # fmt: skip
        _warn_about_sensing(path, design, shape, was, kept)
    try:
        save_design(path, design, grammar_ref, shape, sensors)
    except OSError as error:
        fail(f"{path}: cannot write the design file: {error.strerror}")


def _cover_span(cover: CoverRecord) -> str:
    if cover.palm:
        return "cells " + ", ".join(cover.palm)
    return f"from {cover.start}" + (f" to {cover.end}" if cover.end else "")


def _warn_about_sensing(
    path: Path,
    design: Design,
    shape: ShapeRecord | None,
    sensors: SensorsRecord,
    renamed: SensorsRecord,
) -> None:
    """Say (before writing) what a rule command does to the sensing stitches (``sensors`` as the
    file names the covers' parts, ``renamed`` as the changed design does)."""
    if not sensors.covers or not path.exists():
        return
    from handloom.knit.sensor_edits import sensing_changes
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record

    try:
        old_design, old_record = load_design(path)
        old = assemble(old_design)
        new = assemble(design)
        before = shape_from_record(old, old_record.shape, str(path)) if old_record.shape else None
        trimmed = kept_shape(design, shape)
        after = shape_from_record(new, trimmed, str(path)) if trimmed else None
        notes = sensing_changes((old, before), (new, after), sensors, str(path), renamed)
    except HandloomError:
        return  # a design that does not load or assemble says so elsewhere
    for note in notes:
        err().print(f"warning: {note}")


def _check_shape_still_fits(path: Path, design: Design, shape: ShapeRecord) -> None:
    """Refuse (before writing) a derivation change that the design's shape cannot follow."""
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record

    trimmed = kept_shape(design, shape)
    try:
        shape_from_record(assemble(design), trimmed, str(path))
    except HandloomError as error:
        fail(
            f"{error}\n  the design's shape does not fit the new derivation; the file is "
            f"unchanged. Reset the shape first: handloom shape {path} reset"
        )
