"""The ``sensors`` command: knitted sensor covers and their sensing stitches, in the design file."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError
from rich.console import Console

from handloom.cli.app import consoles, counted, fail
from handloom.errors import HandloomError

OPS = ("cover", "select", "deselect", "remove", "readout", "show")


def _pair(text: str, what: str, sep: str) -> tuple[int, int]:
    parts = text.lower().replace(" ", "").split(sep)
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        raise HandloomError(f"{what} must look like 12{sep}30, not {text!r}")
    return int(parts[0]), int(parts[1])


def _gauge(text: str) -> tuple[float, float]:
    parts = text.lower().replace(" ", "").split("x")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2 or not all(v == v and 0 < v < 1e6 for v in values):
        raise HandloomError(
            f"--gauge must be stitches x courses per 10 cm, like 55x80, not {text!r}"
        )
    return values[0], values[1]


def _readout_size(rows: int, columns: int) -> tuple[int, int]:
    if not (1 <= rows <= 256 and 1 <= columns <= 256):
        raise HandloomError(f"a read-out has 1 to 256 rows and columns, not {rows} × {columns}")
    return rows, columns


def register(app: typer.Typer) -> None:
    @app.command("sensors")
    def sensors_command(
        path: Annotated[Path, typer.Argument(help="The design file (JSON).", show_default=False)],
        op: Annotated[
            str,
            typer.Argument(
                help="cover, select, deselect, remove, readout or show.", show_default=False
            ),
        ],
        name: Annotated[
            str | None, typer.Argument(help="The cover, e.g. finger1.", show_default=False)
        ] = None,
        start: Annotated[
            str | None, typer.Option("--from", help="cover: the first component, e.g. j7.")
        ] = None,
        end: Annotated[
            str | None,
            typer.Option("--to", help="cover: the last component (default: the tip below)."),
        ] = None,
        palm: Annotated[
            str | None, typer.Option(help="cover: palm cells instead, e.g. c1,c2.")
        ] = None,
        sides: Annotated[
            str, typer.Option(help="cover: the sides it wraps: left, palmar, right, dorsal, tip.")
        ] = "left,palmar,right,tip",
        gauge: Annotated[
            str, typer.Option(help="cover: stitches x courses per 10 cm of the knitted fabric.")
        ] = "55x80",
        stitch: Annotated[
            list[str] | None,
            typer.Option(help="select/deselect: a stitch as course,needle (repeatable)."),
        ] = None,
        grid: Annotated[
            str | None, typer.Option(help="select: an even grid, rows x columns, e.g. 3x2.")
        ] = None,
        side: Annotated[str, typer.Option(help="select --grid: on which side.")] = "palmar",
        on: Annotated[
            str | None, typer.Option(help="select --grid: only on these components, e.g. t9.")
        ] = None,
        toggle: Annotated[
            bool, typer.Option(help="select: a stitch already chosen is dropped instead.")
        ] = False,
        every: Annotated[bool, typer.Option("--all", help="deselect: every stitch.")] = False,
        rows: Annotated[int, typer.Option(help="readout: row channels of the board.")] = 32,
        columns: Annotated[int, typer.Option(help="readout: column channels.")] = 32,
        as_json: Annotated[
            bool, typer.Option("--json", help="show: the sensor map as JSON.")
        ] = False,
        svg: Annotated[
            Path | None, typer.Option(help="show NAME: write the flat pattern as SVG here.")
        ] = None,
    ) -> None:
        """Wrap fingers in knitted sensor covers and choose their sensing stitches."""
        from handloom.design_file import CoverRecord, load_design, save_design
        from handloom.knit import sensor_edits as edits
        from handloom.parts.assembly import assemble
        from handloom.shape.record import shape_from_record

        out = consoles()[0]
        if op not in OPS:
            fail(f"unknown operation '{op}': use one of {', '.join(OPS)}")
        if op in ("cover", "select", "deselect", "remove") and not name:
            fail(f"sensors {op} needs the cover's name, e.g. finger1")
        if op == "readout" and name:
            fail(f"sensors readout takes no cover name (got {name!r})")
        try:
            design, record = load_design(path)
            assembly = assemble(design)
            shape = shape_from_record(assembly, record.shape, str(path)) if record.shape else None
            sensors = record.sensors
            assert name is not None or op in ("readout", "show")
            if op == "show":
                _show(out, assembly, shape, sensors, name, as_json, svg)
                return
            if op == "cover":
                assert name is not None
                cover = CoverRecord.model_validate(
                    {
                        "name": name,
                        "start": start,
                        "end": end,
                        "palm": tuple(p.strip() for p in palm.split(",")) if palm else (),
                        "sides": tuple(s.strip() for s in sides.split(",") if s.strip()),
                        "gauge": _gauge(gauge),
                    }
                )
                updated = edits.add_cover(assembly, shape, sensors, cover)
            elif op == "readout":
                updated = edits.set_readout(assembly, shape, sensors, *_readout_size(rows, columns))
            elif sensors is None:
                raise HandloomError(f"{path} has no sensor covers yet: add one with 'cover'")
            elif op == "remove":
                assert name is not None
                updated = edits.remove_cover(sensors, name)
            elif op == "deselect":
                assert name is not None
                chosen = None if every else [_pair(s, "--stitch", ",") for s in stitch or []]
                if chosen == []:
                    raise HandloomError("deselect needs --stitch course,needle or --all")
                updated = edits.deselect(sensors, name, chosen)
            else:
                assert name is not None
                chosen = [_pair(s, "--stitch", ",") for s in stitch or []]
                if grid:
                    r, c = _pair(grid, "--grid", "x")
                    where = tuple(n.strip() for n in on.split(",")) if on else ()
                    chosen += edits.grid(assembly, shape, sensors, name, r, c, side, where)
                if not chosen:
                    raise HandloomError("select needs --stitch course,needle or --grid RxC")
                updated = edits.select(assembly, shape, sensors, name, chosen, toggle)
            save_design(path, design, record.grammar, record.shape, updated)
        except HandloomError as error:
            fail(str(error))
        except ValidationError as error:  # a cover name, side or number the schema refuses
            first = error.errors()[0]
            field = ".".join(str(part) for part in first["loc"]) or "value"
            fail(f"{field}: {first['msg']} (got {first.get('input')!r})")
        except OSError as error:
            fail(f"{path}: cannot write the design file: {error.strerror}")
        _summary(out, path, updated, op, name)


def _summary(out: Console, path: Path, sensors: object, op: str, name: str | None) -> None:
    from handloom.design_file import SensorsRecord

    assert isinstance(sensors, SensorsRecord)
    if op == "readout":
        out.print(f"{path}: read-out {sensors.readout.rows} × {sensors.readout.columns}")
        return
    if op == "remove":
        out.print(f"{path}: removed cover {name}")
        return
    cover = next(c for c in sensors.covers if c.name.lower() == str(name).lower())
    out.print(f"{path}: cover {cover.name}: {len(cover.sensing)} sensing stitch(es)")


def _show(
    out: Console,
    assembly: object,
    shape: object,
    sensors: object,
    name: str | None,
    as_json: bool,
    svg: Path | None,
) -> None:
    from handloom.design_file import SensorsRecord
    from handloom.files import write_text_atomic
    from handloom.knit.pattern_svg import pattern_svg
    from handloom.knit.sensor_edits import checked
    from handloom.knit.sensor_map import sensor_map

    if not isinstance(sensors, SensorsRecord) or not sensors.covers:
        out.print("no sensor covers: add one with `handloom sensors DESIGN cover NAME --from NODE`")
        return
    covers = checked(assembly, shape, sensors)  # type: ignore[arg-type]
    # channels come from the whole board, whichever covers are shown
    mapping = sensor_map(assembly, covers, sensors.readout, shape)  # type: ignore[arg-type]
    if name is not None:
        keep = [i for i, k in enumerate(covers) if k.record.name.lower() == name.lower()]
        if not keep:
            raise HandloomError(f"there is no cover {name}")
        covers = [covers[i] for i in keep]
        mapping["covers"] = [mapping["covers"][i] for i in keep]
        mapping["points"] = [p for p in mapping["points"] if p["cover"] == covers[0].record.name]
    if svg is not None:
        if len(covers) != 1:
            raise HandloomError("--svg draws one cover: name it")
        try:
            write_text_atomic(svg, pattern_svg(covers[0]))
        except OSError as error:
            raise HandloomError(f"{svg}: cannot write: {error.strerror}") from error
    if as_json:
        sys.stdout.write(json.dumps(mapping, indent=1) + "\n")
        return
    out.print(f"read-out {sensors.readout.rows} × {sensors.readout.columns}")
    for knit, cover in zip(covers, mapping["covers"], strict=True):
        counts = knit.mesh.counts()
        extra = len(knit.matrix.unasked)
        out.print(
            f"{knit.record.name:12} {' '.join(knit.pattern.nodes)}  wraps "
            f"{', '.join(knit.record.sides)}  gauge {knit.mesh.gauge.stitches_per_10cm:g}x"
            f"{knit.mesh.gauge.courses_per_10cm:g}"
        )
        out.print(
            f"{'':12} {len(knit.mesh.courses)} courses, {knit.mesh.loop_count} stitches "
            f"({counted(counts['increase'], 'increase')}, "
            f"{counted(counts['decrease'], 'decrease')})"
        )
        out.print(
            f"{'':12} {len(knit.matrix.rows)} rows × {len(knit.matrix.columns)} columns → "
            f"{len(knit.matrix.points)} sensing points"
            + (f", {extra} of them not asked for" if extra else "")
        )
        for row in cover["rows"]:
            out.print(
                f"{'':14}row {row['row']} (channel {row['channel']}): course {row['course']}, "
                f"needles {row['needles'][0]}–{row['needles'][1]}, wired out {row['exit']}"
            )
        for col in cover["columns"]:
            out.print(
                f"{'':14}column {col['column']} (channel {col['channel']}): needle "
                f"{col['needle']}, courses {col['courses'][0]}–{col['courses'][1]}, wired out "
                f"{col['exit']}"
            )
