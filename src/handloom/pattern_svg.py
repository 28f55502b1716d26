"""The flat pattern of a cover as SVG: every stitch face, coloured by kind, the sensing fibres,
the crossings (asked for or not) and where the wires leave the fabric."""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from handloom.knit_files import CoverKnit

SCALE = 4.0  # px per mm
MARGIN = 40.0
COLOURS = {"knit": "#eeeeee", "increase": "#8ecae6", "decrease": "#ffb703"}
ROW_FIBRE, COLUMN_FIBRE = "#2a9d8f", "#3a0ca3"
ASKED, UNASKED = "#d00000", "#9d4edd"


def pattern_svg(knit: CoverKnit) -> str:
    mesh, matrix = knit.mesh, knit.matrix
    every = np.vstack([s.polygon for s in mesh.stitches])
    lo, hi = every.min(axis=0), every.max(axis=0)
    width = (hi[0] - lo[0]) * SCALE + 2 * MARGIN + 160
    height = (hi[1] - lo[1]) * SCALE + 2 * MARGIN + 30

    def xy(point: np.ndarray) -> str:
        x = (point[0] - lo[0]) * SCALE + MARGIN
        y = height - 30 - ((point[1] - lo[1]) * SCALE + MARGIN)
        return f"{x:.2f},{y:.2f}"

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif" font-size="11">',
        f"<title>cover {escape(knit.record.name)}: {len(mesh.courses)} courses, "
        f"{mesh.loop_count} stitches</title>",
        '<rect width="100%" height="100%" fill="white"/>',
        '<g stroke="#999999" stroke-width="0.3">',
    ]
    for s in mesh.stitches:
        points = " ".join(xy(p) for p in s.polygon)
        out.append(
            f'<polygon points="{points}" fill="{COLOURS[s.kind]}">'
            f"<title>course {s.course}, needle {s.needle}: {s.kind} on {s.node} ({s.side})"
            "</title></polygon>"
        )
    out.append("</g>")
    for patch in knit.pattern.patches:
        points = " ".join(xy(p) for p in patch.flat)
        out.append(f'<polygon points="{points}" fill="none" stroke="#555555" stroke-width="1"/>')
        centre = patch.flat.mean(axis=0)
        out.append(
            f'<text x="{xy(centre).split(",")[0]}" y="{xy(centre).split(",")[1]}" '
            f'fill="#555555" text-anchor="middle">{escape(patch.node)} {patch.side}</text>'
        )

    def centre_of(course: int, needle: int) -> np.ndarray:
        stitch = mesh.stitch_at(course, needle)
        assert stitch is not None
        return stitch.centre

    for row in matrix.rows:
        a, b = centre_of(row.course, row.span[0]), centre_of(row.course, row.span[1])
        out.append(f'<polyline points="{xy(a)} {xy(b)}" stroke="{ROW_FIBRE}" stroke-width="2"/>')
        end = a if row.exit == "left" else b
        out.append(f'<circle cx="{xy(end).split(",")[0]}" cy="{xy(end).split(",")[1]}" r="4" '
                   f'fill="{ROW_FIBRE}"><title>row wire exit ({row.exit})</title></circle>')  # fmt: skip
    for col in matrix.columns:
        a, b = centre_of(col.span[0], col.needle), centre_of(col.span[1], col.needle)
        out.append(
            f'<polyline points="{xy(a)} {xy(b)}" stroke="{COLUMN_FIBRE}" stroke-width="2"/>'
        )
        end = a if col.exit == "bottom" else b
        out.append(f'<circle cx="{xy(end).split(",")[0]}" cy="{xy(end).split(",")[1]}" r="4" '
                   f'fill="{COLUMN_FIBRE}"><title>column wire exit ({col.exit})</title></circle>')  # fmt: skip
    for i, j in matrix.points:
        course, needle = matrix.crossing_stitch(i, j)
        asked = (course, needle) in matrix.asked
        x, y = xy(centre_of(course, needle)).split(",")
        out.append(
            f'<circle cx="{x}" cy="{y}" r="5" fill="{ASKED if asked else UNASKED}" '
            f'stroke="black" stroke-width="0.5"><title>sensing point: row {i}, column {j}'
            f"{'' if asked else ' (not asked for)'}</title></circle>"
        )
    legend = [
        (COLOURS["knit"], "knit"), (COLOURS["increase"], "increase"),
        (COLOURS["decrease"], "decrease / bind-off"), (ASKED, "sensing point"),
        (UNASKED, "crossing not asked for"), (ROW_FIBRE, "row fibre, wire exit"),
        (COLUMN_FIBRE, "column fibre, wire exit"),
    ]  # fmt: skip
    x0 = width - 150
    for k, (colour, label) in enumerate(legend):
        y = MARGIN + 18 * k
        out.append(f'<rect x="{x0:.0f}" y="{y:.0f}" width="12" height="12" fill="{colour}" '
                   'stroke="#555555" stroke-width="0.5"/>')  # fmt: skip
        out.append(f'<text x="{x0 + 18:.0f}" y="{y + 10:.0f}">{escape(label)}</text>')
    counts = mesh.counts()
    out.append(
        f'<text x="{MARGIN:.0f}" y="{height - 10:.0f}">cover {escape(knit.record.name)}: '
        f"{len(mesh.courses)} courses, {mesh.loop_count} stitches ({counts['increase']} "
        f"increases, {counts['decrease']} decreases), {len(matrix.points)} sensing points; "
        f"gauge {mesh.gauge.stitches_per_10cm:g} × {mesh.gauge.courses_per_10cm:g} per 10 cm"
        "</text>"
    )
    out.append("</svg>")
    return "\n".join(out) + "\n"
