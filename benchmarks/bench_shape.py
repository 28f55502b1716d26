"""Benchmark the cage map; prints JSON.

For the paper hand with the most print-mesh vertices, measured side by side in one run (median of
repeats): deforming every print mesh after one control point moves (one sparse product per part)
next to ``numpy.copy`` of an array of the same size, and their ratio; then the time from a vertex
edit to every part's updated vertex array when only the points that depend on the moved one are
recomputed (a copy of the previous arrays plus those points), and its ratio to the copy; and the
whole edit (joints settled, every check run) through ``apply_edit``.

    .venv/bin/python benchmarks/bench_shape.py
"""

from __future__ import annotations

import json

import numpy as np

from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import assemble
from handloom.parts.print_parts import print_parts, to_trimesh
from handloom.shape.cage_map import bind
from handloom.shape.control_points import rest_shape
from handloom.shape.deformed_parts import REFINE, _cells_of
from handloom.shape.edits import Edit, apply_edit
from timing import median_seconds

REPEATS = 41


def main() -> None:
    best = None
    for name, hand in PAPER_HANDS.items():
        assembly = assemble(hand.design())
        parts = print_parts(assembly)
        meshes = [to_trimesh(p.solid.refine_to_length(REFINE)) for p in parts.parts]
        count = sum(len(m.vertices) for m in meshes)
        if best is None or count > best[0]:
            best = (count, name, assembly, parts, meshes)
    assert best is not None
    count, name, assembly, parts, meshes = best
    maps = [
        bind(np.asarray(m.vertices), assembly.cage.points, _cells_of(assembly, p.nodes))
        for p, m in zip(parts.parts, meshes, strict=True)
    ]
    control = assembly.cage.points.copy()
    moved_point = int(
        assembly.cage.index[assembly.design.node("t9" if name == "egg" else "w0").id][-1]
    )
    control[moved_point] += (0.0, 0.5, 0.0)
    same_size = np.vstack([m.vertices for m in meshes]).astype(np.float64)

    deform_all = median_seconds(lambda: [m.apply(control) for m in maps], REPEATS)
    copy = median_seconds(lambda: np.copy(same_size), REPEATS)
    affected = [i for i, m in enumerate(maps) if m.matrix[:, moved_point].nnz]
    rest_positions = [m.apply(assembly.cage.points) for m in maps]
    changed = np.array([moved_point])
    for m in maps:
        m.rows_touched_by(changed)  # builds the by-column index once, as an editor would

    def update_all() -> list[np.ndarray]:
        # Every part's new vertex array: a copy, with only the touched points recomputed.
        return [
            m.update(prev, assembly.cage.points, control, changed)
            for m, prev in zip(maps, rest_positions, strict=True)
        ]

    update = median_seconds(update_all, REPEATS)
    for m, prev in zip(maps, rest_positions, strict=True):
        assert np.allclose(m.update(prev, assembly.cage.points, control, changed), m.apply(control))
    shape = rest_shape(assembly)
    target = tuple(assembly.cage.points[moved_point] + (0.0, 0.5, 0.0))
    full_edit = median_seconds(
        lambda: apply_edit(assembly, shape, Edit("move", vertex=moved_point, to=target)), repeats=5
    )
    print(
        json.dumps(
            {
                "hand": name,
                "print_mesh_vertices": count,
                "parts": len(maps),
                "deform_all_parts_ms": round(deform_all * 1e3, 3),
                "numpy_copy_same_size_ms": round(copy * 1e3, 3),
                "ratio": round(deform_all / copy, 2),
                "parts_affected_by_the_vertex": len(affected),
                "vertex_edit_to_updated_parts_ms": round(update * 1e3, 3),
                "updated_parts_ratio_to_copy": round(update / copy, 2),
                "apply_edit_with_checks_ms": round(full_edit * 1e3, 1),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
