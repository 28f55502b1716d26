"""The ``shape`` command: reshape a design's cage, in place, keeping it manufacturable."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from numpy.typing import NDArray
from rich.text import Text

from handloom.cli.app import consoles, fail
from handloom.errors import HandloomError

if TYPE_CHECKING:
    from handloom.parts.assembly import Assembly
    from handloom.shape.edits import Edit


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
            str | None,
            typer.Option(
                help="A factor (lengthen, widen, thicken, taper) or mm at the tip (shear, bend).",
                show_default=False,
            ),
        ] = None,
        direction: Annotated[
            str | None, typer.Option(help="shear and bend: across (the default) or through.")
        ] = None,
        vertex: Annotated[int | None, typer.Option(help="move: the control point.")] = None,
        to: Annotated[str | None, typer.Option(help="move: where, as x,y,z in mm.")] = None,
    ) -> None:
        """Reshape the hand by its cage; an edit that would not print changes nothing."""
        from handloom.design_file import load_design, save_design
        from handloom.parts.assembly import assemble
        from handloom.shape.control_points import rest_shape
        from handloom.shape.edits import Edit, apply_edit, edit_targets, edit_touches, reset_nodes
        from handloom.shape.record import edits_from_record, record_from_shape, shape_from_record

        out, err = consoles()
        amount = _number(by)
        try:
            design, record = load_design(path)
            assembly = assemble(design)
            # a whole reset must work even on a shape that no longer loads
            whole_reset = op == "reset" and finger is None and part is None
            shape = (
                rest_shape(assembly)
                if whole_reset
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
                if finger is not None or by is not None or direction or vertex or to:
                    fail("show takes only --part NODE (that part's control points)")
                reshaped = _reshaped(assembly, shape.points, assembly.cage.points)
                out.print(f"{len(assembly.cage.points)} control points; reshaped: {reshaped}")
                for edit in edits:
                    out.print(f"  {_describe(edit)}")
                return
            new_edits: tuple[Edit, ...] = ()
            if op == "reset":
                if by is not None or direction or vertex is not None or to is not None:
                    fail("reset takes only --finger N or --part NODE (none: the whole hand)")
                if finger is None and part is None:
                    new_shape = rest_shape(assembly)
                else:
                    nodes = edit_targets(assembly, Edit("reset", finger=finger, part=part))
                    new_shape = reset_nodes(assembly, shape, nodes)
                    new_edits = tuple(e for e in edits if not edit_touches(assembly, e, nodes))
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
                    by=amount,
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
        if whole_reset:
            out.print("reset: every component is at rest, and the edits are cleared")
        else:
            out.print(f"{op}: reshaped {_reshaped(assembly, new_shape.points, shape.points)}")
        if record.sensors is not None and record.sensors.covers and op != "show":
            from handloom.knit.sensor_edits import sensing_changes

            for note in sensing_changes(
                (assembly, shape), (assembly, new_shape), record.sensors, str(path)
            ):
                err.print(Text.assemble(("warning:", "bold yellow"), " ", note))


NUDGE = 0.05  # mm: a component moved less than this (a joint settling) is not called reshaped


def _number(text: str | None) -> float | None:
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        fail(f"--by {text}: give a number, e.g. --by 1.2 (a factor) or --by 5 (mm)")
    return value


def _reshaped(assembly: Assembly, points: NDArray[np.float64], before: NDArray[np.float64]) -> str:
    """The components a shape moves from ``before``: those moved by more than :data:`NUDGE`
    by name, the rest (joints settling) counted."""
    moved, nudged = [], 0
    for node_id, index in assembly.cage.index.items():
        distance = float(np.abs(points[index] - before[index]).max())
        if distance > NUDGE:
            moved.append(assembly.placed[node_id].name)
        elif distance > 0:
            nudged += 1
    text = f"{len(moved)} component(s)" + (f": {', '.join(moved)}" if moved else "")
    if nudged:
        text += f" ({nudged} more nudged under {NUDGE} mm as their joints settled)"
    return text


def _describe(edit: Edit) -> str:
    target = f"finger {edit.finger}" if edit.finger else (edit.part or f"point {edit.vertex}")
    text = f"{edit.op} {target}"
    if edit.by is not None:
        text += f" by {edit.by:g}"
    if edit.op in ("shear", "bend"):
        text += f" {edit.direction or 'across'}"
    if edit.to is not None:
        text += " to " + ",".join(f"{v:g}" for v in edit.to)
    return text
