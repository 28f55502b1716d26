"""The ``shape`` command: reshape a design's cage, in place, keeping it manufacturable."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.text import Text

from handloom.cli.app import consoles, fail
from handloom.errors import HandloomError


def register(app: typer.Typer) -> None:
    @app.command("shape")
    def shape_command(
        path: Annotated[Path, typer.Argument(help="The design file (JSON).", show_default=False)],
        op: Annotated[
            str,
            typer.Argument(
                help="lengthen, widen, thicken, taper, shear, bend, move, reset or show.",
                show_default=False,
            ),
        ],
        finger: Annotated[int | None, typer.Option(help="The finger: 1, 2, … by knuckle.")] = None,
        part: Annotated[str | None, typer.Option(help="One component, e.g. l5.")] = None,
        by: Annotated[
            float | None,
            typer.Option(
                help="A factor (lengthen, widen, thicken, taper) or mm at the tip (shear, bend)."
            ),
        ] = None,
        direction: Annotated[
            str, typer.Option(help="shear and bend: across or through.")
        ] = "across",
        vertex: Annotated[int | None, typer.Option(help="move: the control point.")] = None,
        to: Annotated[str | None, typer.Option(help="move: where, as x,y,z in mm.")] = None,
    ) -> None:
        """Reshape the hand by its cage; an edit that would not print changes nothing."""
        from handloom.design_file import load_design, save_design
        from handloom.parts.assembly import assemble
        from handloom.shape.control_points import rest_shape
        from handloom.shape.edits import Edit, apply_edit
        from handloom.shape.record import edits_from_record, record_from_shape, shape_from_record

        out, err = consoles()
        try:
            design, record = load_design(path)
            assembly = assemble(design)
            # reset must work even on a shape that no longer loads
            shape = (
                rest_shape(assembly)
                if op == "reset"
                else shape_from_record(assembly, record.shape, str(path))
            )
            edits = edits_from_record(record.shape)
            if op == "show" and part is not None:
                node = design.node(part)
                out.print(f"{node.name}'s cage: control point (x, y, z) mm, for move --vertex N")
                for i in assembly.cage.index[node.id]:
                    x, y, z = shape.points[i]
                    out.print(f"  {int(i):4d}  ({x:.2f}, {y:.2f}, {z:.2f})")
                return
            if op == "show":
                moved = [assembly.placed[n].name for n in shape.moved(assembly)]
                names = ", ".join(moved) or "nothing"
                out.print(f"{len(assembly.cage.points)} control points; reshaped: {names}")
                for edit in edits:
                    target = (
                        f"finger {edit.finger}"
                        if edit.finger
                        else (edit.part or f"point {edit.vertex}")
                    )
                    out.print(
                        f"  {edit.op} {target}"
                        + (f" by {edit.by:g}" if edit.by is not None else "")
                    )
                return
            new_edits: tuple[Edit, ...] = ()
            if op == "reset":
                new_shape = rest_shape(assembly)
            else:
                point = None
                if to is not None:
                    try:
                        x, y, z = (float(v) for v in to.split(","))
                    except ValueError:
                        fail(f"--to {to}: give x,y,z in mm, e.g. --to 0,120,5")
                    point = (x, y, z)
                edit = Edit(
                    op=op,
                    finger=finger,
                    part=part,
                    by=by,
                    direction=direction,
                    vertex=vertex,
                    to=point,
                )
                new_shape = apply_edit(assembly, shape, edit)
                new_edits = (*edits, edit)
            shape_record = record_from_shape(assembly, new_shape, new_edits)
            save_design(path, design, record.grammar, shape_record, record.sensors)
        except HandloomError as error:
            fail(f"{error}; the design is unchanged" if op not in ("show",) else str(error))
        except OSError as error:
            fail(f"{error.filename or path}: {error.strerror}")
        moved = [assembly.placed[n].name for n in new_shape.moved(assembly)]
        out.print(
            f"{op}: reshaped {len(moved)} component(s)" + (f": {', '.join(moved)}" if moved else "")
        )
        if record.sensors is not None and record.sensors.covers and op != "show":
            from handloom.knit.sensor_edits import sensing_changes

            for note in sensing_changes(
                (assembly, shape), (assembly, new_shape), record.sensors, str(path)
            ):
                err.print(Text.assemble(("warning:", "bold yellow"), " ", note))
