"""Choosing sensing stitches by region: an even grid on one side of a cover.

The grid's rows sit at evenly spaced courses over the side (within the chosen components),
its columns at evenly spaced needles across the side's middle course, so all rows share the same
columns: rows × columns fibres make exactly rows × columns sensing points.
"""

from __future__ import annotations

from handloom.discrete import half_up
from handloom.knit.cover import CoverError
from handloom.knit.stitch_mesh import StitchMesh


def grid_selection(
    mesh: StitchMesh,
    rows: int,
    columns: int,
    side: str = "palmar",
    on: tuple[str, ...] = (),
) -> list[tuple[int, int]]:
    """(course, needle) of a rows × columns grid of stitches on ``side`` (and on the components
    ``on``, if given), inset half a step from the region's edges."""
    name = mesh.pattern.cover.name
    if rows < 1 or columns < 1:
        raise CoverError(f"cover {name}: a grid needs at least 1 row and 1 column")
    wanted = {n.lower() for n in on}
    region = [
        s for s in mesh.stitches
        if s.side == side and (not wanted or s.node.lower() in wanted)
    ]  # fmt: skip
    if not region:
        where = f" of {', '.join(on)}" if on else ""
        raise CoverError(f"cover {name}: it has no stitches on the {side} side{where}")
    lo, hi = min(s.course for s in region), max(s.course for s in region)
    if hi - lo + 1 < rows:
        raise CoverError(f"cover {name}: the {side} side has only {hi - lo + 1} courses")
    # in whole numbers, halves up (not to even: a grid stays symmetric)
    courses = [lo + half_up((2 * i + 1) * (hi - lo), 2 * rows) for i in range(rows)]
    middle = courses[len(courses) // 2]
    across = sorted(s.needle for s in region if s.course == middle)
    left, right = across[0], across[-1]
    if right - left + 1 < columns:
        raise CoverError(f"cover {name}: the {side} side is only {right - left + 1} stitches wide")
    needles = [left + half_up((2 * j + 1) * (right - left), 2 * columns) for j in range(columns)]
    chosen = []
    for course in courses:
        for needle in needles:
            stitch = mesh.stitch_at(course, needle)
            if stitch is not None and stitch.side == side:
                chosen.append((course, needle))
    return chosen
