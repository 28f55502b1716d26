"""The sensor map: read-out channel → matrix row and column → stitch → finger → place on the hand.

Every cover's rows take the next free row channels of the read-out board and its columns the
next free column channels, so each cover reads as its own rectangle of the board's frame (as the
authors' code picks one rectangle per finger out of the 32 × 32 frame). A point is a crossing of
a row and a column of one cover; channel pairs of different covers cross nowhere and read
nothing. Places on the hand are on the printed parts in the design's shape
(``printed_surface``): a point where the two layers cross, one layer out from the surface; a
wire's exit on the fabric's outer face, two layers out.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handloom.design_file import ReadoutRecord
from handloom.knit.cover import CoverError
from handloom.knit.printed_surface import PrintedSurface
from handloom.knit.programs import CoverKnit
from handloom.parts.assembly import Assembly
from handloom.shape.control_points import Shape, ShapeRefused
from handloom.shape.edits import finger_nodes


def _finger_of(assembly: Assembly) -> dict[str, int]:
    out: dict[str, int] = {}
    finger = 1
    while True:
        try:
            nodes = finger_nodes(assembly, finger)
        except ShapeRefused:  # no finger of that number: all are counted
            return out
        for node_id in nodes:
            out[assembly.placed[node_id].name.lower()] = finger
        finger += 1


def _fingertip(assembly: Assembly, knit: CoverKnit) -> str | None:
    """The fingertip a finger cover ends on (the paper reads one maximum per fingertip)."""
    if not knit.pattern.nodes or knit.record.palm:
        return None
    last = assembly.design.node(knit.pattern.nodes[-1])
    return None if assembly.design.children.get(last.id) else last.name


def _round(values: Any) -> list[float]:
    return [round(float(v), 3) for v in values]


def _edge_middle(knit: CoverKnit, course: int, needle: int, side: str) -> tuple[float, float]:
    """Where a fibre leaves the fabric, flat: the middle of its end stitch's outer edge."""
    stitch = knit.mesh.stitch_at(course, needle)
    assert stitch is not None
    (x0, y0), (x1, y1) = stitch.polygon.min(axis=0), stitch.polygon.max(axis=0)
    return {
        "left": (x0, (y0 + y1) / 2),
        "right": (x1, (y0 + y1) / 2),
        "bottom": ((x0 + x1) / 2, y0),
        "top": ((x0 + x1) / 2, y1),
    }[side]


def check_readout(covers: list[CoverKnit], readout: ReadoutRecord) -> None:
    """Raise unless the read-out board has a channel for every row and column of the covers."""
    need_rows = sum(len(k.matrix.rows) for k in covers)
    need_cols = sum(len(k.matrix.columns) for k in covers)
    if need_rows > readout.rows or need_cols > readout.columns:
        raise CoverError(
            f"the covers need {need_rows} row and {need_cols} column channels; the read-out has "
            f"{readout.rows} × {readout.columns}"
        )


def sensor_map(
    assembly: Assembly,
    covers: list[CoverKnit],
    readout: ReadoutRecord,
    shape: Shape | None = None,
) -> dict[str, Any]:
    """The map for ``covers`` made on ``assembly`` in ``shape`` (at rest without one)."""
    check_readout(covers, readout)
    fingers = _finger_of(assembly)
    surface = PrintedSurface(assembly, shape) if covers else None
    row0 = col0 = 0
    out_covers, points = [], []
    for knit in covers:
        mesh, matrix = knit.mesh, knit.matrix
        assert surface is not None
        exits = [_edge_middle(knit, r.course, r.span[0] if r.exit == "left" else r.span[1], r.exit)
                 for r in matrix.rows] + [
                 _edge_middle(knit, c.span[0] if c.exit == "bottom" else c.span[1], c.needle,
                              c.exit) for c in matrix.columns]  # fmt: skip
        exit_at = surface.cover_points(knit.pattern, np.array(exits).reshape(-1, 2), layers=2)[0]
        crossings = [mesh.stitch_at(*matrix.crossing_stitch(i, j)) for i, j in matrix.points]
        centres = np.array([s.centre for s in crossings if s is not None]).reshape(-1, 2)
        point_at, point_normal = surface.cover_points(knit.pattern, centres)

        rows = []
        for i, row in enumerate(matrix.rows):
            rows.append({
                "row": i, "channel": row0 + i, "course": row.course, "needles": list(row.span),
                "exit": row.exit, "exit_position": _round(exit_at[i]),
            })  # fmt: skip
        columns = []
        for j, col in enumerate(matrix.columns):
            columns.append({
                "column": j, "channel": col0 + j, "needle": col.needle, "courses": list(col.span),
                "exit": col.exit, "exit_position": _round(exit_at[len(rows) + j]),
                "carrier": j + 2,
            })  # fmt: skip
        for index, (i, j) in enumerate(matrix.points):
            course, needle = matrix.crossing_stitch(i, j)
            stitch = crossings[index]
            assert stitch is not None
            points.append({
                "cover": knit.record.name, "row_channel": row0 + i, "column_channel": col0 + j,
                "row": i, "column": j, "stitch": {"id": stitch.id, "course": course,
                "needle": needle, "kind": stitch.kind}, "asked": (course, needle) in matrix.asked,
                "finger": fingers.get(stitch.node.lower()),
                "fingertip": _fingertip(assembly, knit), "node": stitch.node,
                "side": stitch.side, "position": _round(point_at[index]),
                "normal": _round(point_normal[index]),
            })  # fmt: skip
        out_covers.append({
            "name": knit.record.name, "nodes": list(knit.pattern.nodes),
            "fingertip": _fingertip(assembly, knit),
            "sides": list(knit.record.sides),
            "gauge": {"stitches_per_10cm": knit.mesh.gauge.stitches_per_10cm,
                      "courses_per_10cm": knit.mesh.gauge.courses_per_10cm},
            "courses": len(mesh.courses), "stitches": mesh.loop_count,
            "row_channels": [row0, row0 + len(rows) - 1] if rows else None,
            "column_channels": [col0, col0 + len(columns) - 1] if columns else None,
            "rows": rows, "columns": columns,
            "files": {layer: {"knitout": f"knit/{knit.file_stem(layer)}.k",
                              "dat": f"knit/{knit.file_stem(layer)}.dat"}
                      for layer in ("rows", "columns")},
            "pattern": f"knit/{knit.record.name}.svg",
            "unasked": sum(1 for p in matrix.unasked),
        })  # fmt: skip
        row0 += len(rows)
        col0 += len(columns)
    return {
        "readout": {"rows": readout.rows, "columns": readout.columns,
                    "frame": "row-major, one 2-byte value a point (read-out board, 230400 baud)"},
        "units": "mm, in the hand's frame; normals point out of the hand",
        "covers": out_covers,
        "points": points,
    }  # fmt: skip
