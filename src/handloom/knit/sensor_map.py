"""The sensor map: read-out channel → matrix row and column → stitch → finger → place on the hand.

Every cover's rows take the next free row channels of the read-out board and its columns the
next free column channels, so each cover reads as its own rectangle of the board's frame (as the
authors' code picks one rectangle per finger out of the 32 × 32 frame). A point is a crossing of
a row and a column of one cover; channel pairs of different covers cross nowhere and read
nothing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handloom.design_file import ReadoutRecord
from handloom.knit.cover import CoverError, pattern_point_to_hand
from handloom.knit.programs import CoverKnit
from handloom.parts.assembly import Assembly
from handloom.shape.control_points import ShapeRefused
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


def _edge_point(knit: CoverKnit, course: int, needle: int, side: str) -> list[float]:
    """Where on the hand a fibre leaves the fabric: the middle of its end stitch's outer edge."""
    stitch = knit.mesh.stitch_at(course, needle)
    assert stitch is not None
    (x0, y0), (x1, y1) = stitch.polygon.min(axis=0), stitch.polygon.max(axis=0)
    middle = {
        "left": (x0, (y0 + y1) / 2),
        "right": (x1, (y0 + y1) / 2),
        "bottom": ((x0 + x1) / 2, y0),
        "top": ((x0 + x1) / 2, y1),
    }[side]
    return _round(pattern_point_to_hand(knit.pattern, np.array(middle))[1])


def sensor_map(
    assembly: Assembly, covers: list[CoverKnit], readout: ReadoutRecord
) -> dict[str, Any]:
    need_rows = sum(len(k.matrix.rows) for k in covers)
    need_cols = sum(len(k.matrix.columns) for k in covers)
    if need_rows > readout.rows or need_cols > readout.columns:
        raise CoverError(
            f"the covers need {need_rows} row and {need_cols} column channels; the read-out has "
            f"{readout.rows} × {readout.columns}"
        )
    fingers = _finger_of(assembly)
    row0 = col0 = 0
    out_covers, points = [], []
    for knit in covers:
        mesh, matrix = knit.mesh, knit.matrix

        rows = []
        for i, row in enumerate(matrix.rows):
            at = row.span[0] if row.exit == "left" else row.span[1]
            rows.append({
                "row": i, "channel": row0 + i, "course": row.course, "needles": list(row.span),
                "exit": row.exit, "exit_position": _edge_point(knit, row.course, at, row.exit),
            })  # fmt: skip
        columns = []
        for j, col in enumerate(matrix.columns):
            at = col.span[0] if col.exit == "bottom" else col.span[1]
            columns.append({
                "column": j, "channel": col0 + j, "needle": col.needle, "courses": list(col.span),
                "exit": col.exit, "exit_position": _edge_point(knit, at, col.needle, col.exit),
                "carrier": j + 2,
            })  # fmt: skip
        for i, j in matrix.points:
            course, needle = matrix.crossing_stitch(i, j)
            stitch = mesh.stitch_at(course, needle)
            assert stitch is not None
            points.append({
                "cover": knit.record.name, "row_channel": row0 + i, "column_channel": col0 + j,
                "row": i, "column": j, "stitch": {"id": stitch.id, "course": course,
                "needle": needle, "kind": stitch.kind}, "asked": (course, needle) in matrix.asked,
                "finger": fingers.get(stitch.node.lower()),
                "fingertip": _fingertip(assembly, knit), "node": stitch.node,
                "side": stitch.side, "position": _round(stitch.position),
                "normal": _round(stitch.normal),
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
