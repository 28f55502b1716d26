"""Design files: JSON that stores a derivation, validated on load and written atomically.

The file holds the ordered rule applications (the truth a design replays from), the joints a
designer locked, the shape (cage vertices that moved) and the sensor covers. Formatting is
fixed (one rule application a line) so files diff well; load then save gives back the same bytes.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictFloat,
    StrictInt,
    ValidationError,
    field_validator,
)

from handloom.errors import DesignFileError, HandloomError
from handloom.files import read_text, write_text_atomic
from handloom.grammar.derivation import apply_step
from handloom.grammar.design import Design, Step, empty_design
from handloom.grammar.palm_grid import Side
from handloom.grammar.rules import REFERENCE_GRAMMAR, Grammar, load_grammar

SCHEMA_VERSION: Final = 1


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class StepRecord(_Strict):
    rule: str = Field(min_length=1)
    at: str = Field(min_length=1)
    side: Side | None = None
    turn: StrictInt | None = None
    branches: StrictInt | None = None


class ActuationRecord(_Strict):
    locked: tuple[str, ...] = ()


class EditRecord(_Strict):
    """A named edit that produced the shape (history; the cage positions are the truth)."""

    op: str
    finger: StrictInt | None = None
    part: str | None = None
    by: float | None = None
    direction: Literal["across", "through"] | None = None
    vertex: StrictInt | None = None
    to: tuple[float, float, float] | None = None


# mm: no hand reaches 10 m from its wrist; a number past that is a typo or a unit slip.
Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-10_000.0, le=10_000.0)]


class ShapeRecord(_Strict):
    """The hand's shape: the 8 cage vertices (mm, in the hand's frame) of each component whose
    cage is not at rest, by node name, and the edits that made them."""

    cage: dict[str, tuple[tuple[Coordinate, Coordinate, Coordinate], ...]] = {}
    edits: tuple[EditRecord, ...] = ()


StitchIndex = Annotated[StrictInt, Field(ge=0)]


class CoverRecord(_Strict):
    """A knitted sensor cover: the chain it runs along (``start`` down to ``end``, or ``palm``
    cells), the sides it wraps, the yarn gauge (stitches and courses per 10 cm), and the
    stitches chosen as sensing points, as (course, needle) of its stitch mesh."""

    name: str = Field(min_length=1, max_length=40, pattern=r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
    start: str | None = None
    end: str | None = None
    palm: tuple[str, ...] = ()
    sides: tuple[Literal["left", "palmar", "right", "dorsal", "tip"], ...] = Field(min_length=1)
    gauge: tuple[StrictFloat, StrictFloat] = (55.0, 80.0)
    sensing: tuple[tuple[StitchIndex, StitchIndex], ...] = ()

    @field_validator("sides", "palm")
    @classmethod
    def _once_each(cls, values: tuple[str, ...]) -> tuple[str, ...]:
        seen = [v.lower() for v in values]
        twice = sorted({v for v in seen if seen.count(v) > 1})
        if twice:
            raise ValueError(f"{twice[0]} is listed twice")
        return values

    @field_validator("gauge")
    @classmethod
    def _knittable(cls, gauge: tuple[float, float]) -> tuple[float, float]:
        stitches, courses = gauge
        if not (5 <= stitches <= 200 and 5 <= courses <= 300):  # NaN fails both
            raise ValueError(
                f"{stitches:g} stitches × {courses:g} courses per 10 cm is outside what a knitting "
                "machine makes (5–200 × 5–300)"
            )
        return gauge


class ReadoutRecord(_Strict):
    """The read-out board's matrix: row and column channels (the authors' board: 32 × 32)."""

    rows: StrictInt = Field(32, ge=1, le=256)
    columns: StrictInt = Field(32, ge=1, le=256)


class SensorsRecord(_Strict):
    readout: ReadoutRecord = ReadoutRecord(rows=32, columns=32)
    covers: tuple[CoverRecord, ...] = ()

    @field_validator("covers")
    @classmethod
    def _named_once(cls, covers: tuple[CoverRecord, ...]) -> tuple[CoverRecord, ...]:
        names = [c.name.lower() for c in covers]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"two covers are named {twice[0]}: cover names must differ")
        return covers


class DesignRecord(_Strict):
    """The JSON document."""

    schema_version: Literal[1]
    grammar: str = REFERENCE_GRAMMAR
    derivation: tuple[StepRecord, ...] = ()
    actuation: ActuationRecord = ActuationRecord()
    shape: ShapeRecord | None = None
    sensors: SensorsRecord | None = None


def _json_path(loc: tuple[int | str, ...]) -> str:
    path = "$"
    for key in loc:
        path += f"[{key}]" if isinstance(key, int) else f".{key}"
    return path


def parse_record(text: str, source: str) -> DesignRecord:
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as error:
        raise DesignFileError(
            f"{source}: not JSON: {error.msg} at line {error.lineno} column {error.colno}"
        ) from None
    if not isinstance(raw, dict) or not {"schema_version", "derivation"} & set(raw):
        # another file (a build report, a sensor map): say so once, not field by field
        held = (f"keys {', '.join(list(map(str, raw))[:4])}" + (", …" if len(raw) > 4 else "")
                if isinstance(raw, dict) and raw else f"a JSON {type(raw).__name__}")  # fmt: skip
        raise DesignFileError(
            f"{source}: not a handloom design (one has a schema_version and a derivation; "
            f"this file has {held})"
        )
    version = raw.get("schema_version", SCHEMA_VERSION)
    if version != SCHEMA_VERSION or isinstance(version, bool):
        raise DesignFileError(
            f"{source}: $.schema_version: this handloom reads schema {SCHEMA_VERSION}, "
            f"the file has {version!r}"
        )
    try:
        return DesignRecord.model_validate(raw)
    except ValidationError as error:
        problems = [f"{_json_path(tuple(e['loc']))}: {e['msg']}" for e in error.errors()]
        raise DesignFileError(f"{source}: " + "; ".join(problems)) from None


def _grammar_for(record: DesignRecord, base: Path | None, source: str) -> Grammar:
    if record.grammar == REFERENCE_GRAMMAR:
        return load_grammar(REFERENCE_GRAMMAR)
    path = Path(record.grammar)
    if not path.is_absolute() and base is not None:
        path = base / path
    try:
        return load_grammar(path)
    except HandloomError as error:
        raise DesignFileError(f"{source}: $.grammar: {error}") from None


def design_from_record(record: DesignRecord, source: str, base: Path | None = None) -> Design:
    """Replay a record's derivation; an error names the JSON path of the step that fails."""
    grammar = _grammar_for(record, base, source)
    design = empty_design(grammar)
    for index, entry in enumerate(record.derivation):
        step = Step(**entry.model_dump())
        try:
            design, _ = apply_step(design, step)
        except HandloomError as error:
            raise DesignFileError(f"{source}: $.derivation[{index}]: {error}") from None
    locked = set()
    for index, name in enumerate(record.actuation.locked):
        where = f"{source}: $.actuation.locked[{index}]"
        try:
            node = design.node(name)
        except HandloomError as error:
            raise DesignFileError(f"{where}: {error}") from None
        if grammar.component_of(node.symbol).joint is None:
            raise DesignFileError(f"{where}: {node.name} is not a joint")
        locked.add(node.id)
    return replace(design, locked=frozenset(locked))


def record_from_design(
    design: Design,
    grammar_ref: str = REFERENCE_GRAMMAR,
    shape: ShapeRecord | None = None,
    sensors: SensorsRecord | None = None,
) -> DesignRecord:
    steps = tuple(
        StepRecord.model_validate({"rule": s.rule, "at": s.at, **s.options()}) for s in design.steps
    )
    locked = tuple(design.nodes[i].name for i in sorted(design.locked))
    return DesignRecord(
        schema_version=SCHEMA_VERSION,
        grammar=grammar_ref,
        derivation=steps,
        actuation=ActuationRecord(locked=locked),
        shape=shape,
        sensors=sensors,
    )


def _one_a_line(
    key: str, items: list[str], depth: int, last: bool, brackets: str = "[]"
) -> list[str]:
    """``"key": [...]`` (or ``{...}``) with one item a line, so the file diffs item by item."""
    pad, comma = "  " * depth, "" if last else ","
    if not items:
        return [f'{pad}"{key}": {brackets}{comma}']
    inner = "  " * (depth + 1)
    rows = [f"{inner}{item}," for item in items[:-1]] + [f"{inner}{items[-1]}"]
    return [f'{pad}"{key}": {brackets[0]}', *rows, f"{pad}{brackets[1]}{comma}"]


def _compact(entry: dict[str, Any]) -> str:
    """One JSON object on one line, leaving out what is unset or empty."""
    kept = {k: v for k, v in entry.items() if v is not None and v != []}
    return json.dumps(kept, ensure_ascii=False)


def format_record(record: DesignRecord) -> str:
    """The canonical text: fixed key order, two-space indent, one rule application a line."""
    data: dict[str, Any] = record.model_dump(mode="json")
    lines = ["{"]
    lines.append(f'  "schema_version": {json.dumps(data["schema_version"])},')
    lines.append(f'  "grammar": {json.dumps(data["grammar"], ensure_ascii=False)},')
    lines += _one_a_line("derivation", [_compact(s) for s in data["derivation"]], 1, False)
    lines.append(f'  "actuation": {json.dumps(data["actuation"], ensure_ascii=False)},')
    lines += _format_shape(data["shape"])
    lines += _format_sensors(data["sensors"])
    lines.append("}")
    return "\n".join(lines) + "\n"


def _format_shape(shape: dict[str, Any] | None) -> list[str]:
    """The shape section, one component's cage a line, one edit a line (so shapes diff well)."""
    if shape is None:
        return ['  "shape": null,']
    cage = [
        f"{json.dumps(name)}: {json.dumps([[round(c, 6) for c in v] for v in vertices])}"
        for name, vertices in shape["cage"].items()
    ]
    edits = [_compact(e) for e in shape["edits"]]
    body = _one_a_line("cage", cage, 2, False, "{}") + _one_a_line("edits", edits, 2, True)
    return ['  "shape": {', *body, "  },"]


def _format_sensors(sensors: dict[str, Any] | None) -> list[str]:
    """The sensors section, one cover a line."""
    if sensors is None:
        return ['  "sensors": null']
    covers = [_compact(c) for c in sensors["covers"]]
    readout = f'    "readout": {json.dumps(sensors["readout"])},'
    return ['  "sensors": {', readout, *_one_a_line("covers", covers, 2, True), "  }"]


def kept_shape(design: Design, shape: ShapeRecord | None) -> ShapeRecord | None:
    """The cages of components that are still there as they were (same node, same symbol: a
    relabelled node may be a different component, with a different cage)."""
    if shape is None:
        return None
    current = {n.name for n in design.nodes.values()}
    kept = {name: vertices for name, vertices in shape.cage.items() if name in current}
    return ShapeRecord(cage=kept, edits=shape.edits) if kept or shape.edits else None


def kept_sensors(design: Design, sensors: SensorsRecord | None) -> SensorsRecord | None:
    """The covers whose components are all still in the design (an undo may remove some). A
    component a rule relabelled keeps its number (Q8 becomes a8), and its covers follow it."""
    if sensors is None:
        return None

    def now(name: str | None) -> str | None:  # "" for a component that is gone
        if name is None:
            return None
        node = design.node_now(name)
        return node.name if node is not None else ""

    kept = []
    for cover in sensors.covers:
        start, end, palm = now(cover.start), now(cover.end), [now(c) for c in cover.palm]
        if "" in (start, end, *palm):
            continue  # a component it covers is gone
        kept.append(cover.model_copy(update={"start": start, "end": end, "palm": tuple(palm)}))
    return SensorsRecord(readout=sensors.readout, covers=tuple(kept))


def load_design(path: str | Path) -> tuple[Design, DesignRecord]:
    """Read, validate and replay a design file."""
    path = Path(path)
    text = read_text(path, "design file", DesignFileError)
    record = parse_record(text, str(path))
    return design_from_record(record, str(path), base=path.parent), record


def save_design(
    path: str | Path,
    design: Design,
    grammar_ref: str = REFERENCE_GRAMMAR,
    shape: ShapeRecord | None = None,
    sensors: SensorsRecord | None = None,
) -> None:
    """Write a design atomically: the old file stays whole until the new one is complete. Only
    the shape and covers of components still there are kept (:func:`kept_shape`,
    :func:`kept_sensors`)."""
    kept = kept_shape(design, shape)
    record = record_from_design(design, grammar_ref, kept, kept_sensors(design, sensors))
    write_text_atomic(Path(path), format_record(record))
