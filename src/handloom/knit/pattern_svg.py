"""The flat pattern of a cover as SVG: every stitch face, coloured by kind, the sensing fibres,
the crossings (asked for or not) and where the wires leave the fabric."""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from handloom.knit.programs import CoverKnit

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

    def at(point: np.ndarray) -> tuple[float, float]:
        x = (point[0] - lo[0]) * SCALE + MARGIN
        return float(x), float(height - 30 - ((point[1] - lo[1]) * SCALE + MARGIN))

    def xy(point: np.ndarray) -> str:
        x, y = at(point)
        return f"{x:.2f},{y:.2f}"

    def dot(point: np.ndarray, r: float, fill: str, note: str, stroke: str = "none") -> str:
        x, y = at(point)
        return (
            f'<circle cx="{x:.2f}" cy="{y:.2f}" r="{r}" fill="{fill}" stroke="{stroke}" '
            f'stroke-width="0.5"><title>{escape(note)}</title></circle>'
        )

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
        cx, cy = at(patch.flat.mean(axis=0))
        out.append(
            f'<text x="{cx:.1f}" y="{cy:.1f}" fill="#555555" text-anchor="middle">'
            f"{escape(patch.node)} {patch.side}</text>"
        )

    def centre_of(course: int, needle: int) -> np.ndarray:
        stitch = mesh.stitch_at(course, needle)
        assert stitch is not None
        return stitch.centre

    for row in matrix.rows:
        a, b = centre_of(row.course, row.span[0]), centre_of(row.course, row.span[1])
        out.append(f'<polyline points="{xy(a)} {xy(b)}" stroke="{ROW_FIBRE}" stroke-width="2"/>')
        end = a if row.exit == "left" else b
        out.append(dot(end, 4, ROW_FIBRE, f"row wire exit ({row.exit})"))
    for col in matrix.columns:
        a, b = centre_of(col.span[0], col.needle), centre_of(col.span[1], col.needle)
        out.append(f'<polyline points="{xy(a)} {xy(b)}" stroke="{COLUMN_FIBRE}" stroke-width="2"/>')
        end = a if col.exit == "bottom" else b
        out.append(dot(end, 4, COLUMN_FIBRE, f"column wire exit ({col.exit})"))
    for i, j in matrix.points:
        course, needle = matrix.crossing_stitch(i, j)
        asked = (course, needle) in matrix.asked
        note = f"sensing point: row {i}, column {j}" + ("" if asked else " (not asked for)")
        out.append(dot(centre_of(course, needle), 5, ASKED if asked else UNASKED, note, "black"))
    legend = [
        (COLOURS["knit"], "knit"), (COLOURS["increase"], "increase"),
        (COLOURS["decrease"], "decrease / bind-off"), (ASKED, "sensing point"),
        (UNASKED, "crossing not asked for"), (ROW_FIBRE, "row fibre, wire exit"),
        (COLUMN_FIBRE, "column fibre, wire exit"),
    ]  # fmt: skip
    x0 = width - 150
    for k, (colour, label) in enumerate(legend):
        ly = MARGIN + 18 * k
        out.append(f'<rect x="{x0:.0f}" y="{ly:.0f}" width="12" height="12" fill="{colour}" '
                   'stroke="#555555" stroke-width="0.5"/>')  # fmt: skip
        out.append(f'<text x="{x0 + 18:.0f}" y="{ly + 10:.0f}">{escape(label)}</text>')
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
