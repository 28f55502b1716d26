"""The flat pattern of a cover as a PNG (headless matplotlib), for the assembly sheet."""

from __future__ import annotations

import io
from pathlib import Path

from handloom.files import write_bytes_atomic
from handloom.knit.pattern_svg import ASKED, COLOURS, COLUMN_FIBRE, ROW_FIBRE, UNASKED
from handloom.knit.programs import CoverKnit


def pattern_png(knit: CoverKnit, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from matplotlib.collections import PolyCollection

    mesh, matrix = knit.mesh, knit.matrix
    figure, axes = plt.subplots(figsize=(6, 7), dpi=100)
    polygons = [s.polygon for s in mesh.stitches]
    colours = [COLOURS[s.kind] for s in mesh.stitches]
    axes.add_collection(
        PolyCollection(polygons, facecolors=colours, edgecolors="#999999", linewidths=0.2)
    )
    for patch in knit.pattern.patches:
        outline = [*patch.flat, patch.flat[0]]
        axes.plot(*zip(*outline, strict=True), color="#555555", linewidth=0.8)
        cx, cy = patch.flat.mean(axis=0)
        axes.text(cx, cy, f"{patch.node}\n{patch.side}", ha="center", va="center", fontsize=7,
                  color="#555555")  # fmt: skip

    def at(course: int, needle: int) -> tuple[float, float]:
        stitch = mesh.stitch_at(course, needle)
        assert stitch is not None
        return float(stitch.centre[0]), float(stitch.centre[1])

    for row in matrix.rows:
        (x0, y), (x1, _) = at(row.course, row.span[0]), at(row.course, row.span[1])
        axes.plot([x0, x1], [y, y], color=ROW_FIBRE, linewidth=1.5)
        axes.plot(x0 if row.exit == "left" else x1, y, "o", color=ROW_FIBRE, markersize=5)
    for col in matrix.columns:
        (x, y0), (_, y1) = at(col.span[0], col.needle), at(col.span[1], col.needle)
        axes.plot([x, x], [y0, y1], color=COLUMN_FIBRE, linewidth=1.5)
        axes.plot(x, y0 if col.exit == "bottom" else y1, "o", color=COLUMN_FIBRE, markersize=5)
    for i, j in matrix.points:
        course, needle = matrix.crossing_stitch(i, j)
        colour = ASKED if (course, needle) in matrix.asked else UNASKED
        axes.plot(*at(course, needle), "o", color=colour, markersize=6, markeredgecolor="black")
    counts = mesh.counts()
    axes.set_title(
        f"cover {knit.record.name}: {len(mesh.courses)} courses, {mesh.loop_count} stitches\n"
        f"{counts['increase']} increases (blue), {counts['decrease']} decreases (orange), "
        f"{len(matrix.points)} sensing points (red)",
        fontsize=9,
    )
    axes.set_aspect("equal")
    axes.autoscale_view()
    axes.set_xlabel("mm across the cover")
    axes.set_ylabel("mm along the cover (courses go up)")
    buffer = io.BytesIO()
    figure.tight_layout()
    figure.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(figure)
    write_bytes_atomic(path, buffer.getvalue())
